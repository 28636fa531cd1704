#pragma once
// Slow, obviously correct O(N^2) evaluation with explicit minimum image: the yardstick the
// neighbour-list path is tested against.
#include <vector>

#include <Eigen/Core>

#include "loosepack/core/packing.hpp"

namespace loosepack::reference {

template <int D>
double energy_and_forces(const Packing<D>& p, const Eigen::VectorXd& x, Eigen::VectorXd& force,
                         std::vector<std::pair<int, int>>* contacts = nullptr) {
  const int n = p.size();
  force.setZero(static_cast<Eigen::Index>(D) * n);
  double energy = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const Vec<D> r = p.box.minimum_image(x.template segment<D>(D * i) - x.template segment<D>(D * j));
      const double overlap = 0.5 * (p.diameters[i] + p.diameters[j]) - r.norm();
      if (overlap <= 0.0) continue;
      const Vec<D> f = p.kn * overlap * r.normalized();
      force.template segment<D>(D * i) += f;
      force.template segment<D>(D * j) -= f;
      energy += 0.5 * p.kn * overlap * overlap;
      if (contacts) contacts->emplace_back(i, j);
    }
  return energy;
}

}  // namespace loosepack::reference
