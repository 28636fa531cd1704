#pragma once
// L-BFGS through NLopt (LD_LBFGS, Luksan's limited-memory variable metric code), stopped by
// our own force criterion: NLopt's tests are disabled and the objective calls force_stop.
//
// Luksan's code ends with SUCCESS once every gradient component is below a fixed 1e-8,
// however small the forces of the problem are. The search therefore runs in scaled
// variables y = x / c with objective s E: s c makes our convergence threshold a gradient of
// 1e-4, far above 1e-8, and s c^2 makes its first steepest-descent step move the largest
// block by max_step. The scales are fixed from the state each run starts from.
//
// The line search compares energy values, which near a minimum differ by less than their
// round-off. For a problem with AnchoredEnergy the objective is the energy change since the
// run's start, measured precisely; when NLopt still runs into round-off (its values carry
// the run's whole descent), the search restarts from its best point with a new anchor.
#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <new>
#include <optional>
#include <stdexcept>
#include <vector>

#include <Eigen/Core>
#include <nlopt.hpp>

#include "loosepack/minimise/options.hpp"

namespace loosepack::minimise {

namespace detail {

template <Problem P>
struct LbfgsRun {
  LbfgsRun(P& p, Monitor& m) : problem(p), mon(m) {}

  P& problem;
  Monitor& mon;
  nlopt::opt* opt = nullptr;
  double c = 1.0;  // x = c y
  double s = 1.0;  // objective = s E
  Eigen::VectorXd x, f;           // evaluation point and its force
  Eigen::VectorXd best_x, best_f; // what is returned, and its force
  Measure best;                   // measured at best_x
  double best_objective = 0.0;    // energy (or energy change since the anchor) at best_x
  std::vector<double> y0;         // NLopt's first call is here, already evaluated
  bool first = true;
  std::optional<Termination> reason;  // set when we stop NLopt
  std::exception_ptr error;           // from the problem, rethrown after NLopt returns

  void stop(Termination t) {
    reason = t;
    opt->force_stop();
  }

  static double objective(unsigned n, const double* y, double* grad, void* data) {
    auto& r = *static_cast<LbfgsRun*>(data);
    // After a stop NLopt may still finish its line search; do not evaluate any more.
    if (r.reason || r.error) {
      if (grad) std::fill(grad, grad + n, 0.0);
      return HUGE_VAL;
    }
    try {
      const Eigen::Map<const Eigen::VectorXd> ym(y, n);
      double objective = r.best_objective;
      if (r.first && std::equal(y, y + n, r.y0.begin())) {
        r.first = false;  // f still holds the force at the start
      } else {
        r.first = false;
        if (!r.mon.budget_left()) {
          r.stop(Termination::BudgetExhausted);
          return HUGE_VAL;
        }
        r.x.noalias() = r.c * ym;
        r.mon.count_eval();
        const double e = r.problem.evaluate(r.x, r.f);
        if (!all_finite(e, r.f)) {
          r.stop(Termination::Diverged);
          if (grad) std::fill(grad, grad + n, 0.0);
          return HUGE_VAL;
        }
        if constexpr (AnchoredEnergy<P>) objective = r.problem.energy_change();
        else objective = e;
        const Measure m = measure(r.problem, e, r.f);
        const std::optional<Termination> t = r.mon.end_iteration(m);
        if (objective < r.best_objective || t == Termination::Converged) {
          r.best_x = r.x;
          r.best_f = r.f;
          r.best = m;
          r.best_objective = objective;
        }
        if (t) {
          r.stop(*t);
        } else if (!r.mon.budget_left()) {
          r.stop(Termination::BudgetExhausted);
        }
      }
      if (grad) Eigen::Map<Eigen::VectorXd>(grad, n) = (-r.s * r.c) * r.f;
      return r.s * objective;
    } catch (...) {
      r.error = std::current_exception();
      r.opt->force_stop();
      return HUGE_VAL;
    }
  }
};

inline Termination from_nlopt(nlopt::result res) {
  switch (res) {
    case nlopt::MAXEVAL_REACHED: return Termination::BudgetExhausted;
    case nlopt::ROUNDOFF_LIMITED:
    case nlopt::FAILURE: return Termination::LineSearchFailed;
    default: return Termination::Stalled;
  }
}

}  // namespace detail

// Minimises from x (in/out). Each evaluation after the first counts as an iteration (NLopt
// does not report its own). On return x is the converged point, or else the best point
// seen; the summary describes that state, which need not be where the problem was last
// evaluated.
template <Problem P>
Summary lbfgs(P& problem, Eigen::VectorXd& x, const Options& o, const Callback& cb = {}) {
  detail::Monitor mon(Method::Lbfgs, o, cb);
  const Eigen::Index n = x.size();
  if (static_cast<Eigen::Index>(problem.size()) != n)
    throw std::invalid_argument("lbfgs: x and problem differ in size");

  detail::LbfgsRun<P> run(problem, mon);
  run.x = x;
  run.f.resize(n);
  mon.count_eval();
  const double e = problem.evaluate(x, run.f);
  run.best = detail::measure(problem, e, run.f);
  if (!detail::all_finite(e, run.f)) return mon.finish(Termination::Diverged, run.best);
  if (mon.converged(run.best)) return mon.finish(Termination::Converged, run.best);
  mon.start(run.best);
  run.best_x = x;
  run.best_f = run.f;
  run.y0.resize(static_cast<std::size_t>(n));
  std::vector<double> y(static_cast<std::size_t>(n));

  struct AnchorGuard {  // the anchor is the caller's problem's state: never leave it set
    P& p;
    ~AnchorGuard() {
      if constexpr (AnchoredEnergy<P>) p.clear_energy_anchor();
    }
  } guard{problem};

  for (int restart = 0;; ++restart) {
    // Each run starts at the best point so far, with its force in best_f.
    if constexpr (AnchoredEnergy<P>) {
      problem.set_energy_anchor(run.best_x);
      run.best_objective = 0.0;
    } else {
      run.best_objective = run.best.energy;
    }
    const double start_objective = run.best_objective;
    run.x = run.best_x;
    run.f = run.best_f;
    run.first = true;

    constexpr double gradient_at_threshold = 1e-4;
    const double g_big = run.best.max_force;
    // A threshold below round-off of the initial force would push the scaled steps past
    // Luksan's absolute step limit (1e16); such a run ends Stalled instead.
    const double threshold =
        std::max(force_bound(run.best.force_scale, o, run.best.force_floor), 1e-14 * g_big);
    run.c = o.max_step * threshold / (g_big * gradient_at_threshold);
    run.s = gradient_at_threshold / (threshold * run.c);
    for (Eigen::Index i = 0; i < n; ++i) run.y0[static_cast<std::size_t>(i)] = run.x[i] / run.c;
    y = run.y0;

    nlopt::result res = nlopt::FAILURE;
    try {
      nlopt::opt opt(nlopt::LD_LBFGS, static_cast<unsigned>(n));
      run.opt = &opt;
      opt.set_vector_storage(static_cast<unsigned>(o.lbfgs_memory));
      opt.set_min_objective(&detail::LbfgsRun<P>::objective, &run);
      // Zero would make Luksan's code substitute its own tolerances (1e-16, 1e-14); the
      // smallest positive value only stops on a step or energy change of exactly zero.
      opt.set_xtol_rel(std::numeric_limits<double>::min());
      opt.set_ftol_rel(std::numeric_limits<double>::min());
      // Our budget stops the run; the margin covers NLopt's calls after a stop.
      const long remaining = o.max_force_evals - mon.force_evals() + 1;
      opt.set_maxeval(static_cast<int>(
          std::min<long>(remaining + 64, std::numeric_limits<int>::max())));
      double f_min = 0.0;
      res = opt.optimize(y, f_min);
    } catch (const nlopt::roundoff_limited&) {
      res = nlopt::ROUNDOFF_LIMITED;
    } catch (const nlopt::forced_stop&) {
      res = nlopt::FORCED_STOP;
    } catch (const std::invalid_argument&) {
      res = nlopt::INVALID_ARGS;
    } catch (const std::bad_alloc&) {
      res = nlopt::OUT_OF_MEMORY;
    } catch (const std::exception&) {
      res = nlopt::FAILURE;  // NLopt reports FAILURE as std::runtime_error
    }
    run.opt = nullptr;
    if (run.error) std::rethrow_exception(run.error);

    if (run.reason) {
      x = run.best_x;
      return mon.finish(*run.reason, run.best);
    }
    const Termination t = detail::from_nlopt(res);
    // A run that lowered the energy earns a fresh start from its best point.
    const bool progressed = run.best_objective < start_objective;
    if ((t == Termination::LineSearchFailed || t == Termination::Stalled) && progressed &&
        restart < o.lbfgs_max_restarts)
      continue;
    x = run.best_x;
    return mon.finish(t, run.best);
  }
}

}  // namespace loosepack::minimise
