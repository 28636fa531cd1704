#include "loosepack/bench/run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include <fmt/format.h>

#include "loosepack/analysis/measure.hpp"
#include "loosepack/core/errors.hpp"
#include "loosepack/energy/system.hpp"
#include "loosepack/minimise/frictional.hpp"
#include "loosepack/minimise/minimise.hpp"

namespace loosepack::bench {

namespace {

using Clock = std::chrono::steady_clock;

template <class P>
struct DimOf;
template <int D>
struct DimOf<Packing<D>> {
  static constexpr int value = D;
};
namespace lm = minimise;

// Records the residual at geometrically spaced evaluation counts (10 per decade), so a trace
// stays small whatever the run's length; t0 and offsets continue a trace across stages.
class TraceRecorder {
 public:
  TraceRecorder(std::vector<TracePoint>& out, Clock::time_point t0, long eval_offset)
      : out_(out), t0_(t0), offset_(eval_offset) {}
  lm::Callback callback() {
    return [this](const lm::Progress& p) {
      const long evals = p.force_evals + offset_;
      if (evals >= next_) {
        out_.push_back({seconds(), evals, p.residual});
        next_ = std::max(next_ + 1, static_cast<long>(std::ceil(next_ * 1.2589)));
      }
      return true;
    };
  }
  void add(long evals, double residual) { out_.push_back({seconds(), evals + offset_, residual}); }
  double seconds() const { return std::chrono::duration<double>(Clock::now() - t0_).count(); }

 private:
  std::vector<TracePoint>& out_;
  Clock::time_point t0_;
  long offset_;
  long next_ = 1;
};

template <int D>
double rms_distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const Eigen::Index n = a.size() / D;
  Eigen::Matrix<double, D, Eigen::Dynamic> d =
      Eigen::Map<const Eigen::Matrix<double, D, Eigen::Dynamic>>(a.data(), D, n) -
      Eigen::Map<const Eigen::Matrix<double, D, Eigen::Dynamic>>(b.data(), D, n);
  d.colwise() -= d.rowwise().mean().eval();
  return std::sqrt(d.squaredNorm() / static_cast<double>(n));
}

lm::Options newton_options() {
  lm::Options o;
  o.tol = newton_tol;
  o.abs_tol = 0.0;
  o.max_force_evals = newton_budget;
  return o;
}

// FIRE 2.0 to polish_from, then Newton: the newton method of the suite and the references.
template <int D>
lm::Summary fire_then_newton(System<D>& system, Eigen::VectorXd& x, const lm::Options& base,
                             std::vector<TracePoint>* trace, Clock::time_point t0,
                             lm::Summary* fire_stage) {
  lm::Options fo = base;
  fo.tol = polish_from;
  std::vector<TracePoint> scratch;
  TraceRecorder fire_trace(trace ? *trace : scratch, t0, 0);
  const lm::Summary fs = lm::fire(system, x, fo, fire_trace.callback());
  if (fire_stage) *fire_stage = fs;
  TraceRecorder newton_trace(trace ? *trace : scratch, t0, fs.force_evals);
  newton_trace.add(0, fs.max_residual);
  // Every Newton step is recorded: there are few.
  auto cb = [&newton_trace](const lm::Progress& p) {
    newton_trace.add(p.force_evals, p.residual);
    return true;
  };
  return lm::newton<D>(system, x, newton_options(), cb);
}

void record_physics(RunResult& r, const PackingMeasures& m) {
  r.phi = m.phi;
  r.pressure = m.pressure;
  r.energy_per_particle = m.energy_per_particle;
  r.z = m.z;
  r.contacts = m.contacts;
  r.rattlers = m.rattlers;
}

// A frictional scene relaxed as decompress does (minimise/frictional.hpp): outer passes of
// the method on the incremental potential, each committed. newton: CG passes to
// polish_from, then Newton passes to newton_tol (FIRE passes to polish_from took 6,000 and
// over 250,000 evaluations on f3d_mu0.01 and f3d_mu0.1, CG 1,900 and 800 to 1e-9). Leaves
// the relaxed state in packing.
template <int D>
lm::Summary relax_frictional_scene(Packing<D>& packing, const MethodSpec& spec, RunResult& r,
                                   Clock::time_point t0, long& newton_from) {
  if (spec.coulomb) {
    System<D, SpringTangential> system(packing);
    Eigen::VectorXd x = System<D, SpringTangential>::coordinates_of(packing);
    TraceRecorder rec(r.trace, t0, 0);
    const lm::Summary s = lm::minimise(spec.method, system, x, spec.options, rec.callback());
    system.store_state(x, packing);
    return s;
  }
  if (spec.method != lm::Method::Newton) {
    TraceRecorder rec(r.trace, t0, 0);
    return lm::relax_frictional(spec.method, packing, spec.options, rec.callback());
  }
  lm::Options fo = spec.options;
  fo.tol = polish_from;
  TraceRecorder cg_trace(r.trace, t0, 0);
  const lm::Summary fs = lm::relax_frictional(lm::Method::Cg, packing, fo, cg_trace.callback());
  r.start_residual = fs.max_residual;
  newton_from = fs.force_evals;
  TraceRecorder newton_trace(r.trace, t0, fs.force_evals);
  newton_trace.add(0, fs.max_residual);
  auto cb = [&newton_trace](const lm::Progress& p) {
    newton_trace.add(p.force_evals, p.residual);
    return true;
  };
  lm::Options no = newton_options();
  no.max_force_evals = spec.options.max_force_evals;  // Newton steps are few; passes add up
  lm::Summary ns = lm::relax_frictional(lm::Method::Newton, packing, no, cb);
  ns.force_evals += fs.force_evals;
  ns.iterations += fs.iterations;
  ns.outer_passes += fs.outer_passes;
  ns.coulomb_evals += fs.coulomb_evals;
  return ns;
}

template <int D, class T>
RunResult run_typed(const Scene& scene, const Packing<D>& packing, const MethodSpec& spec,
                    int repeat, const std::vector<double>& reference, double reference_energy) {
  RunResult r;
  r.scene = scene.name;
  r.group = scene.group;
  r.dim = D;
  r.n = packing.size();
  r.method = spec.name;
  r.repeat = repeat;

  std::optional<Packing<D>> relaxed;          // frictional: the state the passes leave
  std::optional<System<D, T>> frictionless;   // frictionless: the system x moves in
  Eigen::VectorXd x;
  const auto t0 = Clock::now();
  long newton_from = -1;  // evaluations before the Newton stage of newton
  if constexpr (T::has_springs) {
    relaxed.emplace(packing);
    r.summary = relax_frictional_scene<D>(*relaxed, spec, r, t0, newton_from);
    r.force_evals = r.summary.force_evals;
    r.iterations = r.summary.iterations;
  } else if (spec.method == lm::Method::Newton) {
    frictionless.emplace(packing);
    x = System<D, T>::coordinates_of(packing);
    lm::Summary fs;
    r.summary = fire_then_newton<D>(*frictionless, x, spec.options, &r.trace, t0, &fs);
    r.start_residual = fs.max_residual;
    newton_from = fs.force_evals;
    r.force_evals = fs.force_evals + r.summary.force_evals;
    r.iterations = r.summary.iterations;
  } else {
    frictionless.emplace(packing);
    x = System<D, T>::coordinates_of(packing);
    TraceRecorder rec(r.trace, t0, 0);
    r.summary = lm::minimise(spec.method, *frictionless, x, spec.options, rec.callback());
    r.force_evals = r.summary.force_evals;
    r.iterations = r.summary.iterations;
  }
  r.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  r.trace.push_back({r.wall_seconds, r.force_evals, r.summary.max_residual});
  if (newton_from >= 0) {
    // Newton steps to 1e-13: the trace points after the first stage's end.
    long steps = 0;
    for (const auto& p : r.trace) {
      if (p.force_evals <= newton_from) continue;
      ++steps;
      if (p.residual < 1e-13) {
        r.newton_steps_to_1e13 = steps;
        break;
      }
    }
  }

  if constexpr (T::has_springs) {
    System<D, T> committed(*relaxed);
    record_physics(r, measure(committed, System<D, T>::coordinates_of(*relaxed), packing_fraction(*relaxed)));
    return r;
  }
  System<D, T>& system = *frictionless;
  record_physics(r, measure(system, x, packing_fraction(packing)));
  if (reference.empty()) return r;  // scaling runs: timing only
  // The minimum this run is in: its end polished by Newton (already polished for newton).
  Eigen::VectorXd own = x;
  if (spec.method != lm::Method::Newton) lm::newton<D>(system, own, newton_options());
  Eigen::VectorXd f;
  system.evaluate(own, f);
  const double e_own = system.totals().energy / r.n;
  r.energy_error = r.energy_per_particle - e_own;
  r.distance_to_own = rms_distance<D>(x, own);
  {
    const Eigen::VectorXd ref = Eigen::Map<const Eigen::VectorXd>(
        reference.data(), static_cast<Eigen::Index>(reference.size()));
    r.distance_to_reference = rms_distance<D>(own, ref);
    r.energy_to_reference = e_own - reference_energy;
  }
  return r;
}

}  // namespace

RunResult run_method(const Scene& scene, const MethodSpec& spec, int repeat,
                     const std::vector<double>& reference, double reference_energy) {
  return std::visit(
      [&](const auto& p) {
        constexpr int D = DimOf<std::decay_t<decltype(p)>>::value;
        return p.frictional()
                   ? run_typed<D, SpringTangential>(scene, p, spec, repeat, reference, reference_energy)
                   : run_typed<D, NoTangential>(scene, p, spec, repeat, reference, reference_energy);
      },
      scene.packing);
}

std::vector<double> reference_minimum(const Scene& scene, double* energy_per_particle) {
  return std::visit(
      [&](const auto& p) {
        constexpr int D = DimOf<std::decay_t<decltype(p)>>::value;
        System<D> system(p);
        Eigen::VectorXd x = System<D>::coordinates_of(p);
        lm::Options o;
        o.max_force_evals = 5'000'000;
        const lm::Summary s = fire_then_newton<D>(system, x, o, nullptr, Clock::now(), nullptr);
        // Newton ends at the round-off of the forces: about 1e-14 k_n d absolute, which is
        // 1e-12 of <f_n> at phi = 0.65 but 1e-10 just above jamming.
        if (!(s.max_force < 1e-12 || s.max_residual < 1e-10))
          throw RunError(fmt::format("bench: the reference of {} reached only {:.3e} ({})",
                                     scene.name, s.max_residual, lm::to_string(s.termination)));
        Eigen::VectorXd f;
        system.evaluate(x, f);
        *energy_per_particle = system.totals().energy / p.size();
        return std::vector<double>(x.data(), x.data() + x.size());
      },
      scene.packing);
}

std::vector<MethodSpec> suite_methods(long budget) {
  lm::Options o;
  o.max_force_evals = budget;
  return {{"fire", lm::Method::Fire, o},
          {"fire2006", lm::Method::Fire2006, o},
          {"cg", lm::Method::Cg, o},
          {"lbfgs", lm::Method::Lbfgs, o},
          {"lbfgs-lean", lm::Method::LbfgsLean, o},
          {"newton", lm::Method::Newton, o}};
}

std::vector<MethodSpec> probe_methods(long budget) {
  lm::Options o;
  o.max_force_evals = budget;
  o.fire_dt0 = 0.5;  // dt_max = 5: beyond the stability limit 2 / sqrt(k_max) of the stiffest modes
  lm::Options uncapped = o;
  uncapped.max_step = 1e3;
  return {{"fire_dt0.5", lm::Method::Fire, o},
          {"fire2006_dt0.5", lm::Method::Fire2006, o},
          {"fire_dt0.5_nocap", lm::Method::Fire, uncapped}};
}

std::vector<MethodSpec> frictional_probe_methods(long budget) {
  lm::Options o;
  o.max_force_evals = budget;
  return {{"fire_coulomb", lm::Method::Fire, o, true}};
}

}  // namespace loosepack::bench
