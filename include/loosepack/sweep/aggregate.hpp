#pragma once
// Merging finished decompression runs (any set of run folders): jamming points over seeds
// with standard errors, the rigidity verdicts, the power laws in mu, the scaling collapse
// above jamming, and the pooled force and mobilisation distributions.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace loosepack::sweep {

struct Bin {
  double low = 0.0, high = 0.0;
  long count = 0;
};

struct TracePoint {
  double phi = 0.0, pressure = 0.0, z = 0.0;
};

// One accepted state of a run's moduli.csv; NaN moduli where the state has none.
struct ModuliPoint {
  int step = 0;
  double phi = 0.0, pressure = 0.0, z = 0.0, bulk = 0.0, shear = 0.0;
};

// One finished run, read from its summary.json, trace.csv and histograms.
struct RunRecord {
  std::filesystem::path folder;
  int dim = 0, n = 0;
  double mu = 0.0;
  std::uint64_t seed = 0;
  std::string prep, history;
  std::string size_distribution = "default";  // absent from summaries before --dist
  double phi_c = 0.0, z_c = 0.0;
  // The last jammed state: where a frictional packing collapses at finite pressure, phi_c
  // and z_c are extrapolations from it.
  double phi_last = 0.0, pressure_last = 0.0, z_last = 0.0;
  bool converged = false;
  double sliding_fraction = 0.0, mean_zeta = 0.0;
  bool isostatic = false;  // rigidity verdict of the last jammed state
  // The jamming-point fit used only states at p <= the run's fit window (fit_pressure_max
  // of run.json), rather than falling back to the lowest-pressure states above it.
  bool fit_in_window = false;
  // Whether every floppy mode of the last jammed state is one of single particles (rigid
  // but for, e.g., spheres rolling in the groove of their two contacts); empty for a
  // summary written before loosepack reported local_floppy_modes.
  std::optional<bool> only_local_floppy;
  long force_evaluations = 0;
  double wall_seconds = 0.0;
  std::string commit = "unknown";  // of the build that finished the run
  std::vector<TracePoint> trace;
  bool has_moduli = false;  // the run wrote moduli.csv (decompress --moduli)
  std::vector<ModuliPoint> moduli;
  std::map<std::string, std::vector<Bin>> histograms;  // force_fn, force_ft, zeta
};

// Every run folder (one holding summary.json) among roots and their subfolders. Throws
// InputError naming a malformed file; folders without summary.json are unfinished runs
// and are counted in *unfinished.
std::vector<RunRecord> read_runs(const std::vector<std::filesystem::path>& roots, int* unfinished);

struct GroupKey {
  int dim = 0, n = 0;
  std::string prep, history;
  double mu = 0.0;
  auto operator<=>(const GroupKey&) const = default;
};

struct MeanSem {
  // sem: standard deviation / sqrt(count); NaN for one value, which has no spread to measure
  double mean = 0.0, sem = 0.0;
};
MeanSem mean_sem(const std::vector<double>& values);

// The runs of one setting (all seeds).
struct GroupStats {
  GroupKey key;
  int runs = 0, converged = 0, isostatic = 0, fit_in_window = 0;
  int only_local_floppy = 0, local_floppy_known = 0;  // runs with it, runs that report it
  MeanSem phi_c, z_c, sliding_fraction, mean_zeta, phi_last, pressure_last, z_last;
};
std::vector<GroupStats> group_stats(const std::vector<RunRecord>& runs);

// y = prefactor x^exponent fitted by least squares on log y against log x; the error is
// the slope's standard error.
struct PowerLaw {
  int dim = 0, n = 0;
  std::string prep, history, name;
  double exponent = 0.0, exponent_err = 0.0, prefactor = 0.0;  // exponent_err NaN for 2 points
  int points = 0;
  std::string range;  // which mu entered
};

struct PowerLawRanges {
  double small_mu_max = 0.1;  // Delta_0 laws over 0 < mu <= this
  double large_mu_min = 0.1;  // Delta_inf laws over this <= mu < the largest mu
};

// Delta phi_c,0 = phi_c(0) - phi_c(mu) ~ mu^a, Delta z_c,0 ~ mu^b, Delta phi_c,0 against
// Delta z_c,0, and Delta phi_c,inf = phi_c(mu) - phi_c(mu_max) against Delta z_c,inf, per
// dimension, size, preparation and history. Points with Delta <= 0 are left out.
std::vector<PowerLaw> power_laws(const std::vector<GroupStats>& groups, const PowerLawRanges& ranges);

// p ~ (phi - phi_c)^alpha and z - z_c ~ (phi - phi_c)^beta over every jammed state of
// every run above its own phi_c (z above z_c), pooled over mu and seeds.
struct Collapse {
  int dim = 0, n = 0;
  std::string prep, history;
  double alpha = 0.0, alpha_err = 0.0, beta = 0.0, beta_err = 0.0;
  int pressure_points = 0, z_points = 0;
};
std::vector<Collapse> collapse(const std::vector<RunRecord>& runs);

// G/B = A (z - z_c)^a ("G_over_B_vs_dz") over every state with moduli of every frictionless
// run (mu = 0) that has them, z_c each run's own, pooled over seeds per dimension, size,
// preparation and history; states with z <= z_c or G <= 0 (a fixed box leaves some states
// unstable to shear) are left out, as are runs without moduli.
std::vector<PowerLaw> moduli_laws(const std::vector<RunRecord>& runs);

// Frictionless runs with moduli.csv, and without (left out of moduli_laws).
struct ModuliCoverage {
  int with = 0, without = 0;
};
ModuliCoverage moduli_coverage(const std::vector<RunRecord>& runs);

// The files of an aggregate: jamming_points.csv/.md, power_laws.csv, collapse.csv,
// states.csv (every jammed state of every run), distributions.csv (histograms pooled over
// seeds), when runs carry moduli moduli.csv (their states with moduli) and the G/B laws in
// power_laws.csv, and report.md with the tables. Returns the jamming-point table (markdown).
std::string write_aggregate(const std::vector<RunRecord>& runs, const PowerLawRanges& ranges,
                            const std::filesystem::path& out);

}  // namespace loosepack::sweep
