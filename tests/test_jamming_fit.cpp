#include <random>

#include <catch2/catch.hpp>

#include "loosepack/protocol/jamming_point.hpp"

using namespace loosepack;

TEST_CASE("line fit recovers slope, root and honest errors", "[fit]") {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 1e-3);
  std::vector<double> x, y;
  for (int k = 0; k < 200; ++k) {
    x.push_back(0.01 * k);
    y.push_back(2.0 * (0.01 * k - 0.5) + noise(rng));
  }
  const auto f = fit_line(x, y);
  CHECK(f.slope == Approx(2.0).epsilon(1e-3));
  CHECK(f.root() == Approx(0.5).margin(4 * f.root_err()));
  CHECK(f.root_err() > 1e-6);
  CHECK(f.root_err() < 1e-3);
}

TEST_CASE("jamming point from exact power laws", "[fit]") {
  // p = 0.3 (phi - 0.64), z = 6 + 5 sqrt(p), at geometrically spaced pressures.
  std::vector<JammedSample> states;
  for (double dphi = 1e-2; dphi > 1e-7; dphi *= 0.5) {
    const double p = 0.3 * dphi;
    states.push_back({0.64 + dphi, p, 6.0 + 5.0 * std::sqrt(p)});
  }
  const auto fit = fit_jamming_point(states, 1e-4);
  REQUIRE(fit.ok);
  CHECK(fit.phi_c == Approx(0.64).epsilon(1e-12));
  CHECK(fit.z_c == Approx(6.0).epsilon(1e-10));
  CHECK(fit.pressure_slope == Approx(0.3).epsilon(1e-10));
  CHECK(fit.window_pressure_max <= 1e-4);
  CHECK(fit.points >= 4);
}

TEST_CASE("jamming fit falls back to the lowest-pressure states and refuses too few", "[fit]") {
  std::vector<JammedSample> states{{0.70, 0.02, 7.0}, {0.68, 0.012, 6.7}, {0.66, 0.006, 6.4},
                                   {0.65, 0.003, 6.2}};
  const auto fit = fit_jamming_point(states, 1e-6);
  CHECK(fit.ok);
  CHECK(fit.points == 4);
  states.resize(2);
  CHECK_FALSE(fit_jamming_point(states, 1e-6).ok);
}

TEST_CASE("a collapse at finite pressure is fitted over a span of pressures above it", "[fit]") {
  // p = 0.4 (phi - 0.567) down to a collapse at p ~ 6e-4, sampled densely just above the
  // collapse (as the bisection does) and sparsely further up; z = 3.9 + 16 sqrt(p).
  std::vector<JammedSample> states;
  const auto add = [&](double phi) {
    const double p = 0.4 * (phi - 0.567);
    states.push_back({phi, p, 3.9 + 16.0 * std::sqrt(p)});
  };
  for (int k = 20; k >= 0; --k) add(0.5705 + 1.5e-3 * k);
  for (int k = 0; k < 12; ++k) add(0.5685 + 1e-5 * (12 - k));
  const auto fit = fit_jamming_point(states, 1e-4);
  REQUIRE(fit.ok);
  const double p_min = 0.4 * (0.5685 + 1e-5 - 0.567);
  CHECK(fit.window_pressure_max <= fallback_pressure_span * p_min);
  CHECK(fit.window_pressure_max > 0.5 * fallback_pressure_span * p_min);
  CHECK(fit.points > 12);  // the sparse states above the collapse are in the window
  CHECK(fit.phi_c == Approx(0.567).epsilon(1e-12));
  CHECK(fit.z_c == Approx(3.9).epsilon(1e-10));
}
