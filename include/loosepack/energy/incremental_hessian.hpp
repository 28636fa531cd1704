#pragma once
// The exact Hessian of a frictional system's incremental potential Pi (DESIGN.md section 2)
// at x, in the system's coordinates (positions, then arc-length rotations): normal,
// sticking and sliding contacts, the turning of the tangent plane and the rotations
// included. The force loop's force is minus the gradient of the same Pi, so this is minus
// its Jacobian. Symmetric; only the contacts' own slip limits (frozen or mu f_n) enter.
#include <Eigen/Core>

#include "loosepack/energy/system.hpp"
#include "loosepack/rigidity/sparse.hpp"

namespace loosepack {

template <int D>
rigidity::SparseMatrix incremental_hessian(System<D, SpringTangential>& system,
                                           const Eigen::VectorXd& x);

}  // namespace loosepack
