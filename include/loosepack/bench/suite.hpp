#pragma once
// The whole benchmark: every method on every scene (repeated for medians), the failure
// probes, and the scaling runs; then the CSV files the charts are drawn from.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "loosepack/bench/run.hpp"

namespace loosepack::bench {

struct SuiteConfig {
  bool quick = false;
  int repeats = 3;
  std::filesystem::path scenes_dir;
  std::function<void(const std::string&)> log;  // one line per run; may be empty
};

struct SuiteResult {
  std::vector<RunResult> runs;     // scenes x methods x repeats, then the probes
  std::vector<RunResult> scaling;  // scaling scenes x methods x repeats
  double wall_seconds = 0.0;
};

SuiteResult run_suite(const SuiteConfig& config);

// runs.csv (one row per run), summary.csv (medians per scene and method), traces.csv
// (residual against time, first repeat), scaling.csv (medians per N and method).
void write_csv(const SuiteResult& result, const std::filesystem::path& dir);

}  // namespace loosepack::bench
