#pragma once
// Periodic square (2D) or cubic (3D) box of side L, origin at 0, minimum-image convention.
#include <cmath>

#include "loosepack/core/vec.hpp"

namespace loosepack {

template <int D>
struct Box {
  double side = 1.0;

  double volume() const { return std::pow(side, D); }

  // Shortest periodic image of a separation vector (valid for |components| < 1.5 L).
  Vec<D> minimum_image(Vec<D> r) const {
    const double inv = 1.0 / side;
    for (int k = 0; k < D; ++k) r[k] -= side * std::nearbyint(r[k] * inv);
    return r;
  }

  // Position folded into [0, L) along every axis.
  Vec<D> wrap(Vec<D> x) const {
    for (int k = 0; k < D; ++k) {
      x[k] -= side * std::floor(x[k] / side);
      if (x[k] >= side) x[k] = 0.0;  // floor rounding can land exactly on L
    }
    return x;
  }
};

}  // namespace loosepack
