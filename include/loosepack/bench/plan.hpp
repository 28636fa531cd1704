#pragma once
// What one invocation of the benchmark runs: the scenes it needs and every run (scene,
// method, repeat) in the order of the CSV files, narrowed by the --scene and --method
// filters.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "loosepack/bench/run.hpp"
#include "loosepack/bench/scene.hpp"

namespace loosepack::bench {

struct PlanConfig {
  bool quick = false;
  int repeats = 3;
  std::filesystem::path scenes_dir;
  std::vector<std::string> scenes;   // only these scenes; empty: all
  std::vector<std::string> methods;  // only these methods; empty: all
};

struct PlannedRun {
  std::string kind;   // "suite" or "scaling"
  std::size_t scene;  // index into Plan::scenes
  MethodSpec method;  // its budget is method.options.max_force_evals
  int repeat = 0;
};

struct Plan {
  std::vector<Scene> scenes;     // those with at least one run
  std::vector<PlannedRun> runs;  // suite runs (with the probes), then scaling runs
};

// Every suite scene by every suite method (the failure probes on s3d_065 and s2d_086 of the
// full suite, and fire_coulomb on its frictional scenes), repeated; the scaling scenes by
// every method but fire2006 (and newton up to N = 16384).
// Throws InputError for a filter name that is not a scene or method of this suite (the
// message lists the valid names) or that selects no run with the other filter.
Plan make_plan(const PlanConfig& config);

// The names the filters accept: suite scenes then scaling scenes; methods then probes.
std::vector<std::string> plan_scene_names(bool quick);
std::vector<std::string> plan_method_names(bool quick);

}  // namespace loosepack::bench
