#pragma once
// Fixed-size vectors for a D-dimensional scene; D is always a template parameter.
#include <Eigen/Core>

namespace loosepack {

template <int D>
using Vec = Eigen::Matrix<double, D, 1>;

// Rotational degrees of freedom per particle: a scalar about z in 2D, a 3-vector in 3D.
template <int D>
inline constexpr int rotation_dofs = D == 2 ? 1 : 3;

template <int D>
using Rot = Eigen::Matrix<double, rotation_dofs<D>, 1>;

}  // namespace loosepack
