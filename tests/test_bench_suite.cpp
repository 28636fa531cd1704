// The benchmark runner: what one run reports, and the CSV it writes.
#include <filesystem>
#include <fstream>
#include <string>

#include <catch2/catch.hpp>

#include "loosepack/bench/suite.hpp"

namespace lb = loosepack::bench;
namespace lm = loosepack::minimise;

namespace {

lb::MethodSpec spec(const std::string& name) {
  for (const auto& m : lb::suite_methods(200'000))
    if (m.name == name) return m;
  FAIL("no method " << name);
  return {};
}

int lines_of(const std::filesystem::path& p) {
  std::ifstream f(p);
  int n = 0;
  for (std::string line; std::getline(f, line);) ++n;
  return n;
}

}  // namespace

TEST_CASE("a bench run reports its minimum, its distance to it and a trace", "[bench]") {
  const lb::Scene scene = lb::random_scene(2, 128, 0.9, 3);
  double e_ref = 0.0;
  const auto ref = lb::reference_minimum(scene, &e_ref);
  REQUIRE(ref.size() == 2 * 128);
  CHECK(e_ref > 0.0);
  for (const char* name : {"fire", "fire2006", "cg", "lbfgs", "lbfgs-lean", "newton"}) {
    INFO(name);
    const lb::RunResult r = lb::run_method(scene, spec(name), 0, ref, e_ref);
    // Newton polishes to the round-off floor of the forces, where it converges too.
    CHECK(r.summary.converged());
    CHECK(r.applicable);
    CHECK(r.n == 128);
    CHECK(r.force_evals >= r.summary.force_evals);
    CHECK(r.phi == Approx(0.9));
    CHECK(r.contacts > 0);
    // Stopped at 1e-9 of <f_n>: above its polished minimum by little, and close to it.
    CHECK(r.energy_error >= -1e-15);
    CHECK(r.energy_error < 1e-12);
    CHECK(r.distance_to_own < 1e-6);
    CHECK(std::isfinite(r.distance_to_reference));
    REQUIRE(r.trace.size() >= 2);
    for (std::size_t k = 1; k < r.trace.size(); ++k) {
      CHECK(r.trace[k].force_evals >= r.trace[k - 1].force_evals);
      CHECK(r.trace[k].seconds >= r.trace[k - 1].seconds);
    }
    CHECK(r.trace.back().residual == r.summary.max_residual);
  }
  const lb::RunResult n = lb::run_method(scene, spec("newton"), 0, ref, e_ref);
  CHECK(n.start_residual <= lb::polish_from);
  CHECK(n.summary.max_residual < 1e-11);
  // The Newton stage starts from FIRE's end: the same minimum as the FIRE reference.
  CHECK(n.distance_to_reference < 1e-9);
}

TEST_CASE("every method relaxes a frictional scene in outer passes, newton from CG's end", "[bench]") {
  lb::Scene scene = lb::random_scene(2, 32, 0.9, 3);
  std::get<loosepack::Packing<2>>(scene.packing).mu = 0.5;
  for (const char* name : {"fire", "cg", "lbfgs", "lbfgs-lean", "newton"}) {
    INFO(name);
    const lb::RunResult r = lb::run_method(scene, spec(name), 0, {}, 0.0);
    INFO(r.summary.brief_report());
    CHECK(r.applicable);
    // L-BFGS without an energy anchor for Pi: NLopt's line search runs into the round-off
    // of Pi near 1e-9 and its passes stop making progress (here: stalled at 2.1e-9 after
    // 117 passes). It must end stalled there, never reported as balanced.
    if (std::string(name) == "lbfgs" && !r.summary.converged())
      CHECK(r.summary.termination == loosepack::minimise::Termination::Stalled);
    else
      CHECK(r.summary.converged());
    CHECK(r.summary.outer_passes >= 1);
    CHECK(r.force_evals == r.summary.force_evals);
    CHECK(r.contacts > 0);
    REQUIRE(r.trace.size() >= 2);
    for (std::size_t k = 1; k < r.trace.size(); ++k)
      CHECK(r.trace[k].force_evals >= r.trace[k - 1].force_evals);
    if (std::string(name) == "newton") CHECK(r.start_residual <= lb::polish_from);
  }
}

TEST_CASE("fire_coulomb relaxes a frictional scene on the Coulomb-law force, without passes", "[bench]") {
  lb::Scene scene = lb::random_scene(2, 32, 0.9, 3);
  std::get<loosepack::Packing<2>>(scene.packing).mu = 0.5;
  const auto probes = lb::frictional_probe_methods(200'000);
  REQUIRE(probes.size() == 1);
  REQUIRE(probes[0].coulomb);
  const lb::RunResult r = lb::run_method(scene, probes[0], 0, {}, 0.0);
  INFO(r.summary.brief_report());
  CHECK(r.method == "fire_coulomb");
  CHECK(r.summary.method == lm::Method::Fire);
  CHECK(r.summary.outer_passes == 0);
  CHECK(r.summary.converged());
  CHECK(r.contacts > 0);
  CHECK(r.force_evals == r.summary.force_evals);
}

TEST_CASE("the suite's CSV has one row per run and per scene and method", "[bench]") {
  const lb::Scene scene = lb::random_scene(3, 64, 0.7, 2);
  lb::SuiteResult result;
  for (int k = 0; k < 3; ++k) result.runs.push_back(lb::run_method(scene, spec("fire"), k, {}, 0.0));
  result.runs.push_back(lb::run_method(scene, spec("cg"), 0, {}, 0.0));
  result.scaling.push_back(result.runs.front());
  const auto dir = std::filesystem::temp_directory_path() / "loosepack_test_bench_csv";
  std::filesystem::remove_all(dir);
  lb::write_csv(result, dir);
  CHECK(lines_of(dir / "runs.csv") == 1 + 4);
  CHECK(lines_of(dir / "summary.csv") == 1 + 2);
  CHECK(lines_of(dir / "scaling.csv") == 1 + 1);
  CHECK(lines_of(dir / "traces.csv") > 1);
  std::ifstream f(dir / "summary.csv");
  std::string header;
  std::getline(f, header);
  CHECK(header.rfind("scene,group,dim,n,method,termination,wall_seconds,force_evals", 0) == 0);
  std::filesystem::remove_all(dir);
}
