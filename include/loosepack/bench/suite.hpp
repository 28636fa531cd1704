#pragma once
// The whole benchmark: every method on every scene (repeated for medians), the failure
// probes, and the scaling runs, each written as a record when it ends so that an
// interrupted benchmark can resume; then the CSV files the charts are drawn from.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "loosepack/bench/plan.hpp"
#include "loosepack/bench/run.hpp"

namespace loosepack::bench {

struct SuiteConfig {
  PlanConfig plan;
  // Where each finished run is written (record.hpp), one file per run; empty: nowhere.
  std::filesystem::path records_dir;
  // Reuse the records in records_dir of runs of this plan made with the same settings;
  // otherwise records_dir is emptied first.
  bool resume = false;
  // A run is repeated only while its first repeat took less than this (seconds): the wall
  // time of a run of minutes varies by a few per cent, and its repeats would make up most
  // of the full suite's time.
  double repeat_below = 10.0;
  std::function<void(const std::string&)> log;  // one line per run; may be empty
};

struct SuiteResult {
  std::vector<RunResult> runs;     // scenes x methods x repeats, then the probes
  std::vector<RunResult> scaling;  // scaling scenes x methods x repeats
  double wall_seconds = 0.0;       // of this invocation
  double run_seconds = 0.0;        // the runs' own wall times summed, reused runs included
  int reused_runs = 0;             // taken from records
  int skipped_repeats = 0;         // not run: the first repeat took repeat_below or more
};

// Runs the plan. With config.resume, first reads every record in records_dir and throws
// InputError naming the file of one that does not parse; a record of a run of the plan with
// the same settings (quick, repeats, budget) is reused instead of run. The reference
// minimum of a scene is computed only when one of its runs is run.
SuiteResult run_plan(const Plan& plan, const SuiteConfig& config);

// runs.csv (one row per run), summary.csv (medians per scene and method), traces.csv
// (residual against time, first repeat), scaling.csv (medians per N and method).
void write_csv(const SuiteResult& result, const std::filesystem::path& dir);

}  // namespace loosepack::bench
