// Size distributions of the random start (--dist, --diameters): spellings, draws, the file
// of diameters, the box check, and a polydisperse decompression that ends isostatic.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>

#include <catch2/catch.hpp>

#include "loosepack/core/errors.hpp"
#include "loosepack/core/size_distribution.hpp"
#include "loosepack/energy/system.hpp"
#include "loosepack/minimise/minimise.hpp"
#include "loosepack/protocol/checkpoint.hpp"
#include "loosepack/protocol/decompression.hpp"
#include "loosepack/rigidity/analyse.hpp"

using namespace loosepack;
namespace fs = std::filesystem;

namespace {

double mean_of(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double sd_of(const std::vector<double>& v) {
  const double m = mean_of(v);
  double ss = 0.0;
  for (double x : v) ss += (x - m) * (x - m);
  return std::sqrt(ss / static_cast<double>(v.size() - 1));
}

fs::path write_text(const std::string& name, const std::string& text) {
  const fs::path path = fs::temp_directory_path() / ("loosepack_test_" + name);
  std::ofstream(path) << text;
  return path;
}

DecompressionConfig config_of(int dim, int n, const std::string& dist) {
  DecompressionConfig c;
  c.dim = dim;
  c.n = n;
  c.phi_init = default_phi_init(dim);
  c.size_distribution = dist;
  return c;
}

}  // namespace

TEST_CASE("size distributions: every spelling parses and a bad one names its value", "[sizes]") {
  using Kind = SizeDistribution::Kind;
  CHECK(parse_size_distribution("default").kind == Kind::Default);
  CHECK(parse_size_distribution("mono").kind == Kind::Mono);
  const auto b = parse_size_distribution("bidisperse:1.4");
  CHECK((b.kind == Kind::Bidisperse && b.first == 1.4 && b.second == 0.5));
  CHECK(parse_size_distribution("bidisperse:2:0.3").second == 0.3);
  const auto u = parse_size_distribution("uniform:0.8:1.2");
  CHECK((u.kind == Kind::Uniform && u.first == 0.8 && u.second == 1.2));
  const auto l = parse_size_distribution("lognormal:1:0.2");
  CHECK((l.kind == Kind::Lognormal && l.first == 1.0 && l.second == 0.2));
  CHECK(parse_size_distribution("file:/a:b").path == "/a:b");

  const std::vector<std::pair<std::string, std::string>> bad{
      {"bidisperse:0.5", "RATIO (large over small diameter) must be >= 1, got 0.5"},
      {"bidisperse:1.4:0", "FRACTION (of small particles) must lie in (0, 1), got 0"},
      {"bidisperse:1.4:1", "must lie in (0, 1), got 1"},
      {"bidisperse:-2", "must be >= 1, got -2"},
      {"uniform:0:1", "MIN must be > 0, got 0"},
      {"uniform:-1:1", "MIN must be > 0, got -1"},
      {"uniform:1.2:0.8", "MAX must be >= MIN (1.2), got 0.8"},
      {"lognormal:0:0.1", "MEAN must be > 0, got 0"},
      {"lognormal:1:-0.1", "SIGMA (of ln d) must be >= 0, got -0.1"},
      {"lognormal:1:nan", "SIGMA must be a finite number, got 'nan'"},
      {"uniform:1:inf", "MAX must be a finite number, got 'inf'"},
      {"uniform:1:x", "got 'x'"},
      {"uniform:1", "expected uniform:MIN:MAX"},
      {"mono:2", "expected mono, without values"},
      {"polydisperse", "--dist must be default, mono"},
      {"", "--dist must be"},
      {"file:", "no file named"},
  };
  for (const auto& [spec, message] : bad) {
    INFO(spec);
    CHECK_THROWS_AS(parse_size_distribution(spec), InputError);
    CHECK_THROWS_WITH(parse_size_distribution(spec), Catch::Contains(message));
  }
}

TEST_CASE("size distributions: default and mono are today's diameters; bidisperse counts", "[sizes]") {
  CHECK(draw_diameters(parse_size_distribution("default"), 2, 101, 1) == default_diameters<2>(101));
  CHECK(draw_diameters(parse_size_distribution("default"), 3, 101, 1) == default_diameters<3>(101));
  CHECK(draw_diameters(parse_size_distribution("mono"), 3, 50, 7) == default_diameters<3>(50));
  // The default 2D scene is bidisperse 1:1.4, half small.
  for (int n : {2, 7, 64, 1025})
    CHECK(draw_diameters(parse_size_distribution("bidisperse:1.4"), 2, n, 3) == default_diameters<2>(n));
  const auto d = draw_diameters(parse_size_distribution("bidisperse:2:0.3"), 3, 1000, 1);
  CHECK(std::count(d.begin(), d.end(), 1.0) == 300);
  CHECK(std::count(d.begin(), d.end(), 2.0) == 700);
}

TEST_CASE("size distributions: drawn diameters follow their distribution, reproducibly", "[sizes]") {
  const int n = 20000;
  const auto u = draw_diameters(parse_size_distribution("uniform:0.8:1.2"), 3, n, 5);
  CHECK(*std::min_element(u.begin(), u.end()) >= 0.8);
  CHECK(*std::max_element(u.begin(), u.end()) <= 1.2);
  // Mean 1 and standard deviation 0.4 / sqrt(12): within 5 standard errors.
  const double sd = 0.4 / std::sqrt(12.0);
  CHECK(std::abs(mean_of(u) - 1.0) < 5.0 * sd / std::sqrt(n));
  CHECK(std::abs(sd_of(u) - sd) < 0.02 * sd);

  const double sigma = 0.25;
  const auto l = draw_diameters(parse_size_distribution("lognormal:1.1:0.25"), 3, n, 5);
  std::vector<double> logs;
  for (double x : l) logs.push_back(std::log(x));
  // Mean diameter 1.1: sd of d is 1.1 sqrt(exp(sigma^2) - 1); ln d has sd sigma.
  const double sd_d = 1.1 * std::sqrt(std::exp(sigma * sigma) - 1.0);
  CHECK(std::abs(mean_of(l) - 1.1) < 5.0 * sd_d / std::sqrt(n));
  CHECK(std::abs(sd_of(logs) - sigma) < 5.0 * sigma / std::sqrt(2.0 * n));
  CHECK(std::abs(mean_of(logs) - (std::log(1.1) - 0.5 * sigma * sigma)) < 5.0 * sigma / std::sqrt(n));

  CHECK(draw_diameters(parse_size_distribution("lognormal:1.1:0.25"), 3, 100, 5) ==
        std::vector<double>(l.begin(), l.begin() + 100));
  CHECK(draw_diameters(parse_size_distribution("lognormal:1.1:0.25"), 3, 100, 6) !=
        std::vector<double>(l.begin(), l.begin() + 100));
  // SIGMA 0 and MIN = MAX are monodisperse.
  CHECK(draw_diameters(parse_size_distribution("lognormal:1:0"), 2, 10, 1) == std::vector<double>(10, 1.0));
  CHECK(draw_diameters(parse_size_distribution("uniform:1.3:1.3"), 2, 10, 1) == std::vector<double>(10, 1.3));
}

TEMPLATE_TEST_CASE_SIG("size distributions: the positions of a seed do not depend on the diameters",
                       "[sizes]", ((int D), D), 2, 3) {
  auto a = config_of(D, 200, "default");
  auto b = config_of(D, 200, "lognormal:1:0.2");
  const auto pa = random_start<D>(a);
  const auto pb = random_start<D>(b);
  REQUIRE(pa.diameters != pb.diameters);
  // The same uniform variates, scaled by each box.
  for (int i = 0; i < 200; ++i)
    CHECK((pa.positions[i] / pa.box.side - pb.positions[i] / pb.box.side).norm() < 1e-14);
  CHECK(packing_fraction(pb) == Approx(b.phi_init).epsilon(1e-13));
}

TEST_CASE("size distributions: the file of diameters", "[sizes]") {
  const auto good = write_text("good.txt", "# diameters\n1.0\n\n  1.25 \r\n0.75\n# end\n");
  CHECK(read_diameters_file(good) == std::vector<double>{1.0, 1.25, 0.75});
  const std::vector<std::pair<std::string, std::string>> bad{
      {"1\n2 3\n", ":2: expected one diameter a line, got 2 fields"},
      {"1\nabc\n", ":2: 'abc' is not a number"},
      {"1\n1\n0\n", ":3: diameter 0 must be finite and > 0"},
      {"1\n-1\n", ":2: diameter -1 must be finite and > 0"},
      {"1\nnan\n", ":2: diameter nan must be finite and > 0"},
      {"1\ninf\n", ":2: diameter inf must be finite and > 0"},
      {"1\n", "holds 1 diameters, expected at least 2"},
      {"", "holds 0 diameters, expected at least 2"},
  };
  int k = 0;
  for (const auto& [text, message] : bad) {
    const auto path = write_text("bad" + std::to_string(k++) + ".txt", text);
    INFO(text);
    CHECK_THROWS_AS(read_diameters_file(path), InputError);
    CHECK_THROWS_WITH(read_diameters_file(path), Catch::Contains(message));
  }
  CHECK_THROWS_WITH(read_diameters_file("/nonexistent/d.txt"), Catch::Contains("no such file"));

  auto c = config_of(2, 3, "file:" + good.string());
  c.phi_init = 0.2;
  CHECK(start_diameters(c) == std::vector<double>{1.0, 1.25, 0.75});
  c.n = 4;
  CHECK_THROWS_WITH(start_diameters(c), Catch::Contains("holds 3 diameters, but n = 4"));
}

TEST_CASE("size distributions: diameters that cannot fit the box are refused, naming them", "[sizes]") {
  // 8 particles, one in ten small: the large ones of 10 need a box side over 20.
  const auto c = config_of(3, 8, "bidisperse:10:0.9");
  CHECK_THROWS_AS(start_diameters(c), InputError);
  CHECK_THROWS_WITH(start_diameters(c), Catch::Contains("--dist bidisperse:10:0.9: the largest diameter 10 is "
                                                        "not below half the box side"));
  // The same ratio fits among enough particles.
  CHECK(start_diameters(config_of(3, 4000, "bidisperse:10:0.9")).size() == 4000);
  CHECK_THROWS_WITH(start_diameters(config_of(2, 2, "default")), Catch::Contains("largest diameter 1.4"));
  CHECK_THROWS_WITH(start_diameters(config_of(3, 10, "given")), Catch::Contains("a start state"));
}

TEST_CASE("size distributions: the config carries the distribution, and older ones read as default",
          "[sizes]") {
  auto c = config_of(2, 64, "uniform:0.9:1.1");
  auto j = config_to_json(c);
  CHECK(config_from_json(j).size_distribution == "uniform:0.9:1.1");
  j.erase("size_distribution");
  CHECK(config_from_json(j).size_distribution == "default");
  j["size_distribution"] = "uniform:1.1:0.9";
  CHECK_THROWS_WITH(config_from_json(j), Catch::Contains("MAX must be >= MIN (1.1), got 0.9"));
  std::string why;
  c.size_distribution = "lognormal:1";
  CHECK_FALSE(c.is_valid(&why));
  CHECK_THAT(why, Catch::Contains("expected lognormal:MEAN:SIGMA"));
}

TEMPLATE_TEST_CASE_SIG("a polydisperse decompression ends isostatic and in force balance", "[sizes][protocol]",
                       ((int D), D), 2, 3) {
  auto config = config_of(D, D == 2 ? 128 : 64, D == 2 ? "uniform:0.8:1.3" : "lognormal:1:0.15");
  auto progress = prepare_decompression<D>(config);
  continue_decompression<D>(config, progress, {});
  const auto result = decompression_result(config, progress);
  REQUIRE(result.converged);
  CHECK(progress.jammed.diameters == start_diameters(config));
  const auto report = rigidity::analyse_rigidity(progress.jammed);
  INFO("phi_c " << result.fit.phi_c << ", z_c " << result.fit.z_c);
  CHECK(std::string(rigidity::to_string(report.verdict)) == "isostatic");
  System<D> system(progress.jammed);
  Eigen::VectorXd force;
  system.evaluate(System<D>::coordinates_of(progress.jammed), force);
  CHECK(system.max_block_norm(force) <=
        minimise::force_bound(system.force_scale(), config.minimiser, system.force_floor()));
  // Loose bounds around random close packing (3D 0.64, 2D 0.84; a narrow polydispersity
  // moves it by less than 0.01), wide for the spread of phi_c at this N.
  CHECK(result.fit.phi_c > (D == 2 ? 0.78 : 0.58));
  CHECK(result.fit.phi_c < (D == 2 ? 0.90 : 0.70));
}
