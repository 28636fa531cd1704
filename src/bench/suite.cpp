#include "loosepack/bench/suite.hpp"

#include <chrono>
#include <map>

#include <fmt/format.h>

#include "loosepack/bench/record.hpp"
#include "loosepack/core/errors.hpp"
#include "loosepack/core/parallel.hpp"
#include "loosepack/io/atomic_file.hpp"
#include "loosepack/io/state_json.hpp"

namespace loosepack::bench {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void say(const SuiteConfig& c, const std::string& line) {
  if (c.log) c.log(line);
}

void say(const SuiteConfig& c, const RunResult& r, const char* note) {
  say(c, fmt::format("{:<12} {:<17} #{}  {:<20} evals {:>8}  residual {:.2e}  {:.3f} s{}", r.scene,
                     r.method, r.repeat,
                     r.applicable ? std::string(minimise::to_string(r.summary.termination)) : "not_applicable",
                     r.force_evals, r.summary.max_residual, r.wall_seconds, note));
}

// Every record in dir by file name. A record that does not parse, or whose file name is not
// that of the run it holds, is refused: it is never run again nor used unnoticed.
// Temporaries of killed sessions are removed first.
std::map<std::string, RunRecord> read_records(const fs::path& dir) {
  std::map<std::string, RunRecord> records;
  if (!fs::exists(dir)) return records;
  if (!fs::is_directory(dir)) throw InputError(fmt::format("--resume: '{}' is not a folder", dir.string()));
  remove_stale_temporaries(dir);
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.starts_with('.') || !entry.is_regular_file() || !name.ends_with(".json")) continue;
    const std::string source = entry.path().string();
    try {
      RunRecord r = record_from_json(read_json_file(entry.path()), source);
      const auto expected = record_file_name(r.kind, r.run.scene, r.run.method, r.run.repeat);
      if (name != expected)
        throw InputError(fmt::format("{}: holds the record of {}, not of its file name", source, expected));
      records.emplace(name, std::move(r));
    } catch (const InputError& e) {
      throw InputError(fmt::format("--resume: damaged record: {} (delete it to run it again)", e.what()));
    }
  }
  return records;
}

}  // namespace

SuiteResult run_plan(const Plan& plan, const SuiteConfig& config) {
  const auto t0 = Clock::now();
  const bool keep = !config.records_dir.empty();
  std::map<std::string, RunRecord> records;
  if (keep) {
    if (config.resume)
      records = read_records(config.records_dir);
    else
      fs::remove_all(config.records_dir);  // stale results never mix in
    fs::create_directories(config.records_dir);
  }

  // Computed on the first run of a frictionless suite scene that is not reused.
  struct Reference {
    bool done = false;
    std::vector<double> x;
    double energy = 0.0;
  };
  std::vector<Reference> references(plan.scenes.size());
  SuiteResult out;
  std::map<std::string, double> first_repeat_seconds;  // by kind, scene and method
  for (const PlannedRun& p : plan.runs) {
    const Scene& scene = plan.scenes[p.scene];
    auto& results = p.kind == "scaling" ? out.scaling : out.runs;
    const std::string run_key = p.kind + "/" + scene.name + "/" + p.method.name;
    if (p.repeat > 0) {
      const auto first = first_repeat_seconds.find(run_key);
      if (first != first_repeat_seconds.end() && first->second >= config.repeat_below) {
        ++out.skipped_repeats;
        say(config, fmt::format("{:<12} {:<17} #{}  not repeated: the first took {:.1f} s (>= {:g} s)",
                                scene.name, p.method.name, p.repeat, first->second, config.repeat_below));
        continue;
      }
    }
    const RecordSettings settings{config.plan.quick, config.plan.repeats, p.method.options.max_force_evals,
                                  parallel::threads()};
    const std::string file = record_file_name(p.kind, scene.name, p.method.name, p.repeat);
    if (const auto it = records.find(file); it != records.end()) {
      const RunRecord& r = it->second;
      if (r.settings == settings && r.run.dim == scene.dim() && r.run.n == scene.size()) {
        results.push_back(r.run);
        if (p.repeat == 0) first_repeat_seconds[run_key] = r.run.wall_seconds;
        ++out.reused_runs;
        say(config, results.back(), "  reused");
        continue;
      }
      say(config, fmt::format("{}: made with other settings (quick {}, repeats {}, budget {}, threads {}, N = {}); "
                              "running it again",
                              file, r.settings.quick, r.settings.repeats, r.settings.budget,
                              r.settings.threads, r.run.n));
    }
    Reference& ref = references[p.scene];
    if (p.kind == "suite" && !scene.frictional() && !ref.done) {
      const auto r0 = Clock::now();
      ref.x = reference_minimum(scene, &ref.energy);
      ref.done = true;
      say(config, fmt::format("{:<12} reference minimum  {:.3f} s", scene.name, seconds_since(r0)));
    }
    results.push_back(run_method(scene, p.method, p.repeat, ref.x, ref.energy));
    if (p.repeat == 0) first_repeat_seconds[run_key] = results.back().wall_seconds;
    if (keep)
      write_file_atomically(config.records_dir / file,
                            record_to_json({p.kind, settings, results.back()}).dump(1) + "\n");
    say(config, results.back(), "");
  }
  for (const auto* list : {&out.runs, &out.scaling})
    for (const auto& r : *list) out.run_seconds += r.wall_seconds;
  out.wall_seconds = seconds_since(t0);
  return out;
}

}  // namespace loosepack::bench
