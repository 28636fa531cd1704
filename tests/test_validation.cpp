// Validation against known frictionless jamming results (label `validation`, minutes):
// 3D monodisperse N = 1024: phi_c ~ 0.64, z_c ~ 6 (O'Hern et al., PRE 68, 011306, 2003);
// 2D bidisperse 1:1.4 N = 1024: phi_c ~ 0.842, z_c ~ 4.
#include <cstdio>

#include <catch2/catch.hpp>

#include "loosepack/analysis/rattlers.hpp"
#include "loosepack/energy/system.hpp"
#include "loosepack/protocol/decompression.hpp"

using namespace loosepack;

namespace {

struct SeedResult {
  double phi_c;
  double z_c;
};

// Runs one decompression and checks its last jammed state: at least the isostatic number of
// contacts among non-rattlers, and every particle in force balance to the stated tolerance.
template <int D>
SeedResult decompress_and_check(std::uint64_t seed) {
  DecompressionConfig config;
  config.dim = D;
  config.n = 1024;
  config.seed = seed;
  config.phi_init = default_phi_init(D);
  auto progress = prepare_decompression<D>(config);
  continue_decompression<D>(config, progress, {});
  const auto result = decompression_result(config, progress);
  INFO("seed " << seed << ": phi_c " << result.fit.phi_c << " z_c " << result.fit.z_c);
  REQUIRE(result.converged);

  const auto& last = result.last_jammed;
  const int backbone = config.n - last.rattlers;
  CHECK(last.backbone_contacts >= D * (backbone - 1) + 1);

  System<D> system(progress.jammed);
  const Eigen::VectorXd x = System<D>::coordinates_of(progress.jammed);
  Eigen::VectorXd force;
  system.evaluate(x, force);
  const double bound = minimise::force_bound(system.force_scale(), config.minimiser, system.force_floor());
  CHECK(system.max_block_norm(force) <= bound);
  return {result.fit.phi_c, result.fit.z_c};
}

template <int D>
SeedResult mean_over_seeds() {
  SeedResult mean{0.0, 0.0};
  for (std::uint64_t seed : {1, 2, 3}) {
    const auto r = decompress_and_check<D>(seed);
    mean.phi_c += r.phi_c / 3.0;
    mean.z_c += r.z_c / 3.0;
    std::printf("%dD seed %d: phi_c %.6f z_c %.4f\n", D, static_cast<int>(seed), r.phi_c, r.z_c);
  }
  std::printf("%dD mean: phi_c %.6f z_c %.4f\n", D, mean.phi_c, mean.z_c);
  return mean;
}

}  // namespace

TEST_CASE("frictionless 3D monodisperse jamming point, N = 1024, 3 seeds", "[validation]") {
  const auto mean = mean_over_seeds<3>();
  CHECK(mean.phi_c >= 0.634);
  CHECK(mean.phi_c <= 0.644);
  CHECK(mean.z_c >= 5.85);
  CHECK(mean.z_c <= 6.10);
}

TEST_CASE("frictionless 2D bidisperse jamming point, N = 1024, 3 seeds", "[validation]") {
  const auto mean = mean_over_seeds<2>();
  CHECK(mean.phi_c >= 0.836);
  CHECK(mean.phi_c <= 0.848);
  CHECK(mean.z_c >= 3.85);
  CHECK(mean.z_c <= 4.10);
}
