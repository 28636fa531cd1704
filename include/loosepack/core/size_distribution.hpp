#pragma once
// The diameters of a random start: a distribution drawn from the run's seed, or a list read
// from a file (one diameter a line).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace loosepack {

// Spelt "default" (3D: d = 1; 2D: 50:50 d = 1 and 1.4), "mono" (d = 1),
// "bidisperse:RATIO[:FRACTION]" (d = 1 and RATIO, FRACTION of them small, default 0.5),
// "uniform:MIN:MAX", "lognormal:MEAN:SIGMA" (mean diameter MEAN, standard deviation SIGMA
// of ln d) or "file:PATH"; "given" labels a run from a start state's own diameters (the
// Python module's decompress(start=...)), which cannot be drawn.
struct SizeDistribution {
  enum class Kind { Default, Mono, Bidisperse, Uniform, Lognormal, File, Given };
  Kind kind = Kind::Default;
  double first = 0.0;   // bidisperse: ratio; uniform: min; lognormal: mean
  double second = 0.0;  // bidisperse: fraction small; uniform: max; lognormal: sigma
  std::filesystem::path path;
};

// Throws InputError naming the bad value (as --dist).
SizeDistribution parse_size_distribution(const std::string& spec);

// Diameters one a line; blank lines and lines starting with '#' are skipped. Throws
// InputError naming the file and line of a bad value.
std::vector<double> read_diameters_file(const std::filesystem::path& path);

// n diameters of the distribution. Drawn ones come from their own stream of the seed, so
// that the positions of a seed are the same for every distribution. A file must hold n.
std::vector<double> draw_diameters(const SizeDistribution& dist, int dim, int n, std::uint64_t seed);

// Refuses (InputError, naming what and the largest diameter) diameters whose largest is not
// below half the box side at packing fraction phi: minimum image needs L > 2 d_max.
void require_diameters_fit(const std::vector<double>& diameters, int dim, double phi, const std::string& what);

}  // namespace loosepack
