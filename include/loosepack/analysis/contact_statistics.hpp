#pragma once
// Contact-force statistics of a frictional packing: the mobilisation zeta = |f_t| / (mu f_n)
// of each contact, the sliding fraction n_s (DESIGN.md section 3) and histograms.
#include <string>
#include <vector>

namespace loosepack {

// n_s counts the contacts with zeta at least this (DESIGN.md section 3).
inline constexpr double sliding_zeta = 0.95;
// A contact is reported as sliding (fully mobilised) when zeta reaches 1 to this tolerance:
// a converged sliding contact sits on the cone up to round-off.
inline constexpr double mobilised_zeta_tolerance = 1e-9;

// zeta of one contact; 0 without friction or without a normal force.
inline double mobilisation(double tangential_force, double normal_force, double mu) {
  return mu > 0.0 && normal_force > 0.0 ? tangential_force / (mu * normal_force) : 0.0;
}
inline bool fully_mobilised(double zeta) { return zeta >= 1.0 - mobilised_zeta_tolerance; }

struct MobilisationSummary {
  double sliding_fraction = 0.0;  // n_s
  double mean_zeta = 0.0;
  int mobilised = 0;              // contacts with zeta = 1
};
MobilisationSummary summarise_mobilisation(const std::vector<double>& zeta);

// Counts of values in equal bins over [low, high); values at high or above go into the last
// bin when include_high, and are counted as overflow otherwise.
struct Histogram {
  double low = 0.0;
  double high = 1.0;
  std::vector<long> counts;
  long overflow = 0;
  long total = 0;
};
Histogram make_histogram(const std::vector<double>& values, double low, double high, int bins,
                         bool include_high);
// CSV with header bin_low,bin_high,count,density (density: count / (total x bin width)).
std::string histogram_csv(const Histogram& h);

}  // namespace loosepack
