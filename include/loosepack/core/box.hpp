#pragma once
// Periodic square (2D) or cubic (3D) box of side L, origin at 0, minimum-image convention,
// optionally sheared (Lees-Edwards): the images across the y faces are displaced along x by
// shear * L, which is LAMMPS's tilt factor xy = shear * L. The lattice vectors are
// (L, 0, 0), (shear L, L, 0) and (0, 0, L); |shear| <= 1/2 keeps the minimum image exact.
#include <cmath>

#include "loosepack/core/vec.hpp"

namespace loosepack {

template <int D>
struct Box {
  double side = 1.0;
  double shear = 0.0;

  double volume() const { return std::pow(side, D); }
  bool sheared() const { return shear != 0.0; }

  // Distance between opposite faces, least over the axes: the x faces lean when sheared.
  double width() const { return sheared() ? side / std::sqrt(1.0 + shear * shear) : side; }

  // The lattice vector sum_d k_d a_d of the whole-image counts k.
  Vec<D> lattice(const double* k) const {
    Vec<D> shift;
    for (int d = 0; d < D; ++d) shift[d] = k[d] * side;
    if (sheared()) shift[0] += k[1] * shear * side;
    return shift;
  }

  // Shortest periodic image of a separation vector (exact for |r| < width() / 2; valid for
  // |components| < 1.5 L). The y images first, as they move x.
  Vec<D> minimum_image(Vec<D> r) const {
    const double inv = 1.0 / side;
    const double ny = std::nearbyint(r[1] * inv);
    r[1] -= side * ny;
    if (sheared()) r[0] -= shear * side * ny;
    r[0] -= side * std::nearbyint(r[0] * inv);
    if constexpr (D == 3) r[2] -= side * std::nearbyint(r[2] * inv);
    return r;
  }

  // Position folded into the box: y and z into [0, L), then x into [shear y, shear y + L).
  Vec<D> wrap(Vec<D> x) const {
    for (int k = D - 1; k >= 1; --k) {
      double image = std::floor(x[k] / side);
      x[k] -= side * image;
      if (x[k] >= side) {  // floor rounding can land exactly on L
        x[k] = 0.0;
        image += 1.0;
      }
      if (k == 1 && sheared()) x[0] -= shear * side * image;
    }
    const double lean = sheared() ? shear * x[1] : 0.0;
    double u = x[0] - lean;
    u -= side * std::floor(u / side);
    if (u >= side) u = 0.0;
    x[0] = sheared() ? u + lean : u;
    return x;
  }
};

}  // namespace loosepack
