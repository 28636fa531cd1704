#pragma once
// Newton polisher: the sparse Hessian of the contact network at x
// (rigidity/hessian.hpp), (H + lambda I) dx = F solved by CHOLMOD, a backtracking line
// search. It takes a nearly relaxed state to the round-off of the forces in a few steps;
// from far away it is merely a damped Newton method and costly per step.
#include <Eigen/Core>

#include "loosepack/energy/system.hpp"
#include "loosepack/minimise/options.hpp"

namespace loosepack::minimise {

// Minimises from x (in/out) with the shared stopping rule and budget; iterations are Newton
// steps. Each step solves (H + lambda I) dx = F from lambda = newton_shift x max_j sum_i |H_ij|: the
// shift is raised tenfold while H + lambda I has no Cholesky factor (prestress makes H
// indefinite away from a stable minimum; rattlers and translations make it singular) and a
// hundredfold when newton_max_backtracks halvings of dx find no point where the precise
// energy change (EnergyAnchor) satisfies Armijo or the force 2-norm falls. dx has its mean
// (a global translation) removed and is capped at max_step per particle. No acceptable step
// up to ten times that bound ends the run with LineSearchFailed; newton_stall_steps steps in
// a row that neither halve the best residual nor lower the energy by a tenth of F.dx (the
// round-off of the forces) with Stalled.
template <int D>
Summary newton(System<D, NoTangential>& system, Eigen::VectorXd& x, const Options& o,
               const Callback& cb = {});

// The same on a frictional system's incremental potential Pi (its slip limits as they are:
// frozen, for an ordinary minimisation), with the exact Hessian of
// energy/incremental_hessian.hpp; positions and rotations are its coordinates.
template <int D>
Summary newton(System<D, SpringTangential>& system, Eigen::VectorXd& x, const Options& o,
               const Callback& cb = {});

}  // namespace loosepack::minimise
