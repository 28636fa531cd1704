// loosepack aggregate: merges finished run folders (of sweeps or single decompressions)
// into jamming points with errors, power laws, the scaling collapse and distributions,
// then draws the figures (benchmarks/plot_sweep.py with matplotlib).

#include <ctime>
#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "loosepack/core/errors.hpp"
#include "loosepack/io/atomic_file.hpp"
#include "loosepack/io/state_json.hpp"
#include "loosepack/sweep/aggregate.hpp"
#include "loosepack/sweep/machine.hpp"
#include "figures.hpp"
#include "run_folder.hpp"

#ifndef LOOSEPACK_SWEEP_PLOT_SCRIPT
#define LOOSEPACK_SWEEP_PLOT_SCRIPT "benchmarks/plot_sweep.py"
#endif

namespace loosepack::cli {
namespace {

namespace fs = std::filesystem;

struct AggregateArgs {
  std::vector<std::string> roots;
  std::string out = "runs/aggregate";
  sweep::PowerLawRanges ranges;
  std::string plot_script = LOOSEPACK_SWEEP_PLOT_SCRIPT;
  std::string python = "/usr/bin/python3";
  bool no_plots = false;
};

int run_aggregate(const AggregateArgs& a) {
  if (!(a.ranges.small_mu_max > 0.0) || !(a.ranges.large_mu_min > 0.0))
    throw InputError("--small-mu-max and --large-mu-min must be > 0");
  std::vector<fs::path> roots(a.roots.begin(), a.roots.end());
  int unfinished = 0;
  const auto runs = sweep::read_runs(roots, &unfinished);
  if (runs.empty())
    throw InputError(fmt::format("no finished run (a folder with summary.json) in {} or its subfolders",
                                 fmt::join(a.roots, ", ")));
  ensure_writable_folder(a.out);
  const std::string table = sweep::write_aggregate(runs, a.ranges, a.out);
  // Provenance: this command, and the sessions of every sweep whose folder was merged.
  nlohmann::json sweeps = nlohmann::json::array();
  long evals = 0;
  double run_seconds = 0.0;
  std::map<std::string, int> commits;  // the builds that made the runs
  for (const auto& r : runs) {
    evals += r.force_evaluations;
    run_seconds += r.wall_seconds;
    ++commits[r.commit];
  }
  for (const auto& root : roots)
    if (fs::exists(root / "sweep.json")) sweeps.push_back(read_json_file(root / "sweep.json"));
  const sweep::ModuliCoverage moduli = sweep::moduli_coverage(runs);
  const nlohmann::json provenance = {{"command", sweep::this_command_line()},
                                     {"time", sweep::utc_time(std::time(nullptr))},
                                     {"runs", runs.size()},
                                     {"unfinished_runs", unfinished},
                                     {"frictionless_runs_with_moduli", moduli.with},
                                     {"frictionless_runs_without_moduli", moduli.without},
                                     {"force_evaluations", evals},
                                     {"run_wall_seconds_sum", run_seconds},
                                     {"runs_by_commit", commits},
                                     {"sweeps", sweeps},
                                     {"machine", sweep::machine_description()}};
  write_file_atomically(fs::path(a.out) / "provenance.json", provenance.dump(2) + "\n");
  fmt::print(stderr, "aggregate: {} runs ({} unfinished left out) into {}\n", runs.size(), unfinished, a.out);
  if (moduli.with > 0)
    fmt::print(stderr, "aggregate: G/B from {} frictionless runs with moduli.csv ({} without, left out)\n",
               moduli.with, moduli.without);
  fmt::print("{}", table);
  if (a.no_plots) return 0;
  draw_figures("aggregate", a.python, a.plot_script, a.out);
  return 0;
}

}  // namespace

Command add_aggregate(CLI::App& app) {
  auto args = std::make_shared<AggregateArgs>();
  auto& a = *args;
  CLI::App* sub = app.add_subcommand("aggregate", "Merge finished runs: jamming points, power laws, collapse, figures");
  sub->add_option("folders", a.roots, "Run folders, or folders holding run folders")->required();
  sub->add_option("--out", a.out, "Output folder")->capture_default_str();
  sub->add_option("--small-mu-max", a.ranges.small_mu_max, "Delta_0 power laws over 0 < mu <= this")->capture_default_str();
  sub->add_option("--large-mu-min", a.ranges.large_mu_min, "Delta_inf law over this <= mu < the largest mu")->capture_default_str();
  sub->add_option("--plot-script", a.plot_script, "Figure script")->capture_default_str();
  sub->add_option("--python", a.python, "Python with matplotlib for the figures")->capture_default_str();
  sub->add_flag("--no-plots", a.no_plots, "Write the tables only");
  return {sub, [args]() { return run_aggregate(*args); }};
}

}  // namespace loosepack::cli
