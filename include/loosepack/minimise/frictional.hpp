#pragma once
// Frictional relaxation as a sequence of ordinary minimisations (DESIGN.md section 2). The
// Coulomb force has no potential once the limits mu f_n move with the overlaps, so each
// outer pass freezes every spring's slip limit at Y = mu f_n of the pass's start,
// minimises the step's incremental potential Pi with any method, and commits the springs:
// the slip projected onto the Coulomb cone of the end of the pass, contacts that formed in
// the pass given springs from there, the reference of the displacements moved to it. At a
// committed state the gradient of Pi with Y = mu f_n is the Coulomb-law force, so the
// packing is accepted once a pass starts balanced under that law, never by Pi alone. This
// is the Tresca fixed point of contact mechanics, with a commit per pass.
#include "loosepack/core/packing.hpp"
#include "loosepack/minimise/options.hpp"

namespace loosepack::minimise {

// Relaxes packing (in/out: its positions and committed springs) with method on Pi. The
// budget, stall window and callback apply to each pass's minimisation, the budget to all
// of them together; the callback's evaluation count is that of all passes so far.
// Ends Converged when a pass starts balanced (the stopping rule under the Coulomb law).
// A pass that stalls or whose line search fails is committed and followed by the next;
// any other inner ending (budget, divergence, callback) ends the loop with it. After
// friction_max_passes passes, or where neither the balance nor the energy at the start of
// the passes improves, FIRE on the Coulomb law continues from the committed state (its
// evaluations are Summary::coulomb_evals) and the passes start again; Stalled when that
// has happened coulomb_handovers times. The packing holds the state reached, committed, in
// every case.
template <int D>
Summary relax_frictional(Method method, Packing<D>& packing, const Options& o,
                         const Callback& cb = {});

}  // namespace loosepack::minimise
