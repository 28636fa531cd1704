#pragma once
// Bulk modulus of a frictionless packing, B = -V dp/dV, from its Hessian: an isotropic
// strain e (x -> (1 + e) x, box included) changes the energy by
//   E'' = d^2E/de^2 = sum_c k_n r_c^2 - Xi^T H^-1 Xi,
// the affine part minus the relaxation of the positions, with Xi_i = sum_c k_n r_c n_c the
// force change per unit strain (n from j to i, minus on j) and H the stiffness on the
// backbone (rattlers and their contacts out, one particle pinned for the translations).
// With V = V0 (1 + e)^D, B = V d^2E/dV^2 = E'' / (D^2 V) + (D - 1) p / D.
#include "loosepack/core/packing.hpp"
#include "loosepack/rigidity/network.hpp"

namespace loosepack::rigidity {

struct BulkModulus {
  double bulk = 0.0;     // positions relaxed
  double affine = 0.0;   // positions carried affinely
  double pressure = 0.0; // the contact virial of every contact
};

// Throws InputError for a state without a rigid backbone (no contacts, every particle a
// rattler, or a backbone whose Hessian is singular: floppy, not jammed) or with friction.
template <int D>
BulkModulus bulk_modulus(const Packing<D>& packing);
// The same from the packing's contact network and its box volume.
template <int D>
BulkModulus bulk_modulus(const ContactNetwork<D>& net, double volume);

}  // namespace loosepack::rigidity
