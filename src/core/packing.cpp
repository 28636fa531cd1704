#include "loosepack/core/packing.hpp"

#include <cmath>
#include <numbers>
#include <random>

namespace loosepack {

template <int D>
double particle_volume(double d) {
  if constexpr (D == 2) return std::numbers::pi * d * d / 4.0;
  else return std::numbers::pi * d * d * d / 6.0;
}

template <int D>
double solid_volume(const std::vector<double>& diameters) {
  double v = 0.0;
  for (double d : diameters) v += particle_volume<D>(d);
  return v;
}

template <int D>
double packing_fraction(const Packing<D>& p) {
  return solid_volume<D>(p.diameters) / p.box.volume();
}

template <int D>
double box_side_for(const std::vector<double>& diameters, double phi) {
  return std::pow(solid_volume<D>(diameters) / phi, 1.0 / D);
}

template <int D>
void scale_to_packing_fraction(Packing<D>& p, double phi_new) {
  const double factor = std::pow(packing_fraction(p) / phi_new, 1.0 / D);
  p.box.side *= factor;
  for (auto& x : p.positions) x *= factor;
}

template <int D>
std::vector<double> default_diameters(int n) {
  std::vector<double> d(static_cast<std::size_t>(n), 1.0);
  if constexpr (D == 2)
    for (int i = n / 2; i < n; ++i) d[static_cast<std::size_t>(i)] = 1.4;
  return d;
}

template <int D>
Packing<D> random_packing(std::vector<double> diameters, double phi, std::uint64_t seed) {
  Packing<D> p;
  p.box.side = box_side_for<D>(diameters, phi);
  p.diameters = std::move(diameters);
  std::mt19937_64 engine(seed);
  const auto uniform = [&engine] { return static_cast<double>(engine() >> 11) * 0x1.0p-53; };
  p.positions.resize(p.diameters.size());
  for (auto& x : p.positions)
    for (int k = 0; k < D; ++k) x[k] = uniform() * p.box.side;
  return p;
}

#define LOOSEPACK_INSTANTIATE(D)                                                         \
  template double particle_volume<D>(double);                                             \
  template double solid_volume<D>(const std::vector<double>&);                            \
  template double packing_fraction<D>(const Packing<D>&);                                 \
  template double box_side_for<D>(const std::vector<double>&, double);                    \
  template void scale_to_packing_fraction<D>(Packing<D>&, double);                        \
  template std::vector<double> default_diameters<D>(int);                                 \
  template Packing<D> random_packing<D>(std::vector<double>, double, std::uint64_t);
LOOSEPACK_INSTANTIATE(2)
LOOSEPACK_INSTANTIATE(3)

}  // namespace loosepack
