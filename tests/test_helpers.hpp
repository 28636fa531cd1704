#pragma once
// Scenes and configurations shared by the tests.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <random>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

#include "loosepack/analysis/rattlers.hpp"
#include "loosepack/core/packing.hpp"
#include "loosepack/energy/system.hpp"
#include "loosepack/minimise/options.hpp"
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

// FIRE on the Coulomb-law force for the frictional relaxations: the solver whose stalls the
// protocol's remedies (damped dynamics, spring commits, retries at half the step) serve.
inline void use_coulomb_fire(DecompressionConfig& c) {
  c.friction_method = minimise::Method::Fire;
  c.friction_solver = "coulomb";
}

// Force and torque balance of every non-rattler to the stopping rule of o (with the
// system's round-off floor), and the Coulomb bound of every contact, at a committed
// frictional state, under the Coulomb law.
template <int D>
void check_frictional_state(const Packing<D>& p, const minimise::Options& o) {
  System<D, SpringTangential> system(p);
  const Eigen::VectorXd x = System<D, SpringTangential>::coordinates_of(p);
  Eigen::VectorXd f;
  system.evaluate(x, f);
  std::vector<std::pair<int, int>> pairs;
  for (const auto& c : system.contacts(x)) {
    pairs.emplace_back(c.i, c.j);
    CHECK(c.tangential_force.norm() <= p.mu * c.normal_force * (1.0 + 1e-12));
  }
  const auto coordination = find_rattlers(p.size(), pairs, rattler_min_contacts(D, true));
  const double bound = minimise::force_bound(system.force_scale(), o, system.force_floor());
  constexpr int R = rotation_dofs<D>;
  double worst_force = 0.0, worst_torque = 0.0;
  for (int i = 0; i < p.size(); ++i) {
    if (coordination.rattler[static_cast<std::size_t>(i)]) continue;
    worst_force = std::max(worst_force, f.template segment<D>(D * i).norm());
    worst_torque = std::max(worst_torque, f.template segment<R>(D * p.size() + R * i).norm());
  }
  CHECK(worst_force <= bound);
  CHECK(worst_torque <= bound);
}

// Bitwise equality, where the tests promise the same bits.
inline bool same_bits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}
inline bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Entries uniform in [-1, 1).
inline Eigen::VectorXd random_vector(Eigen::Index n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd v(n);
  for (Eigen::Index k = 0; k < n; ++k) v[k] = u(rng);
  return v;
}

}  // namespace loosepack::test
