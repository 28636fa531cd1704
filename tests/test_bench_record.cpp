// The records of loosepack bench: a RunResult written as JSON and read back is the same run,
// bit for bit, NaN and trace included; a damaged record is refused, naming its source.
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include <catch2/catch.hpp>

#include "loosepack/bench/plan.hpp"
#include "loosepack/bench/record.hpp"
#include "loosepack/core/errors.hpp"

namespace lb = loosepack::bench;
namespace lm = loosepack::minimise;
using nlohmann::json;

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr double inf = std::numeric_limits<double>::infinity();

// Equal as stored: the same bits, so NaN equals NaN and -0 differs from 0.
bool same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Every field set, none to its default, with values that do not survive a short decimal print.
lb::RunResult full_run() {
  lb::RunResult r;
  r.scene = "s2d_086";
  r.group = "shared";
  r.dim = 2;
  r.n = 1024;
  r.method = "fire_dt0.5_nocap";
  r.repeat = 2;
  r.applicable = false;
  r.summary.method = lm::Method::Fire2006;
  r.summary.termination = lm::Termination::LineSearchFailed;
  r.summary.iterations = 12'345'678'901L;
  r.summary.force_evals = 23'456'789'012L;
  r.summary.energy = 1.0 / 3.0;
  r.summary.max_force = 2.0 / 7.0 * 1e-300;
  r.summary.max_residual = inf;
  r.summary.wall_seconds = 0.1 + 0.2;
  r.wall_seconds = 1e-7 / 3.0;
  r.force_evals = 9'007'199'254'740'993L;  // 2^53 + 1: not a double
  r.iterations = 77;
  r.trace = {{0.0, 1, 1.0 / 7.0}, {1e-3 / 3.0, 13, nan}, {2.5, 4'000'000'000L, -inf}};
  r.newton_steps_to_1e13 = 4;
  r.start_residual = std::nextafter(1e-6, 1.0);
  r.phi = 0.8600000000000001;
  r.pressure = -0.0;
  r.energy_per_particle = 5e-324;  // the smallest subnormal
  r.z = 4.466796875 + 1e-15;
  r.contacts = 2287;
  r.rattlers = 31;
  r.energy_error = nan;
  r.distance_to_own = 1.7976931348623157e308;
  r.distance_to_reference = nan;
  r.energy_to_reference = -1.0 / 9.0;
  return r;
}

void check_same(const lb::RunResult& a, const lb::RunResult& b) {
  CHECK(a.scene == b.scene);
  CHECK(a.group == b.group);
  CHECK(a.dim == b.dim);
  CHECK(a.n == b.n);
  CHECK(a.method == b.method);
  CHECK(a.repeat == b.repeat);
  CHECK(a.applicable == b.applicable);
  CHECK(a.summary.method == b.summary.method);
  CHECK(a.summary.termination == b.summary.termination);
  CHECK(a.summary.iterations == b.summary.iterations);
  CHECK(a.summary.force_evals == b.summary.force_evals);
  CHECK(same(a.summary.energy, b.summary.energy));
  CHECK(same(a.summary.max_force, b.summary.max_force));
  CHECK(same(a.summary.max_residual, b.summary.max_residual));
  CHECK(same(a.summary.wall_seconds, b.summary.wall_seconds));
  CHECK(same(a.wall_seconds, b.wall_seconds));
  CHECK(a.force_evals == b.force_evals);
  CHECK(a.iterations == b.iterations);
  REQUIRE(a.trace.size() == b.trace.size());
  for (std::size_t k = 0; k < a.trace.size(); ++k) {
    INFO("trace point " << k);
    CHECK(same(a.trace[k].seconds, b.trace[k].seconds));
    CHECK(a.trace[k].force_evals == b.trace[k].force_evals);
    CHECK(same(a.trace[k].residual, b.trace[k].residual));
  }
  CHECK(a.newton_steps_to_1e13 == b.newton_steps_to_1e13);
  CHECK(same(a.start_residual, b.start_residual));
  CHECK(same(a.phi, b.phi));
  CHECK(same(a.pressure, b.pressure));
  CHECK(same(a.energy_per_particle, b.energy_per_particle));
  CHECK(same(a.z, b.z));
  CHECK(a.contacts == b.contacts);
  CHECK(a.rattlers == b.rattlers);
  CHECK(same(a.energy_error, b.energy_error));
  CHECK(same(a.distance_to_own, b.distance_to_own));
  CHECK(same(a.distance_to_reference, b.distance_to_reference));
  CHECK(same(a.energy_to_reference, b.energy_to_reference));
}

// Through text, as a record goes through its file.
json through_text(const json& j) { return json::parse(j.dump(1)); }

std::string refusal(const json& j) {
  try {
    lb::record_from_json(j, "rec.json");
  } catch (const loosepack::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("a bench record reads back as the run it holds, every field and NaN included", "[bench]") {
  const lb::RunRecord record{"scaling", {true, 3, 200'000, 2}, full_run()};
  const json text = through_text(lb::record_to_json(record));
  CHECK(text.at("format") == lb::record_format);
  CHECK(text.at("run").at("energy_error").is_null());
  CHECK(text.at("run").at("summary").at("max_residual") == "inf");
  const lb::RunRecord back = lb::record_from_json(text, "rec.json");
  CHECK(back.kind == "scaling");
  CHECK(back.settings == record.settings);
  check_same(record.run, back.run);
  // Written again, the same text.
  CHECK(lb::record_to_json(back).dump(1) == text.dump(1));

  SECTION("a record without threads ran on one") {
    json older = text;
    older["settings"].erase("threads");
    CHECK(lb::record_from_json(older, "rec.json").settings.threads == 1);
    CHECK_FALSE(lb::record_from_json(older, "rec.json").settings == record.settings);
  }
  SECTION("a default run (NaN accuracy columns, empty trace) too") {
    lb::RunResult plain;
    plain.dim = 3;
    check_same(plain, lb::run_from_json(through_text(lb::run_to_json(plain)), "x"));
  }
  SECTION("every termination and method name") {
    for (auto t : {lm::Termination::Converged, lm::Termination::BudgetExhausted, lm::Termination::Stalled,
                   lm::Termination::LineSearchFailed, lm::Termination::Diverged,
                   lm::Termination::StoppedByCallback})
      for (auto m : {lm::Method::Fire, lm::Method::Cg, lm::Method::Lbfgs, lm::Method::LbfgsLean, lm::Method::Fire2006,
                     lm::Method::Newton}) {
        lb::RunResult r;
        r.dim = 2;
        r.summary.termination = t;
        r.summary.method = m;
        const auto back = lb::run_from_json(through_text(lb::run_to_json(r)), "x");
        CHECK(back.summary.termination == t);
        CHECK(back.summary.method == m);
      }
  }
}

TEST_CASE("a damaged bench record is refused with its source and the bad field", "[bench]") {
  const json good = lb::record_to_json({"suite", {false, 3, 1'000'000}, full_run()});
  const auto with = [&](auto change) {
    json j = good;
    change(j);
    return refusal(j);
  };
  CHECK(refusal(good).empty());
  const auto refused = [](const std::string& message, const std::string& part) {
    INFO(message);
    CHECK(message.rfind("rec.json: ", 0) == 0);
    CHECK(message.find(part) != std::string::npos);
  };
  refused(with([](json& j) { j["run"].erase("phi"); }), "no field 'phi'");
  refused(with([](json& j) { j["run"]["summary"].erase("termination"); }), "termination");
  refused(with([](json& j) { j["run"]["extra"] = 1; }), "unknown field 'extra'");
  refused(with([](json& j) { j["run"]["phi"] = "0.8"; }), "run.phi");
  refused(with([](json& j) { j["run"]["contacts"] = 1.5; }), "run.contacts");
  refused(with([](json& j) { j["run"]["n"] = 1e20; }), "run.n");
  refused(with([](json& j) { j["run"]["n"] = 3'000'000'000L; }), "run.n");
  refused(with([](json& j) { j["run"]["dim"] = 4; }), "run.dim");
  refused(with([](json& j) { j["run"]["summary"]["termination"] = "done"; }), "not a termination");
  refused(with([](json& j) { j["run"]["summary"]["method"] = "sgd"; }), "not a method");
  refused(with([](json& j) { j["run"]["trace"][1] = json::array({1, 2}); }), "run.trace[1]");
  refused(with([](json& j) { j["run"]["trace"][0][1] = -0.5; }), "run.trace[0][1]");
  refused(with([](json& j) { j["settings"].erase("budget"); }), "budget");
  refused(with([](json& j) { j["settings"]["threads"] = "two"; }), "settings.threads");
  refused(with([](json& j) { j["kind"] = "probe"; }), "kind");
  refused(with([](json& j) { j["format"] = "loosepack-bench-run/0"; }), "format");
  refused(refusal(json::array()), "expected an object");
}

TEST_CASE("a bench record's file name says kind, scene, method and repeat", "[bench]") {
  CHECK(lb::record_file_name("suite", "f3d_mu0.1", "fire_dt0.5", 2) == "suite-f3d_mu0.1-fire_dt0.5-2.json");
  CHECK(lb::record_file_name("scaling", "random3d_n256", "cg", 0) == "scaling-random3d_n256-cg-0.json");
}

TEST_CASE("the bench plan follows the filters and refuses unknown names", "[bench]") {
  lb::PlanConfig c;
  c.quick = true;
  c.repeats = 2;
  c.scenes_dir = LOOSEPACK_SCENES_DIR;
  c.scenes = {"f2d_mu0.5", "random3d_n256"};
  c.methods = {"newton", "cg"};
  const lb::Plan plan = lb::make_plan(c);
  REQUIRE(plan.scenes.size() == 2);
  // f2d_mu0.5: cg and newton twice each; scaling: cg and newton twice each.
  REQUIRE(plan.runs.size() == 8);
  CHECK(plan.runs[0].kind == "suite");
  CHECK(plan.runs[0].method.name == "cg");
  CHECK(plan.runs[1].repeat == 1);
  CHECK(plan.runs[2].method.name == "newton");
  CHECK(plan.runs[2].method.options.max_force_evals == 50'000);
  CHECK(plan.runs[3].repeat == 1);
  CHECK(plan.runs[4].kind == "scaling");
  CHECK(plan.scenes[plan.runs[4].scene].name == "random3d_n256");

  const auto message = [&](lb::PlanConfig bad) {
    try {
      lb::make_plan(bad);
    } catch (const loosepack::InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  lb::PlanConfig bad = c;
  bad.scenes = {"s9d_000"};
  CHECK_THAT(message(bad), Catch::Contains("unknown scene 's9d_000'") && Catch::Contains("s2d_086, nj2d_1e-4"));
  bad.scenes = {"s3d_070"};  // full suite only
  CHECK_THAT(message(bad), Catch::Contains("full suite only"));
  bad = c;
  bad.methods = {"fire_dt0.5"};  // the probes are not in the quick suite
  CHECK_THAT(message(bad), Catch::Contains("unknown method 'fire_dt0.5'"));
  bad.quick = false;
  bad.scenes = {"f2d_mu0.5"};  // a probe, but not on this scene
  CHECK_THAT(message(bad), Catch::Contains("--scene f2d_mu0.5: no run"));
  // FIRE on the Coulomb law: a probe of the frictional scenes of the full suite only.
  lb::PlanConfig coulomb = c;
  coulomb.quick = false;
  coulomb.scenes = {"f2d_mu0.5"};
  coulomb.methods = {"fire_coulomb"};
  const lb::Plan probes = lb::make_plan(coulomb);
  REQUIRE(probes.runs.size() == 2);
  CHECK(probes.runs[0].method.coulomb);
  CHECK(probes.runs[0].method.options.max_force_evals == 300'000);
  coulomb.scenes = {"s3d_065"};
  CHECK_THAT(message(coulomb), Catch::Contains("--scene s3d_065: no run"));
  coulomb.quick = true;
  coulomb.scenes = {"f2d_mu0.5"};
  CHECK_THAT(message(coulomb), Catch::Contains("unknown method 'fire_coulomb'"));
}
