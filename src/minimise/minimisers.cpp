// Non-template parts of the minimisers: names, option checks, reports and bookkeeping.
#include <cmath>
#include <string>

#include <fmt/core.h>

#include "loosepack/core/errors.hpp"
#include "loosepack/minimise/options.hpp"

namespace loosepack::minimise {

std::optional<Method> parse_method(std::string_view name) {
  if (name == "fire") return Method::Fire;
  if (name == "cg") return Method::Cg;
  if (name == "lbfgs") return Method::Lbfgs;
  if (name == "lbfgs-lean") return Method::LbfgsLean;
  if (name == "fire2006") return Method::Fire2006;
  if (name == "newton") return Method::Newton;
  if (name == "damped") return Method::Damped;
  return std::nullopt;
}

std::string_view to_string(Method m) {
  switch (m) {
    case Method::Fire: return "fire";
    case Method::Cg: return "cg";
    case Method::Lbfgs: return "lbfgs";
    case Method::LbfgsLean: return "lbfgs-lean";
    case Method::Fire2006: return "fire2006";
    case Method::Newton: return "newton";
    case Method::Damped: return "damped";
  }
  return "unknown";
}

std::string_view to_string(Termination t) {
  switch (t) {
    case Termination::Converged: return "converged";
    case Termination::BudgetExhausted: return "budget_exhausted";
    case Termination::Stalled: return "stalled";
    case Termination::LineSearchFailed: return "line_search_failed";
    case Termination::Diverged: return "diverged";
    case Termination::StoppedByCallback: return "stopped_by_callback";
  }
  return "unknown";
}

namespace {

// Each check is written so that NaN fails it.
struct Checker {
  std::string* why;
  bool ok = true;

  template <class T>
  void require(bool cond, const char* name, const char* rule, T value) {
    if (ok && !cond) {
      ok = false;
      if (why) *why = fmt::format("{} must be {}, got {}", name, rule, value);
    }
  }
  void positive(double v, const char* name) {
    require(v > 0.0, name, "> 0", v);
    finite(v, name);
  }
  void finite(double v, const char* name) { require(std::isfinite(v), name, "finite", v); }
};

}  // namespace

bool Options::is_valid(std::string* why) const {
  Checker c{why};
  c.positive(tol, "tol");
  c.require(abs_tol >= 0.0, "abs_tol", ">= 0", abs_tol);
  c.finite(abs_tol, "abs_tol");
  c.require(max_force_evals >= 1, "max_force_evals", ">= 1", max_force_evals);
  c.require(stall_window >= 1, "stall_window", ">= 1", stall_window);
  c.positive(max_step, "max_step");

  c.positive(fire_dt0, "fire_dt0");
  c.require(fire_dt_max_factor >= 1.0, "fire_dt_max_factor", ">= 1", fire_dt_max_factor);
  c.finite(fire_dt_max_factor, "fire_dt_max_factor");
  c.require(fire_dt_min_factor > 0.0 && fire_dt_min_factor <= 1.0, "fire_dt_min_factor",
            "in (0, 1]", fire_dt_min_factor);
  c.require(fire_n_delay >= 0, "fire_n_delay", ">= 0", fire_n_delay);
  c.require(fire_f_inc >= 1.0, "fire_f_inc", ">= 1", fire_f_inc);
  c.finite(fire_f_inc, "fire_f_inc");
  c.require(fire_f_dec > 0.0 && fire_f_dec <= 1.0, "fire_f_dec", "in (0, 1]", fire_f_dec);
  c.require(fire_alpha0 >= 0.0 && fire_alpha0 <= 1.0, "fire_alpha0", "in [0, 1]", fire_alpha0);
  c.require(fire_f_alpha > 0.0 && fire_f_alpha <= 1.0, "fire_f_alpha", "in (0, 1]", fire_f_alpha);
  c.require(fire_n_negative_max >= 1, "fire_n_negative_max", ">= 1", fire_n_negative_max);

  c.positive(damped_dt, "damped_dt");
  // 1 - gamma dt is the velocity kept per step: in [0, 1).
  c.require(damped_gamma > 0.0 && damped_gamma * damped_dt <= 1.0, "damped_gamma",
            "in (0, 1 / damped_dt]", damped_gamma);

  c.require(cg_restart >= 0, "cg_restart", ">= 0", cg_restart);
  c.require(cg_armijo > 0.0 && cg_armijo < 1.0, "cg_armijo", "in (0, 1)", cg_armijo);
  // Wolfe conditions need 0 < c1 < c2 < 1.
  c.require(cg_curvature > cg_armijo && cg_curvature < 1.0, "cg_curvature",
            "in (cg_armijo, 1)", cg_curvature);
  c.require(cg_max_line_evals >= 1, "cg_max_line_evals", ">= 1", cg_max_line_evals);

  c.require(lbfgs_memory >= 1, "lbfgs_memory", ">= 1", lbfgs_memory);
  c.require(lbfgs_curvature > cg_armijo && lbfgs_curvature < 1.0, "lbfgs_curvature",
            "in (cg_armijo, 1)", lbfgs_curvature);
  c.require(lbfgs_max_restarts >= 0, "lbfgs_max_restarts", ">= 0", lbfgs_max_restarts);
  c.require(newton_shift > 0.0 && newton_shift < 1.0, "newton_shift", "in (0, 1)", newton_shift);
  c.require(newton_max_backtracks >= 0, "newton_max_backtracks", ">= 0", newton_max_backtracks);
  c.require(newton_stall_steps >= 1, "newton_stall_steps", ">= 1", newton_stall_steps);
  c.require(newton_fire_handovers >= 0, "newton_fire_handovers", ">= 0", newton_fire_handovers);
  c.require(newton_fire_evals >= 1, "newton_fire_evals", ">= 1", newton_fire_evals);
  c.require(friction_max_passes >= 1, "friction_max_passes", ">= 1", friction_max_passes);
  return c.ok;
}

Options fire_2006(Options o) {
  o.fire_n_delay = 5;
  o.fire_alpha0 = 0.1;
  o.fire_f_alpha = 0.99;
  o.fire_f_inc = 1.1;
  o.fire_f_dec = 0.5;
  o.fire_dt_max_factor = 10.0;
  o.fire_dt_min_factor = 1e-6;  // the 2006 FIRE has no lower bound on dt
  o.fire_initial_delay = false;
  o.fire_half_step_back = false;
  return o;
}

std::string Summary::brief_report() const {
  const std::string stalled =
      stalled_evals > 0
          ? fmt::format("{} stalled after {} force evaluations, then ", to_string(stalled_method), stalled_evals)
          : std::string();
  const std::string commits =
      spring_commits > 0 ? fmt::format(", {} spring commits", spring_commits) : std::string();
  const std::string passes =
      outer_passes > 0 ? fmt::format(", {} outer passes{}", outer_passes,
                                     coulomb_evals > 0 ? fmt::format(", {} of FIRE on the Coulomb law", coulomb_evals)
                                                       : std::string())
                       : std::string();
  const std::string handovers =
      fire_handovers > 0 ? fmt::format(", {} handovers to FIRE on negative curvature", fire_handovers)
                         : std::string();
  return fmt::format(
      "{}{}: {} after {} iterations ({} force evaluations{}{}{}), energy {:.10g}, "
      "max force {:.3e} (residual {:.3e}), {:.3f} s",
      stalled, to_string(method), to_string(termination), iterations, force_evals, passes, commits,
      handovers, energy, max_force, max_residual, wall_seconds);
}

namespace detail {

Monitor::Monitor(Method method, const Options& o, const Callback& cb)
    : o_(o), cb_(cb), method_(method), t0_(std::chrono::steady_clock::now()) {
  std::string why;
  if (!o.is_valid(&why)) throw InputError("invalid minimiser options: " + why);
}

void Monitor::start(const Measure& m) {
  best_residual_ = m.residual();
  since_best_ = 0;
}

std::optional<Termination> Monitor::end_iteration(const Measure& m) {
  ++iterations_;
  const double r = m.residual();
  const bool go_on = !cb_ || cb_(Progress{iterations_, evals_, m.energy, r});
  if (converged(m)) return Termination::Converged;
  if (!go_on) return Termination::StoppedByCallback;
  if (r < best_residual_) {
    best_residual_ = r;
    since_best_ = 0;
  } else if (++since_best_ >= o_.stall_window) {
    return Termination::Stalled;
  }
  return std::nullopt;
}

Summary Monitor::finish(Termination t, const Measure& m) const {
  Summary s;
  s.method = method_;
  s.termination = t;
  s.iterations = iterations_;
  s.force_evals = evals_;
  s.energy = m.energy;
  s.max_force = m.max_force;
  s.max_residual = m.residual();
  s.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  return s;
}

}  // namespace detail

}  // namespace loosepack::minimise
