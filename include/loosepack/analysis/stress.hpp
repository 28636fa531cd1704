#pragma once
// The contact (virial) stress of a packing, tension positive:
//   sigma_ab = -(1/V) sum_c r_a F_b,
// r = x_i - x_j through the contact's image and F = f_n n + f_t the force on i from j, so
// that an isotropically compressed packing has sigma = -p I with p its contact pressure.
#include <vector>

#include <Eigen/Core>

#include "loosepack/energy/system.hpp"

namespace loosepack {

template <int D>
using Stress = Eigen::Matrix<double, D, D>;

template <int D>
Stress<D> contact_stress(const std::vector<Contact<D>>& contacts, double volume) {
  Stress<D> sigma = Stress<D>::Zero();
  for (const auto& c : contacts) {
    const Vec<D> force = c.normal_force * c.normal + c.tangential_force;
    sigma -= (c.distance * c.normal) * force.transpose();
  }
  return sigma / volume;
}

}  // namespace loosepack
