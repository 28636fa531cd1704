#pragma once
// Scenes and configurations shared by the tests.
#include <cstdint>

#include "loosepack/core/packing.hpp"
#include "loosepack/protocol/decompression.hpp"

namespace loosepack::test {

// A random scene of n particles at packing fraction phi with the default diameters.
template <int D>
Packing<D> random_scene(int n, double phi, std::uint64_t seed) {
  return random_packing<D>(default_diameters<D>(n), phi, seed);
}

// A decompression with the defaults `loosepack decompress` applies when friction is on.
inline DecompressionConfig frictional_config(int dim, int n, double mu, std::uint64_t seed) {
  DecompressionConfig c;
  c.dim = dim;
  c.n = n;
  c.mu = mu;
  c.seed = seed;
  c.phi_init = default_phi_init(dim);
  c.resolution = frictional_resolution;
  c.minimiser.max_force_evals = frictional_max_force_evals;
  c.minimiser.stall_window = frictional_stall_window;
  c.commit_interval = frictional_commit_interval;
  return c;
}

}  // namespace loosepack::test
