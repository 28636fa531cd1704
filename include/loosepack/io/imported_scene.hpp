#pragma once
// What a file of another tool (LAMMPS data, extended XYZ) holds of a state: its dimension,
// box, diameters and positions, before D is chosen. Material constants are not in those
// files; the caller gives them.
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include "loosepack/core/packing.hpp"

namespace loosepack {

struct ImportedScene {
  int dim = 3;
  // The dimension was written in the file (loosepack's own LAMMPS header), not inferred.
  bool dim_stated = false;
  double side = 0.0;
  double shear = 0.0;  // Lees-Edwards shear of the box: the tilt xy over the side
  std::vector<double> diameters;
  std::vector<std::array<double, 3>> positions;  // shifted to the box origin 0; z = 0 in 2D
};

// Material constants of an imported state; the defaults of a loosepack state (DESIGN.md 7).
struct Material {
  double mu = 0.0;
  double kn = 1.0;
  double kt = 1.0;
};

// The shear of a box of side L whose second lattice vector is tilted by xy along x, for
// |xy| <= L / 2: xy / L, moved by an ulp when that lets shear * L give xy back, so that a
// tilt read and written again keeps its bits. (A tilt can come from several shears; a
// loosepack file states its own.)
inline double shear_of_tilt(double xy, double side) {
  const double shear = xy / side;
  if (shear * side == xy) return shear;
  for (const double next : {std::nextafter(shear, 1.0), std::nextafter(shear, -1.0)})
    if (next * side == xy && std::abs(next) <= 0.5) return next;
  return shear;
}

// The packing of a scene read with dim == D, positions wrapped into the box.
template <int D>
Packing<D> to_packing(const ImportedScene& scene, const Material& material = {}) {
  Packing<D> p;
  p.box.side = scene.side;
  p.box.shear = scene.shear;  // before wrapping: it moves the x images of the y faces
  p.diameters = scene.diameters;
  p.positions.reserve(scene.positions.size());
  for (const auto& x : scene.positions) {
    Vec<D> v;
    for (int k = 0; k < D; ++k) v[k] = x[static_cast<std::size_t>(k)];
    p.positions.push_back(p.box.wrap(v));
  }
  p.mu = material.mu;
  p.kn = material.kn;
  p.kt = material.kt;
  return p;
}

}  // namespace loosepack
