#pragma once
// Elastic constants of a frictionless packing from its Hessian. A deformation gradient
// F = I + e, applied affinely to the box and the positions, changes the energy by
//   (1/V) d^2E/de_ab de_cd = M_abcd = A_abcd - (1/V) Xi_ab^T H^-1 Xi_cd,
// the affine part A minus the relaxation of the positions, with
//   V A_abcd = sum_c (k_n r^2 + f_n r) n_a n_b n_c n_d - f_n r delta_ac n_b n_d,
//   Xi_ab,i  = sum_c (k_n r + f_n) n_a n_b n - f_n n_b e_a   (minus on j)
// the force change per unit e_ab, and H the stiffness on the backbone (rattlers and their
// contacts out, one particle pinned for the translations).
// Reported is the stress-strain tensor C_ijkl = d sigma_ij / dF_kl of the Cauchy stress
// (tension positive, analysis/stress.hpp), C = M + sigma_il delta_jk - sigma_ij delta_kl:
// - simple shear along k with gradient along l (k != l): d sigma_kl / d gamma = C_klkl;
// - bulk modulus B = -V dp/dV = sum_ik C_iikk / D^2;
// - shear modulus G, the isotropic average: (D sum_ij C_ijij - sum_ij C_iijj) / (D (D-1) (D+2)),
//   which is mu for an isotropic solid (for cubic symmetry in 3D, (C11 - C12 + 3 C44) / 5).
#include <Eigen/Core>

#include "loosepack/core/packing.hpp"
#include "loosepack/rigidity/network.hpp"

namespace loosepack::rigidity {

template <int D>
struct ElasticConstants {
  // Row i D + j, column k D + l.
  using Tensor = Eigen::Matrix<double, D * D, D * D>;
  Tensor relaxed = Tensor::Zero();  // positions relaxed
  Tensor affine = Tensor::Zero();   // positions carried affinely
  Eigen::Matrix<double, D, D> stress = Eigen::Matrix<double, D, D>::Zero();  // of every contact
  double pressure = 0.0;  // -tr(stress) / D

  double bulk() const { return bulk_of(relaxed); }
  double bulk_affine() const { return bulk_of(affine); }
  double shear() const { return shear_of(relaxed); }
  double shear_affine() const { return shear_of(affine); }
  // C_ijkl.
  double operator()(int i, int j, int k, int l) const { return relaxed(i * D + j, k * D + l); }

  static double bulk_of(const Tensor& c);
  static double shear_of(const Tensor& c);
};

// Throws InputError for a state without a rigid backbone (no contacts, every particle a
// rattler, or a backbone whose Hessian is singular: floppy, not jammed) or with friction.
template <int D>
ElasticConstants<D> elastic_constants(const Packing<D>& packing);
// The same from the packing's contact network and its box volume.
template <int D>
ElasticConstants<D> elastic_constants(const ContactNetwork<D>& net, double volume);

}  // namespace loosepack::rigidity
