#pragma once
// The compatibility map of one contact (DESIGN.md section 2) in arc-length rotations
// q = R theta: du = (dx_i - dx_j) + B(n) (q_i + q_j), with B(n) q = n x q (in 2D, with q
// about z, n x q z-hat = q (n_y, -n_x)).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "loosepack/core/vec.hpp"

namespace loosepack::rigidity {

template <int D>
using LeverMatrix = Eigen::Matrix<double, D, rotation_dofs<D>>;

// B(n): the relative contact displacement per unit arc-length rotation of either particle.
template <int D>
LeverMatrix<D> rotation_lever(const Vec<D>& n) {
  LeverMatrix<D> b;
  if constexpr (D == 2) {
    b << n[1], -n[0];
  } else {
    b << 0.0, -n[2], n[1],  //
        n[2], 0.0, -n[0],   //
        -n[1], n[0], 0.0;
  }
  return b;
}

// d(B(n)^T f)/dn at fixed f: how the generalised torque B^T f of a force f turns with n.
template <int D>
Eigen::Matrix<double, rotation_dofs<D>, D> lever_derivative(const Vec<D>& f) {
  Eigen::Matrix<double, rotation_dofs<D>, D> w;
  if constexpr (D == 2) {
    w << -f[1], f[0];  // B^T f = n_y f_x - n_x f_y
  } else {
    w << 0.0, -f[2], f[1],  // B^T f = f x n = [f]_x n
        f[2], 0.0, -f[0],   //
        -f[1], f[0], 0.0;
  }
  return w;
}

// An orthonormal basis of the tangent plane of n, as columns.
template <int D>
Eigen::Matrix<double, D, D - 1> tangent_basis(const Vec<D>& n) {
  Eigen::Matrix<double, D, D - 1> t;
  if constexpr (D == 2) {
    t << -n[1], n[0];
  } else {
    // Cross n with the axis it is least aligned with, then complete the triad.
    Vec<3> axis = Vec<3>::Zero();
    int k = 0;
    n.cwiseAbs().minCoeff(&k);
    axis[k] = 1.0;
    const Vec<3> t1 = n.cross(axis).normalized();
    t.col(0) = t1;
    t.col(1) = n.cross(t1);
  }
  return t;
}

}  // namespace loosepack::rigidity
