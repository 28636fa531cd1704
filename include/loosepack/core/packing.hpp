#pragma once
// A scene: box, particle diameters and positions, material constants, and the committed
// contact springs (empty for frictionless scenes). This is what a state file holds.
#include <cstdint>
#include <vector>

#include "loosepack/core/box.hpp"

namespace loosepack {

// A committed tangential spring of the contact i < j, as carried between strain steps.
template <int D>
struct SpringRecord {
  int i = 0;
  int j = 0;
  Vec<D> spring = Vec<D>::Zero();
};

template <int D>
struct Packing {
  Box<D> box;
  std::vector<double> diameters;
  std::vector<Vec<D>> positions;
  double mu = 0.0;
  double kn = 1.0;
  double kt = 1.0;
  std::vector<SpringRecord<D>> springs;

  int size() const { return static_cast<int>(diameters.size()); }
  bool frictional() const { return mu > 0.0; }
};

// Volume (area in 2D) of a particle of diameter d.
template <int D>
double particle_volume(double d);

template <int D>
double solid_volume(const std::vector<double>& diameters);

template <int D>
double packing_fraction(const Packing<D>& p);

// Box side that gives packing fraction phi for these diameters.
template <int D>
double box_side_for(const std::vector<double>& diameters, double phi);

// Scales positions and box affinely so that the packing fraction becomes phi_new.
template <int D>
void scale_to_packing_fraction(Packing<D>& p, double phi_new);

// Default diameters: 3D monodisperse d = 1; 2D bidisperse 50:50, d = 1 and 1.4.
template <int D>
std::vector<double> default_diameters(int n);

// Uniformly random positions in a box at packing fraction phi, reproducible from seed on
// any platform (the uniform variate is built from raw 64-bit engine output).
template <int D>
Packing<D> random_packing(std::vector<double> diameters, double phi, std::uint64_t seed);

}  // namespace loosepack
