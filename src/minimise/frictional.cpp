#include "loosepack/minimise/frictional.hpp"

#include <chrono>
#include <limits>
#include <string>

#include "loosepack/core/errors.hpp"
#include "loosepack/energy/system.hpp"
#include "loosepack/minimise/minimise.hpp"

namespace loosepack::minimise {

namespace {
// The outer loop converges linearly (the start residual falls by 0.8-0.85 per pass on 3D
// N = 1024, mu = 0.2), and where a step sets the packing sliding it first rises for a
// few passes before falling again; where the packing collapses, the residual stays high
// while the energy falls from pass to pass. The loop counts as stalled after this many
// passes in a row with neither a start residual nor an energy below 0.9 of the last
// ones that counted as progress. (With 30, trials of 3D N = 1024, mu = 0.2, seed 2 near
// jamming stalled in their slide at residuals 1e-3 to 5e-3; with 100 that run brackets.)
constexpr int passes_without_progress = 100;
constexpr double progress_factor = 0.9;
// Inexact passes: a pass balances Pi to this fraction of the residual it starts from.
constexpr double inner_tol_factor = 0.1;
// Where the passes stall, FIRE on the Coulomb law continues from the committed state, at
// most this many times per relaxation. Passes can creep without end where a packing must
// slide far to balance: each pass's frozen limits hold back contacts whose f_n falls as
// they slide, and the commit fixes what they slipped (3D N = 1024, mu = 1, seed 2, a trial
// 2e-5 below phi = 0.59655: the start residual grows by 1.6 % a pass from 1.2e-6 under CG,
// and under Newton; FIRE on the Coulomb law alone balances it in 5,069 evaluations).
constexpr int coulomb_handovers = 3;
}  // namespace

template <int D>
Summary relax_frictional(Method method, Packing<D>& packing, const Options& o, const Callback& cb) {
  using Frictional = System<D, SpringTangential>;
  const auto t0 = std::chrono::steady_clock::now();
  std::string why;
  if (!o.is_valid(&why)) throw InputError("invalid minimiser options: " + why);
  long evals = 0, iterations = 0, passes = 0;
  double best = std::numeric_limits<double>::infinity();
  double lowest_energy = std::numeric_limits<double>::infinity();
  int without_progress = 0, handovers = 0;
  long coulomb_evals = 0, fire_handovers = 0;
  const auto finish = [&](Summary s) {
    s.method = method;
    s.force_evals = evals;
    s.iterations = iterations;
    s.outer_passes = passes;
    s.coulomb_evals = coulomb_evals;
    s.fire_handovers = fire_handovers;
    s.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return s;
  };
  const auto ending_at = [&](const detail::Measure& m, Termination t) {
    Summary s;
    s.termination = t;
    s.energy = m.energy;
    s.max_force = m.max_force;
    s.max_residual = m.residual();
    return finish(s);
  };
  // An ending short of balance reports the committed state under the Coulomb law (the
  // state the packing holds), not the inner residual on Pi.
  const auto committed_ending = [&](Termination t) {
    Frictional committed(packing);
    Eigen::VectorXd f;
    const double energy = committed.evaluate(Frictional::coordinates_of(packing), f);
    return ending_at(detail::measure(committed, energy, f), t);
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
    if (!detail::all_finite(energy, f)) return ending_at(start, Termination::Diverged);
    if (force_converged(start.max_force, start.force_scale, o, start.force_floor))
      return ending_at(start, Termination::Converged);
    // The references move only where progress is made, so that a slow steady fall counts.
    const bool balancing = start.residual() < progress_factor * best;
    const bool collapsing = start.energy < progress_factor * lowest_energy;
    if (balancing) best = start.residual();
    if (collapsing) lowest_energy = start.energy;
    if (balancing || collapsing) {
      without_progress = 0;
    } else {
      ++without_progress;
    }
    if (evals >= o.max_force_evals) return ending_at(start, Termination::BudgetExhausted);
    // The callback sees the evaluations of all passes so far.
    const long evals_before = evals;
    const Callback pass_cb = cb ? Callback([&cb, evals_before](const Progress& p) {
      Progress total = p;
      total.force_evals += evals_before;
      return cb(total);
    })
                                : Callback{};
    if (without_progress >= passes_without_progress || passes >= o.friction_max_passes) {
      if (handovers == coulomb_handovers) return ending_at(start, Termination::Stalled);
      ++handovers;
      Frictional coulomb(packing);
      Options fo = o;
      fo.max_force_evals = o.max_force_evals - evals;
      const Summary fs = minimise(Method::Fire, coulomb, x, fo, pass_cb);
      evals += fs.force_evals;
      coulomb_evals += fs.force_evals;
      iterations += fs.iterations;
      coulomb.store_state(x, packing);
      const bool goes_on = fs.converged() || fs.termination == Termination::Stalled ||
                           fs.termination == Termination::BudgetExhausted;
      if (!goes_on) return committed_ending(fs.termination);
      // The passes start over from FIRE's end (a converged one is accepted there).
      best = lowest_energy = std::numeric_limits<double>::infinity();
      without_progress = 0;
      continue;
    }
    Options inner = o;
    inner.max_force_evals = o.max_force_evals - evals;
    // A pass needs to balance Pi only a decade below the Coulomb-law residual it starts
    // from, since the limits it freezes are off by about that much (3D N = 1024, mu = 0.2,
    // a trial 6e-4 below its last jammed state, to balance from 9e-2: 5,600 evaluations
    // for 100 passes, against 19,000 at a hundredth and 45,000 for exact passes); the last
    // passes go to half the tolerance, so that a commit can start balanced.
    inner.tol = std::max(0.5 * o.tol, inner_tol_factor * start.residual());
    const Summary s = minimise(method, system, x, inner, pass_cb);
    ++passes;
    evals += s.force_evals;
    iterations += s.iterations;
    fire_handovers += s.fire_handovers;
    // Committed: the slip projected onto the cone of the pass's end, contacts formed in
    // the pass given springs, the reference moved. (Keeping the trial springs unprojected
    // between passes instead, the fixed point of a step with one commit, cycles: 3D
    // N = 1024, mu = 1, seed 1 stalled in every trial below phi = 0.611, p = 2e-2.)
    system.store_state(x, packing);
    // A pass whose inner solve stalls, or whose line search finds no lower Pi (its energy
    // changes fall below the round-off of the total near the minimum), still lowered Pi:
    // it is committed like a converged one, and the next pass starts from it. The rule on
    // passes without progress above ends the loop where that leads nowhere.
    const bool inexact_pass = s.termination == Termination::Stalled ||
                              s.termination == Termination::LineSearchFailed;
    if (!s.converged() && !inexact_pass) return committed_ending(s.termination);
  }
}

template Summary relax_frictional<2>(Method, Packing<2>&, const Options&, const Callback&);
template Summary relax_frictional<3>(Method, Packing<3>&, const Options&, const Callback&);

}  // namespace loosepack::minimise
