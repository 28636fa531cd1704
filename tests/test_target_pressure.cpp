// Packings at a target pressure and pressure ladders: the relaxed contact pressure against
// the target, balance (and the Coulomb bound with friction), the ladder's jamming point
// against the decompression's of the same random start, a ladder resumed from its
// checkpoint, and the refusals.
#include <cmath>
#include <numeric>

#include <catch2/catch.hpp>

#include "loosepack/core/errors.hpp"
#include "loosepack/energy/system.hpp"
#include "loosepack/protocol/decompression.hpp"
#include "loosepack/protocol/target_pressure.hpp"
#include "test_helpers.hpp"

using namespace loosepack;

namespace {

template <int D, class T>
double pressure_of(const Packing<D>& p) {
  System<D, T> system(p);
  Eigen::VectorXd f;
  system.evaluate(System<D, T>::coordinates_of(p), f);
  return system.totals().pressure;
}

}  // namespace

TEMPLATE_TEST_CASE_SIG("a frictionless packing relaxed to a target pressure has that pressure and balances",
                       "[pressure]", ((int D), D), 2, 3) {
  const double target = GENERATE(1e-2, 1e-4);
  Packing<D> p = test::random_scene<D>(D == 2 ? 256 : 200, D == 2 ? 0.86 : 0.66, 4);
  PressureSettings s;
  const PressureOutcome o = relax_to_pressure(p, target, s);
  CAPTURE(D, target, o.measures.pressure, o.box_steps, o.measures.phi);
  REQUIRE(o.converged);
  CHECK(std::abs(o.measures.pressure - target) <= s.pressure_tol * target);
  CHECK(o.measures.max_residual <= s.relax.options.tol);
  // The pressure of the state written, evaluated afresh.
  CHECK(pressure_of<D, NoTangential>(p) == Approx(o.measures.pressure).epsilon(1e-12));
  CHECK(o.measures.phi == packing_fraction(p));
}

TEST_CASE("a frictional packing relaxed to a target pressure has that pressure within the Coulomb cone",
          "[pressure][friction]") {
  Packing<2> p = test::random_scene<2>(128, 0.86, 2);
  // Balanced without friction first, then friction on: the start of a frictional relaxation.
  relax_to_pressure(p, 5e-3, PressureSettings{});
  p.mu = 0.5;
  PressureSettings s;
  const PressureOutcome o = relax_to_pressure(p, 1e-3, s);
  REQUIRE(o.converged);
  CHECK(std::abs(o.measures.pressure - 1e-3) <= s.pressure_tol * 1e-3);
  CHECK(o.measures.max_residual <= s.relax.options.tol);
  System<2, SpringTangential> system(p);
  for (const auto& c : system.contacts(System<2, SpringTangential>::coordinates_of(p)))
    CHECK(c.tangential_force.norm() <= (1.0 + 1e-9) * p.mu * c.normal_force);
}

TEST_CASE("the pressure ladder's jamming point is the decompression's of the same start, to within the "
          "spread between seeds", "[pressure][protocol]") {
  // Decompressions of seeds 1-4 (2D N = 256): their spread is the yardstick.
  std::vector<double> phi_c;
  DecompressionConfig config;
  config.dim = 2;
  config.n = 256;
  config.phi_init = default_phi_init(2);
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    config.seed = seed;
    auto progress = prepare_decompression<2>(config);
    continue_decompression<2>(config, progress, {});
    const auto result = decompression_result(config, progress);
    REQUIRE(result.fit.ok);
    phi_c.push_back(result.fit.phi_c);
  }
  const double mean = std::accumulate(phi_c.begin(), phi_c.end(), 0.0) / phi_c.size();
  double var = 0.0;
  for (double x : phi_c) var += (x - mean) * (x - mean);
  const double spread = std::sqrt(var / (phi_c.size() - 1));
  // The ladder from seed 1's random start, 1e-2 down to 1e-6, two rungs a decade.
  config.seed = 1;
  LadderConfig ladder;
  ladder.pressures = pressure_sweep("1e-2:1e-6:2");
  LadderProgress<2> progress;
  progress.state = random_start<2>(config);
  run_ladder(ladder, progress);
  REQUIRE(progress.rungs.size() == 9);
  for (const auto& r : progress.rungs) CHECK(r.converged);
  const JammingPointFit fit = ladder_fit(ladder, progress.rungs);
  REQUIRE(fit.ok);
  CAPTURE(phi_c[0], fit.phi_c, spread);
  CHECK(std::abs(fit.phi_c - phi_c[0]) < spread);
  CHECK(spread > 0.0);
}

TEST_CASE("a frictional ladder ends where the packing unjams before its pressure, on its last jammed state",
          "[pressure][friction]") {
  // A frictional packing unjams by a collapse at finite pressure.
  Packing<2> p = test::random_scene<2>(128, 0.86, 2);
  relax_to_pressure(p, 5e-3, PressureSettings{});
  p.mu = 1.0;
  LadderConfig ladder;
  ladder.pressures = pressure_sweep("1e-3:1e-8:1");
  LadderProgress<2> progress;
  progress.state = p;
  run_ladder(ladder, progress);
  REQUIRE(ladder_finished(ladder, progress));
  REQUIRE(progress.rungs.size() < ladder.pressures.size());  // the rungs below are not run
  const PressureOutcome& last = progress.rungs.back();
  REQUIRE(last.unjams);
  CHECK_FALSE(last.converged);
  CAPTURE(last.target, last.measures.pressure, last.measures.phi);
  // Left on the jammed side: above the target, balanced, the state it reports.
  CHECK(last.measures.pressure > last.target);
  // Balanced by the stopping rule, whose round-off floor is ~1e-8 of the forces at p ~ 1e-6.
  CHECK(last.measures.max_residual <= 1e-7);
  CHECK(pressure_of<2, SpringTangential>(progress.state) == Approx(last.measures.pressure).epsilon(1e-12));
  for (std::size_t k = 0; k + 1 < progress.rungs.size(); ++k) CHECK(progress.rungs[k].converged);
}

TEST_CASE("a pressure ladder resumed from its checkpoint equals an uninterrupted one", "[pressure]") {
  LadderConfig ladder;
  ladder.pressures = pressure_sweep("1e-2:1e-4:2");
  const Packing<2> start = test::random_scene<2>(128, 0.86, 7);
  LadderProgress<2> whole;
  whole.state = start;
  run_ladder(ladder, whole);
  LadderProgress<2> killed;
  killed.state = start;
  run_ladder<2>(ladder, killed, [](const LadderProgress<2>& p) { return p.rungs.size() < 2; });
  REQUIRE(killed.rungs.size() == 2);
  const auto checkpoint = nlohmann::json::parse(ladder_checkpoint_json(ladder, killed).dump());
  LadderProgress<2> resumed = ladder_progress_from_checkpoint<2>(checkpoint, "checkpoint");
  run_ladder(ladder_config_from_json(checkpoint.at("config"), "checkpoint"), resumed);
  REQUIRE(resumed.rungs.size() == whole.rungs.size());
  for (std::size_t k = 0; k < whole.rungs.size(); ++k) {
    CAPTURE(k);
    CHECK(resumed.rungs[k].measures.pressure == whole.rungs[k].measures.pressure);
    CHECK(resumed.rungs[k].measures.phi == whole.rungs[k].measures.phi);
    CHECK(resumed.rungs[k].force_evals == whole.rungs[k].force_evals);
  }
  CHECK(resumed.state.positions == whole.state.positions);
}

TEST_CASE("target pressures and ladders refuse bad values, naming them", "[pressure]") {
  Packing<2> p = test::random_scene<2>(64, 0.86, 1);
  CHECK_THROWS_WITH(relax_to_pressure(p, -1e-3, PressureSettings{}), Catch::Contains("got -0.001"));
  CHECK_THROWS_WITH(relax_to_pressure(p, std::nan(""), PressureSettings{}), Catch::Contains("got nan"));
  CHECK_THROWS_WITH(relax_to_pressure(p, 0.0, PressureSettings{}), Catch::Contains("> 0, got 0"));
  CHECK_THROWS_WITH(pressure_list("1e-3,abc"), Catch::Contains("'abc'"));
  CHECK_THROWS_WITH(pressure_list("1e-3,-1e-4"), Catch::Contains("'-1e-4'"));
  CHECK_THROWS_WITH(pressure_list("1e-4,1e-3"), Catch::Contains("must decrease"));
  CHECK_THROWS_WITH(pressure_sweep("1e-2:1e-6"), Catch::Contains("PMAX:PMIN:PER_DECADE"));
  CHECK_THROWS_WITH(pressure_sweep("1e-6:1e-2:4"), Catch::Contains("PMAX > PMIN > 0"));
  CHECK_THROWS_WITH(pressure_sweep("1e-2:1e-6:0"), Catch::Contains("got 0"));
  CHECK_THROWS_WITH(pressure_sweep("1e-2:1e-6:2.5"), Catch::Contains("got 2.5"));
  const auto sweep = pressure_sweep("1e-2:1e-6:4");
  REQUIRE(sweep.size() == 17);
  CHECK(sweep.front() == 1e-2);
  CHECK(sweep.back() == 1e-6);
  CHECK(sweep[4] == Approx(1e-3).epsilon(1e-14));
  PressureSettings bad;
  bad.pressure_tol = 0.0;
  std::string why;
  CHECK_FALSE(bad.is_valid(&why));
  CHECK_THAT(why, Catch::Contains("--pressure-tol must lie in (0, 1), got 0"));
}
