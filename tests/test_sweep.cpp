#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>

#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "loosepack/core/errors.hpp"
#include "loosepack/sweep/aggregate.hpp"
#include "loosepack/sweep/plan.hpp"

using namespace loosepack;
using namespace loosepack::sweep;

TEST_CASE("a sweep plan lists every run once, seed by seed, and refuses bad settings", "[sweep]") {
  Plan plan;  // the default: 8 mu x 5 seeds x 2 scenes
  const auto tasks = tasks_of(plan, "/tmp/sweep");
  CHECK(tasks.size() == 80);
  std::set<std::string> names;
  for (const auto& t : tasks) names.insert(t.name);
  CHECK(names.size() == tasks.size());
  CHECK(tasks.front().name == "3d-n1024-mu10-quench-static-seed1");
  CHECK(tasks.back().name == "2d-n1024-mu0-quench-static-seed5");
  // Seed by seed: every setting at seed 1 before any at seed 2; within a seed 3D first.
  for (std::size_t k = 0; k < 16; ++k) CHECK(tasks[k].name.substr(tasks[k].name.size() - 5) == "seed1");
  CHECK(tasks[7].name == "3d-n1024-mu0-quench-static-seed1");
  CHECK(tasks[8].name == "2d-n1024-mu10-quench-static-seed1");
  CHECK(tasks[16].name == "3d-n1024-mu10-quench-static-seed2");
  CHECK(tasks.front().folder == std::filesystem::path("/tmp/sweep") / tasks.front().name);
  // Every task resumes or skips its run when started again.
  for (const auto& t : tasks) CHECK(std::find(t.args.begin(), t.args.end(), "--continue") != t.args.end());
  CHECK(parse_scene("2d-n512").dim == 2);
  CHECK(parse_scene("2d-n512").n == 512);
  CHECK_THROWS_AS(parse_scene("4d-n512"), InputError);
  CHECK_THROWS_AS(parse_scene("3d-n1"), InputError);
  CHECK_THROWS_AS(parse_scene("3d-n"), InputError);
  plan.mus = {0.1, -1.0};
  CHECK_THROWS_AS(tasks_of(plan, "/tmp"), InputError);
  plan.mus = {0.1, 0.1};
  CHECK_THROWS_AS(tasks_of(plan, "/tmp"), InputError);  // the same run twice
  plan.mus = {0.1};
  plan.histories = {"reset=0"};
  CHECK_THROWS_AS(tasks_of(plan, "/tmp"), InputError);
  plan.histories = {};
  CHECK_THROWS_AS(tasks_of(plan, "/tmp"), InputError);
}

TEST_CASE("a sweep passes its commit interval to the frictional runs only", "[sweep]") {
  const auto has_interval = [](const Task& t, const std::string& k) {
    const auto at = std::find(t.args.begin(), t.args.end(), "--commit-interval");
    return at != t.args.end() && std::next(at) != t.args.end() && *std::next(at) == k;
  };
  const auto mentions_interval = [](const Task& t) {
    return std::find(t.args.begin(), t.args.end(), "--commit-interval") != t.args.end();
  };
  Plan plan;
  plan.mus = {0.0, 0.5};
  plan.seeds = {1};
  for (const auto& t : tasks_of(plan, "/tmp")) CHECK_FALSE(mentions_interval(t));
  plan.commit_interval = 0;
  for (const auto& t : tasks_of(plan, "/tmp")) {
    INFO(t.name);
    if (t.name.find("-mu0-") != std::string::npos)
      CHECK_FALSE(mentions_interval(t));
    else
      CHECK(has_interval(t, "0"));
  }
  plan.commit_interval = -3;
  CHECK_THROWS_WITH(tasks_of(plan, "/tmp"), Catch::Contains("commit interval must be >= 0, got -3"));
}

TEST_CASE("mean and standard error over seeds", "[sweep]") {
  const auto m = mean_sem({1.0, 2.0, 3.0, 4.0});
  CHECK(m.mean == Approx(2.5));
  CHECK(m.sem == Approx(std::sqrt(5.0 / 3.0 / 4.0)));
  CHECK(std::isnan(mean_sem({7.0}).sem));  // one seed: no spread, not a zero error
}

TEST_CASE("runs are grouped by setting over seeds, with the last jammed state beside phi_c", "[sweep]") {
  std::vector<RunRecord> runs;
  for (std::uint64_t seed : {1, 2, 3}) {
    RunRecord r;
    r.dim = 3;
    r.n = 1024;
    r.mu = 1.0;
    r.seed = seed;
    r.prep = "frictional";
    r.history = "static";
    r.phi_c = 0.560 + 0.001 * seed;
    r.phi_last = 0.570 + 0.002 * seed;
    r.pressure_last = 1e-3 * seed;
    r.z_last = 4.0 + 0.1 * seed;
    r.isostatic = seed == 2;
    if (seed != 3) r.only_local_floppy = seed == 1;  // seed 3: a summary without the count
    r.fit_in_window = seed != 2;
    runs.push_back(r);
  }
  runs.push_back(runs.front());
  runs.back().mu = 0.0;
  const auto groups = group_stats(runs);
  REQUIRE(groups.size() == 2);
  const GroupStats& g = groups[1];  // mu = 1 sorts after mu = 0
  CHECK(g.key.mu == 1.0);
  CHECK(g.runs == 3);
  CHECK(g.isostatic == 1);
  CHECK(g.local_floppy_known == 2);
  CHECK(g.only_local_floppy == 1);
  CHECK(g.fit_in_window == 2);
  CHECK(g.phi_c.mean == Approx(0.562));
  CHECK(g.phi_last.mean == Approx(0.574));
  CHECK(g.phi_last.sem == Approx(0.002 / std::sqrt(3.0)));
  CHECK(g.pressure_last.mean == Approx(2e-3));
  CHECK(g.z_last.mean == Approx(4.2));
  CHECK(g.z_last.sem == Approx(0.1 / std::sqrt(3.0)));
}

TEST_CASE("a run's fit is in its window when its states reach the run's fit pressure", "[sweep]") {
  const auto root = std::filesystem::temp_directory_path() / "loosepack_test_fit_window";
  std::filesystem::remove_all(root);
  const auto write_run = [&](const std::string& name, double fit_pressure_max, double window) {
    const auto dir = root / name;
    std::filesystem::create_directories(dir);
    nlohmann::json s = {{"dim", 3}, {"n", 64}, {"mu", 1.0}, {"seed", 1}, {"prep", "frictional"},
                        {"history", "static"}, {"phi_c", 0.56}, {"z_c", 4.0}, {"converged", true},
                        {"fit", {{"pressure_max", fit_pressure_max}}},
                        {"last_jammed", {{"sliding_fraction", 0.1}, {"phi", 0.57}, {"pressure", 1e-5}, {"z", 4.1}}}};
    std::ofstream(dir / "summary.json") << s.dump();
    std::ofstream(dir / "trace.csv") << "phi,pressure,z\n0.57,1e-5,4.1\n";
    if (window > 0) std::ofstream(dir / "run.json") << nlohmann::json{{"fit_pressure_max", window}}.dump();
  };
  write_run("a", 8e-5, 0.0);   // the default window, 1e-4
  write_run("b", 3e-4, 0.0);   // fell back to states above it
  write_run("c", 3e-4, 1e-3);  // a run with a wider window
  const auto runs = read_runs({root}, nullptr);
  REQUIRE(runs.size() == 3);
  CHECK(runs[0].fit_in_window);
  CHECK_FALSE(runs[1].fit_in_window);
  CHECK(runs[2].fit_in_window);
  // A run.json that is not JSON is named, not read as a malformed summary.
  write_run("d", 3e-4, 0.0);
  std::ofstream(root / "d" / "run.json") << "{ not json";
  CHECK_THROWS_WITH(read_runs({root}, nullptr), Catch::Contains("d/run.json: malformed run settings"));
  std::filesystem::remove_all(root);
}

namespace {

// phi_c(mu) = 0.64 - 0.02 mu^0.6 and z_c(mu) = 6 - 0.5 mu^0.35 for mu <= 0.1, then values
// approaching their large-mu limits with dphi_inf = 0.3 dz_inf^1.5.
std::vector<GroupStats> synthetic_groups() {
  std::vector<GroupStats> groups;
  const auto add = [&](double mu, double phi, double z) {
    GroupStats g;
    g.key = {3, 1024, "frictional", "static", mu};
    g.runs = 5;
    g.phi_c.mean = phi;
    g.z_c.mean = z;
    groups.push_back(g);
  };
  add(0.0, 0.64, 6.0);
  for (double mu : {0.001, 0.01, 0.03, 0.1}) add(mu, 0.64 - 0.02 * std::pow(mu, 0.6), 6.0 - 0.5 * std::pow(mu, 0.35));
  const double z_inf = 4.0, phi_inf = 0.55;
  for (double mu : {0.2, 0.5, 1.0}) {
    const double dz = 0.8 / (1.0 + 3.0 * mu);
    add(mu, phi_inf + 0.3 * std::pow(dz, 1.5), z_inf + dz);
  }
  add(10.0, phi_inf, z_inf);
  return groups;
}

}  // namespace

TEST_CASE("power laws in mu recover the exponents of exact data", "[sweep]") {
  // A series at one mu beside them (the history sweep's) adds no law.
  auto groups = synthetic_groups();
  groups.push_back(groups.back());
  groups.back().key.history = "reset=2";
  const auto laws = power_laws(groups, PowerLawRanges{});
  REQUIRE(laws.size() == 4);
  for (const auto& l : laws) CHECK(l.history == "static");
  std::map<std::string, PowerLaw> by_name;
  for (const auto& l : laws) by_name[l.name] = l;
  CHECK(by_name["dphi_c0_vs_mu"].exponent == Approx(0.6).epsilon(1e-9));
  CHECK(by_name["dphi_c0_vs_mu"].prefactor == Approx(0.02).epsilon(1e-9));
  CHECK(by_name["dphi_c0_vs_mu"].points == 4);
  CHECK(by_name["dz_c0_vs_mu"].exponent == Approx(0.35).epsilon(1e-9));
  CHECK(by_name["dphi_c0_vs_dz_c0"].exponent == Approx(0.6 / 0.35).epsilon(1e-9));
  // mu = 0.1 enters the large-mu law too, where it does not follow 0.3 dz^1.5: the default
  // ranges overlap at 0.1, so ask for mu >= 0.2.
  const auto large = power_laws(synthetic_groups(), PowerLawRanges{0.1, 0.2});
  const auto inf = std::find_if(large.begin(), large.end(), [](const auto& l) { return l.name == "dphi_cinf_vs_dz_cinf"; });
  REQUIRE(inf != large.end());
  CHECK(inf->points == 3);
  CHECK(inf->exponent == Approx(1.5).epsilon(1e-9));
  CHECK(inf->prefactor == Approx(0.3).epsilon(1e-9));
  CHECK(inf->exponent_err == Approx(0.0).margin(1e-9));  // exact data: zero residual
  // Two points fix a line but not its error.
  const auto two = power_laws(synthetic_groups(), PowerLawRanges{0.1, 0.5});
  const auto inf2 = std::find_if(two.begin(), two.end(), [](const auto& l) { return l.name == "dphi_cinf_vs_dz_cinf"; });
  REQUIRE(inf2 != two.end());
  CHECK(inf2->points == 2);
  CHECK(std::isnan(inf2->exponent_err));
}

TEST_CASE("the scaling collapse recovers p ~ dphi and z - z_c ~ dphi^1/2", "[sweep]") {
  std::vector<RunRecord> runs;
  for (double mu : {0.0, 0.1, 1.0}) {
    RunRecord r;
    r.dim = 2;
    r.n = 512;
    r.mu = mu;
    r.prep = "frictional";
    r.history = "static";
    r.phi_c = 0.84 - 0.03 * mu;
    r.z_c = 4.0 - mu;
    for (double dphi = 1e-2; dphi > 1e-6; dphi *= 0.5)
      r.trace.push_back({r.phi_c + dphi, (0.2 + mu) * dphi, r.z_c + 3.0 * std::sqrt(dphi)});
    r.trace.push_back({r.phi_c - 1e-7, 0.0, r.z_c - 1.0});  // below phi_c: left out
    runs.push_back(r);
  }
  const auto c = collapse(runs);
  REQUIRE(c.size() == 1);
  CHECK(c[0].alpha == Approx(1.0).epsilon(0.02));  // prefactors differ between mu: scatter
  CHECK(c[0].beta == Approx(0.5).epsilon(1e-9));
  CHECK(c[0].pressure_points == 3 * 14);
}

TEST_CASE("a sweep passes --moduli to its frictionless runs only", "[sweep][moduli]") {
  const auto has_moduli = [](const Task& t) {
    return std::find(t.args.begin(), t.args.end(), "--moduli") != t.args.end();
  };
  Plan plan;
  plan.mus = {0.0, 0.5};
  plan.seeds = {1};
  for (const auto& t : tasks_of(plan, "/tmp")) CHECK_FALSE(has_moduli(t));
  plan.moduli = true;
  for (const auto& t : tasks_of(plan, "/tmp")) {
    INFO(t.name);
    CHECK(has_moduli(t) == (t.name.find("-mu0-") != std::string::npos));
  }
}

TEST_CASE("G/B against z - z_c recovers the exponent of exact data, frictionless runs with "
          "moduli only",
          "[sweep][moduli]") {
  // G/B = 0.3 (z - z_c)^0.9 over three seeds, each with its own z_c; a state without moduli,
  // one below z_c and one with G < 0 beside them are left out.
  std::vector<RunRecord> runs;
  for (std::uint64_t seed : {1, 2, 3}) {
    RunRecord r;
    r.dim = 2;
    r.n = 256;
    r.seed = seed;
    r.prep = "frictionless";
    r.history = "static";
    r.z_c = 3.9 + 0.02 * seed;
    r.has_moduli = true;
    int step = 0;
    for (double dz = 0.8; dz > 1e-2; dz *= 0.7, ++step) {
      const double bulk = 0.5 + 0.1 * seed + dz;
      r.moduli.push_back({step, 0.85, 1e-3, r.z_c + dz, bulk, bulk * 0.3 * std::pow(dz, 0.9)});
    }
    const double nan = std::nan("");
    r.moduli.push_back({step + 1, 0.84, 1e-6, r.z_c + 1e-3, nan, nan});
    r.moduli.push_back({step + 2, 0.84, 1e-7, r.z_c - 1e-3, 0.5, 1e-4});
    r.moduli.push_back({step + 3, 0.84, 1e-7, r.z_c + 1e-3, 0.5, -1e-4});
    runs.push_back(r);
  }
  RunRecord frictional = runs.front();  // mu > 0: no law, even with moduli
  frictional.mu = 0.5;
  runs.push_back(frictional);
  RunRecord without = runs.front();  // an older run: counted, left out
  without.seed = 4;
  without.has_moduli = false;
  without.moduli.clear();
  runs.push_back(without);

  const auto laws = moduli_laws(runs);
  REQUIRE(laws.size() == 1);
  const PowerLaw& l = laws[0];
  CHECK(l.name == "G_over_B_vs_dz");
  CHECK(l.dim == 2);
  CHECK(l.n == 256);
  CHECK(l.points == 3 * 13);
  CHECK(l.exponent == Approx(0.9).epsilon(1e-12));
  CHECK(l.prefactor == Approx(0.3).epsilon(1e-12));
  CHECK(l.exponent_err == Approx(0.0).margin(1e-12));
  CHECK(l.range == "mu = 0, z > z_c, G > 0; 3 runs");
  const ModuliCoverage c = moduli_coverage(runs);
  CHECK(c.with == 3);
  CHECK(c.without == 1);

  // Through run folders: moduli.csv read with its empty cells, and the aggregate's files.
  const auto root = std::filesystem::temp_directory_path() / "loosepack_test_moduli_aggregate";
  std::filesystem::remove_all(root);
  for (const auto& r : runs) {
    const auto dir = root / fmt::format("mu{}-seed{}", r.mu, r.seed);
    std::filesystem::create_directories(dir);
    nlohmann::json s = {{"dim", r.dim}, {"n", r.n}, {"mu", r.mu}, {"seed", r.seed}, {"prep", r.prep},
                        {"history", r.history}, {"phi_c", 0.84}, {"z_c", r.z_c}, {"converged", true},
                        {"last_jammed", {{"sliding_fraction", 0.0}, {"phi", 0.84}, {"pressure", 1e-7}, {"z", 4.0}}}};
    std::ofstream(dir / "summary.json") << s.dump();
    std::ofstream trace(dir / "trace.csv");
    trace << "phi,pressure,z\n";
    if (!r.has_moduli) {
      trace << "0.84,1e-7,4.0\n";
      continue;
    }
    std::ofstream moduli(dir / "moduli.csv");
    moduli << "step,phi,pressure,z,bulk_modulus,shear_modulus,bulk_modulus_affine,shear_modulus_affine,seconds\n";
    for (const auto& m : r.moduli) {
      trace << fmt::format("{:.17g},{:.17g},{:.17g}\n", m.phi, m.pressure, m.z);
      const auto cell = [](double x) { return std::isnan(x) ? std::string() : fmt::format("{:.17g}", x); };
      moduli << fmt::format("{},{:.17g},{:.17g},{:.17g},{},{},{},{},0.001\n", m.step, m.phi, m.pressure, m.z,
                            cell(m.bulk), cell(m.shear), cell(m.bulk), cell(m.shear));
    }
  }
  const auto read = read_runs({root}, nullptr);
  REQUIRE(read.size() == runs.size());
  const auto again = moduli_laws(read);
  REQUIRE(again.size() == 1);
  CHECK(again[0].points == 3 * 13);
  CHECK(again[0].exponent == Approx(0.9).epsilon(1e-9));
  const auto out = root / "aggregate";
  std::filesystem::create_directories(out);
  write_aggregate(read, PowerLawRanges{}, out);
  std::ifstream laws_csv(out / "power_laws.csv");
  const std::string laws_text((std::istreambuf_iterator<char>(laws_csv)), std::istreambuf_iterator<char>());
  CHECK_THAT(laws_text, Catch::Contains("2,256,frictionless,static,G_over_B_vs_dz,"));
  std::ifstream points(out / "moduli.csv");
  long lines = 0;
  for (std::string line; std::getline(points, line);) ++lines;
  CHECK(lines == 1 + 3 * 15);  // the header, and every state with moduli of the mu = 0 runs
  std::ifstream report(out / "report.md");
  const std::string report_text((std::istreambuf_iterator<char>(report)), std::istreambuf_iterator<char>());
  CHECK_THAT(report_text, Catch::Contains("3 frictionless runs with moduli.csv (1 without, left out)"));
  std::filesystem::remove_all(root);
}
