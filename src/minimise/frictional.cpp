#include "loosepack/minimise/frictional.hpp"

#include <chrono>
#include <limits>
#include <string>

#include "loosepack/core/errors.hpp"
#include "loosepack/energy/system.hpp"
#include "loosepack/minimise/minimise.hpp"

namespace loosepack::minimise {

namespace {
// Passes in a row whose starting residual does not halve before the loop counts as stalled.
constexpr int passes_without_progress = 8;
}  // namespace

template <int D>
Summary relax_frictional(Method method, Packing<D>& packing, const Options& o, const Callback& cb) {
  using Frictional = System<D, SpringTangential>;
  const auto t0 = std::chrono::steady_clock::now();
  std::string why;
  if (!o.is_valid(&why)) throw InputError("invalid minimiser options: " + why);
  long evals = 0, iterations = 0, passes = 0;
  double best = std::numeric_limits<double>::infinity();
  int without_progress = 0;
  const auto finish = [&](Summary s) {
    s.method = method;
    s.force_evals = evals;
    s.iterations = iterations;
    s.outer_passes = passes;
    s.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return s;
  };
  for (;;) {
    Frictional system(packing);
    Eigen::VectorXd x = Frictional::coordinates_of(packing);
    system.freeze_limits(x);
    // The balance of the committed state under the Coulomb law.
    Eigen::VectorXd f;
    ++evals;
    const double energy = system.evaluate(x, f);
    const detail::Measure start = detail::measure(system, energy, f);
    Summary at_start;
    at_start.energy = start.energy;
    at_start.max_force = start.max_force;
    at_start.max_residual = start.residual();
    if (!detail::all_finite(energy, f)) {
      at_start.termination = Termination::Diverged;
      return finish(at_start);
    }
    if (force_converged(start.max_force, start.force_scale, o)) {
      at_start.termination = Termination::Converged;
      return finish(at_start);
    }
    if (start.residual() < 0.5 * best) {
      best = start.residual();
      without_progress = 0;
    } else {
      ++without_progress;
    }
    if (without_progress >= passes_without_progress || passes >= o.friction_max_passes) {
      at_start.termination = Termination::Stalled;
      return finish(at_start);
    }
    if (evals >= o.max_force_evals) {
      at_start.termination = Termination::BudgetExhausted;
      return finish(at_start);
    }
    Options inner = o;
    inner.max_force_evals = o.max_force_evals - evals;
    const Summary s = minimise(method, system, x, inner, cb);
    ++passes;
    evals += s.force_evals;
    iterations += s.iterations;
    system.store_state(x, packing);
    if (!s.converged()) return finish(s);
  }
}

template Summary relax_frictional<2>(Method, Packing<2>&, const Options&, const Callback&);
template Summary relax_frictional<3>(Method, Packing<3>&, const Options&, const Callback&);

}  // namespace loosepack::minimise
