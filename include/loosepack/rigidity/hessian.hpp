#pragma once
// The stiffness matrix H = -dF/dz of a contact network at its reference configuration,
// z the coordinates of a DofMap and F the generalised forces (forces, then torque / R).
//
// Per contact (DESIGN.md section 5), with P = I - n n^T:
// - normal: k_n n n^T - (f_n / r) P on the positions (the prestress term included);
// - sticking frictional contacts: the tangential stiffness of f_t = -k_t xi_trial through
//   the compatibility map du = dx_i - dx_j + B(n)(q_i + q_j), plus the geometric terms of
//   the rotating normal: the transported spring T(xi_0) turns with n, and so does the lever
//   of the torque B(n)^T f_t. These make H unsymmetric (the tangential force is not a
//   gradient once n turns); they are of order |f_t| / r, like the normal prestress term;
// - sliding (fully mobilised) contacts: normal stiffness only, as DESIGN.md says: their
//   tangential force and torque count as fixed loads.
#include "loosepack/rigidity/dof_map.hpp"
#include "loosepack/rigidity/network.hpp"
#include "loosepack/rigidity/sparse.hpp"

namespace loosepack::rigidity {

// Contacts with an excluded particle are left out; pinned coordinates have no row or column.
template <int D>
SparseMatrix stiffness_matrix(const ContactNetwork<D>& network, const DofMap<D>& dofs);

// (H + H^T) / 2: the matrix of the second-order work z^T H z, which the eigenvalue counts use.
SparseMatrix symmetric_part(const SparseMatrix& h);

// max |H - H^T| / max |H| (0 for a frictionless network).
double relative_asymmetry(const SparseMatrix& h);

}  // namespace loosepack::rigidity
