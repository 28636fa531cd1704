// loosepack bench: the minimiser benchmark suite (CSV, then charts drawn by
// benchmarks/plot_bench.py with matplotlib).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "loosepack/bench/suite.hpp"
#include "loosepack/core/errors.hpp"
#include "loosepack/io/atomic_file.hpp"
#include "figures.hpp"
#include "run_folder.hpp"

#ifndef LOOSEPACK_SCENES_DIR
#define LOOSEPACK_SCENES_DIR "data/scenes"
#endif
#ifndef LOOSEPACK_PLOT_SCRIPT
#define LOOSEPACK_PLOT_SCRIPT "benchmarks/plot_bench.py"
#endif

namespace loosepack::cli {
namespace {

struct BenchArgs {
  bool quick = false;
  std::string out = "runs/bench";
  int repeats = -1;  // default: 1 quick, 3 full
  double repeat_below = 10.0;
  std::string scenes = LOOSEPACK_SCENES_DIR;
  std::string plot_script = LOOSEPACK_PLOT_SCRIPT;
  std::string python = "/usr/bin/python3";  // Debian's, where python3-matplotlib lives
  std::vector<std::string> scene_filter;   // --scene
  std::vector<std::string> method_filter;  // --method
  bool resume = false;
  bool no_plots = false;
  bool quiet = false;
};

// The machine is shared: the load is part of the result.
std::string load_average() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

int run(const BenchArgs& a) {
  if (a.repeats == 0 || a.repeats < -1) throw InputError(fmt::format("--repeats must be >= 1, got {}", a.repeats));
  if (!(a.repeat_below > 0.0))  // NaN too
    throw InputError(fmt::format("--repeat-below must be > 0 seconds, got {}", a.repeat_below));
  if (!std::filesystem::is_directory(a.scenes))
    throw InputError(fmt::format("--scenes: no such folder '{}'", a.scenes));

  bench::SuiteConfig config;
  config.plan.quick = a.quick;
  config.plan.repeats = a.repeats > 0 ? a.repeats : (a.quick ? 1 : 3);
  config.plan.scenes_dir = a.scenes;
  config.plan.scenes = a.scene_filter;
  config.plan.methods = a.method_filter;
  config.records_dir = std::filesystem::path(a.out) / "records";
  config.resume = a.resume;
  config.repeat_below = a.repeat_below;
  if (!a.quiet) config.log = [](const std::string& line) { fmt::print(stderr, "{}\n", line); };
  // Bad names are refused before the output folder is touched.
  const bench::Plan plan = bench::make_plan(config.plan);
  ensure_writable_folder(a.out);
  const std::string load_before = load_average();
  const auto result = bench::run_plan(plan, config);
  bench::write_csv(result, a.out);
  const nlohmann::json meta = {{"quick", a.quick},
                               {"repeats", config.plan.repeats},
                               {"repeat_below_seconds", a.repeat_below},
                               {"skipped_repeats", result.skipped_repeats},
                               {"scenes", a.scene_filter},
                               {"methods", a.method_filter},
                               {"resume", a.resume},
                               {"reused_runs", result.reused_runs},
                               {"wall_seconds", result.wall_seconds},
                               {"run_seconds", result.run_seconds},
                               {"load_average_before", load_before},
                               {"load_average_after", load_average()}};
  write_file_atomically(std::filesystem::path(a.out) / "bench.json", meta.dump(2) + "\n");
  fmt::print(stderr, "bench: {} runs and {} scaling runs ({} reused) in {:.1f} s; CSV in {}\n",
             result.runs.size(), result.scaling.size(), result.reused_runs, result.wall_seconds, a.out);
  if (a.no_plots) return 0;
  draw_figures("bench", a.python, a.plot_script, a.out);
  return 0;
}

}  // namespace

Command add_bench(CLI::App& app) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* sub = app.add_subcommand("bench", "Minimiser benchmark suite (CSV and charts)");
  sub->add_flag("--quick", args->quick, "Small suite (under 2 minutes), one repeat");
  sub->add_option("--out", args->out, "Output folder")->capture_default_str();
  sub->add_option("--repeats", args->repeats, "Repeats per run for medians (default 1 quick, 3 full)");
  sub->add_option("--repeat-below", args->repeat_below,
                  "Repeat a run only if its first repeat took less than this many seconds")
      ->capture_default_str();
  sub->add_option("--scenes", args->scenes, "Folder of the scene files")->capture_default_str();
  sub->add_option("--plot-script", args->plot_script, "Chart script")->capture_default_str();
  sub->add_option("--python", args->python, "Python with matplotlib for the charts")->capture_default_str();
  sub->add_option("--scene", args->scene_filter, "Only these scenes (comma-separated)")->delimiter(',');
  sub->add_option("--method", args->method_filter, "Only these methods (comma-separated)")->delimiter(',');
  sub->add_flag("--resume", args->resume,
                "Reuse the runs recorded in OUT/records by an earlier bench with the same settings");
  sub->add_flag("--no-plots", args->no_plots, "Write the CSV only");
  sub->add_flag("--quiet", args->quiet, "No line per run");
  return {sub, [args]() { return run(*args); }};
}

}  // namespace loosepack::cli
