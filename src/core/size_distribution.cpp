#include "loosepack/core/size_distribution.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include <fmt/format.h>

#include "../io/text_fields.hpp"
#include "loosepack/core/errors.hpp"
#include "loosepack/core/packing.hpp"

namespace loosepack {

namespace {

constexpr const char* spellings =
    "default, mono, bidisperse:RATIO[:FRACTION], uniform:MIN:MAX, lognormal:MEAN:SIGMA";

std::vector<std::string_view> split(std::string_view s) {
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  for (std::size_t k = 0; k <= s.size(); ++k)
    if (k == s.size() || s[k] == ':') {
      parts.push_back(s.substr(start, k - start));
      start = k + 1;
    }
  return parts;
}

// A stream of its own for the diameters (splitmix64 of the seed), so that drawing them does
// not move the positions drawn from the seed itself.
std::uint64_t diameter_stream(std::uint64_t seed) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

SizeDistribution parse_size_distribution(const std::string& spec) {
  SizeDistribution d;
  if (spec.rfind("file:", 0) == 0) {
    d.kind = SizeDistribution::Kind::File;
    d.path = spec.substr(5);
    if (d.path.empty()) throw InputError("--diameters: no file named");
    return d;
  }
  const auto parts = split(spec);
  const std::string_view kind = parts.front();
  const auto value = [&](std::size_t k, const char* name) {
    const auto x = text::number(parts[k]);
    if (!x || !std::isfinite(*x))
      throw InputError(fmt::format("--dist {}: {} must be a finite number, got {}", spec, name,
                                   text::quote(parts[k])));
    return *x;
  };
  const auto arity = [&](std::size_t lo, std::size_t hi, const char* form) {
    if (parts.size() - 1 < lo || parts.size() - 1 > hi)
      throw InputError(fmt::format("--dist {}: expected {}", spec, form));
  };
  if (spec == "given") {
    d.kind = SizeDistribution::Kind::Given;
  } else if (kind == "default" || kind == "mono") {
    arity(0, 0, kind == "mono" ? "mono, without values" : "default, without values");
    d.kind = kind == "mono" ? SizeDistribution::Kind::Mono : SizeDistribution::Kind::Default;
  } else if (kind == "bidisperse") {
    arity(1, 2, "bidisperse:RATIO[:FRACTION]");
    d.kind = SizeDistribution::Kind::Bidisperse;
    d.first = value(1, "RATIO");
    d.second = parts.size() == 3 ? value(2, "FRACTION") : 0.5;
    if (!(d.first >= 1.0))
      throw InputError(fmt::format("--dist {}: RATIO (large over small diameter) must be >= 1, got {}",
                                   spec, d.first));
    if (!(d.second > 0.0 && d.second < 1.0))
      throw InputError(fmt::format("--dist {}: FRACTION (of small particles) must lie in (0, 1), got {}",
                                   spec, d.second));
  } else if (kind == "uniform") {
    arity(2, 2, "uniform:MIN:MAX");
    d.kind = SizeDistribution::Kind::Uniform;
    d.first = value(1, "MIN");
    d.second = value(2, "MAX");
    if (!(d.first > 0.0)) throw InputError(fmt::format("--dist {}: MIN must be > 0, got {}", spec, d.first));
    if (!(d.second >= d.first))
      throw InputError(fmt::format("--dist {}: MAX must be >= MIN ({}), got {}", spec, d.first, d.second));
  } else if (kind == "lognormal") {
    arity(2, 2, "lognormal:MEAN:SIGMA");
    d.kind = SizeDistribution::Kind::Lognormal;
    d.first = value(1, "MEAN");
    d.second = value(2, "SIGMA");
    if (!(d.first > 0.0)) throw InputError(fmt::format("--dist {}: MEAN must be > 0, got {}", spec, d.first));
    if (!(d.second >= 0.0))
      throw InputError(fmt::format("--dist {}: SIGMA (of ln d) must be >= 0, got {}", spec, d.second));
  } else {
    throw InputError(fmt::format("--dist must be {}, got {}", spellings, text::quote(spec)));
  }
  return d;
}

std::vector<double> read_diameters_file(const std::filesystem::path& path) {
  const std::string text = text::read_file(path, "a file of diameters, one a line");
  const auto lines = text::lines(text);
  std::vector<double> diameters;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    const std::string_view line = text::trim(lines[k]);
    if (line.empty() || line.front() == '#') continue;
    const auto where = [&] { return fmt::format("{}:{}", path.string(), k + 1); };
    const auto f = text::fields(line);
    if (f.size() != 1)
      throw InputError(fmt::format("{}: expected one diameter a line, got {} fields", where(), f.size()));
    const auto d = text::number(f[0]);
    if (!d) throw InputError(fmt::format("{}: {} is not a number", where(), text::quote(f[0])));
    if (!(std::isfinite(*d) && *d > 0.0))
      throw InputError(fmt::format("{}: diameter {} must be finite and > 0", where(), *d));
    diameters.push_back(*d);
  }
  if (diameters.size() < 2)
    throw InputError(fmt::format("{}: holds {} diameters, expected at least 2", path.string(), diameters.size()));
  return diameters;
}

std::vector<double> draw_diameters(const SizeDistribution& dist, int dim, int n, std::uint64_t seed) {
  using Kind = SizeDistribution::Kind;
  const auto count = static_cast<std::size_t>(n);
  std::mt19937_64 engine(diameter_stream(seed));
  // Built from raw engine output, as the positions: the same diameters on every platform.
  const auto uniform = [&engine] { return static_cast<double>(engine() >> 11) * 0x1.0p-53; };
  std::vector<double> d(count, 1.0);
  switch (dist.kind) {
    case Kind::Default:
      return dim == 2 ? default_diameters<2>(n) : default_diameters<3>(n);
    case Kind::Mono:
      return d;
    case Kind::Bidisperse: {
      // The first floor(FRACTION n) small, as the default 2D scene's first n / 2.
      const auto small = static_cast<std::size_t>(std::floor(dist.second * static_cast<double>(n)));
      for (std::size_t i = small; i < count; ++i) d[i] = dist.first;
      return d;
    }
    case Kind::Uniform:
      for (auto& x : d) x = dist.first + (dist.second - dist.first) * uniform();
      return d;
    case Kind::Lognormal: {
      // ln d normal with mean ln MEAN - SIGMA^2 / 2: the mean diameter is MEAN (Box-Muller).
      const double location = std::log(dist.first) - 0.5 * dist.second * dist.second;
      for (auto& x : d) {
        const double u1 = 1.0 - uniform();  // in (0, 1]
        const double u2 = uniform();
        const double z = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
        x = std::exp(location + dist.second * z);
      }
      return d;
    }
    case Kind::Given:
      throw InputError("--dist given: the diameters are those of a start state; name a distribution");
    case Kind::File: {
      auto listed = read_diameters_file(dist.path);
      if (listed.size() != count)
        throw InputError(fmt::format("--diameters {}: holds {} diameters, but n = {}", dist.path.string(),
                                     listed.size(), n));
      return listed;
    }
  }
  return d;
}

void require_diameters_fit(const std::vector<double>& diameters, int dim, double phi, const std::string& what) {
  const double d_max = *std::max_element(diameters.begin(), diameters.end());
  const double side = dim == 2 ? box_side_for<2>(diameters, phi) : box_side_for<3>(diameters, phi);
  if (!(side > 2.0 * d_max))
    throw InputError(fmt::format("{}: the largest diameter {:.6g} is not below half the box side {:.6g} "
                                 "of N = {} at phi = {} (a particle would touch two images of "
                                 "another): use more particles or a narrower distribution",
                                 what, d_max, side, diameters.size(), phi));
}

}  // namespace loosepack
