#pragma once
// Scenes shared by the tests.
#include <cstdint>

#include "loosepack/core/packing.hpp"

namespace loosepack::test {

// A random scene of n particles at packing fraction phi with the default diameters.
template <int D>
Packing<D> random_scene(int n, double phi, std::uint64_t seed) {
  return random_packing<D>(default_diameters<D>(n), phi, seed);
}

}  // namespace loosepack::test
