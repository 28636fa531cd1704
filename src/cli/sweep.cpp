// loosepack sweep: decompressions over mu x seeds x scenes x preparations x histories, in
// parallel processes, resumable; or their task list for GNU parallel or a Slurm array.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <algorithm>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "loosepack/core/errors.hpp"
#include "loosepack/core/parallel.hpp"
#include "loosepack/io/atomic_file.hpp"
#include "loosepack/io/state_json.hpp"
#include "loosepack/sweep/machine.hpp"
#include "loosepack/sweep/plan.hpp"
#include "loosepack/sweep/process_pool.hpp"
#include "run_folder.hpp"
#include "size_options.hpp"
#include "validators.hpp"

namespace loosepack::cli {
namespace {

namespace fs = std::filesystem;

struct SweepArgs {
  std::vector<double> mus{sweep::Plan{}.mus};
  int seeds = 5;
  std::vector<std::uint64_t> seed_list;
  std::vector<std::string> scenes{"3d-n1024", "2d-n1024"};
  std::vector<std::string> preps{"quench"};
  std::vector<std::string> histories{"static"};
  std::optional<long> commit_interval;
  bool moduli = false;
  SizeOptions sizes;
  int jobs = 0;
  double record_every = 60.0;  // seconds between rewrites of sweep.json while runs are in flight
  std::string out = "runs/sweep";
  std::string tasks_file;
  bool quiet = false;
};

sweep::Plan plan_of(const SweepArgs& a, const CLI::App* sub) {
  sweep::Plan plan;
  plan.size_distribution = size_distribution_of(sub, a.sizes);
  plan.mus = a.mus;
  if (!a.seed_list.empty()) {
    plan.seeds = a.seed_list;
  } else {
    if (a.seeds < 1) throw InputError(fmt::format("--seeds must be >= 1, got {}", a.seeds));
    plan.seeds.clear();
    for (int s = 1; s <= a.seeds; ++s) plan.seeds.push_back(static_cast<std::uint64_t>(s));
  }
  plan.scenes.clear();
  for (const auto& s : a.scenes) plan.scenes.push_back(sweep::parse_scene(s));
  plan.preps = a.preps;
  plan.histories = a.histories;
  plan.commit_interval = a.commit_interval;
  plan.moduli = a.moduli;
  plan.threads = parallel::threads();
  return plan;
}

std::string result_line(const sweep::Task& task, const sweep::JobResult& r) {
  const fs::path summary = task.folder / "summary.json";
  if (!fs::exists(summary))
    return fmt::format("{}: no summary (exit {}; see {})", task.name, r.exit_code,
                       (task.folder / "decompress.log").string());
  const auto s = read_json_file(summary);
  return fmt::format("{}: phi_c {:.5f}  z_c {:.3f}  {}  {:.0f} s", task.name, s.value("phi_c", 0.0),
                     s.value("z_c", 0.0), s.value("converged", false) ? "converged" : "NOT converged",
                     r.seconds);
}

int run_sweep(const SweepArgs& a, const CLI::App* sub) {
  // Absolute folders: task lines may run from another directory (Slurm, GNU parallel).
  const auto tasks = sweep::tasks_of(plan_of(a, sub), fs::absolute(a.out));
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  if (!a.tasks_file.empty()) {
    std::string lines;
    for (const auto& t : tasks)
      if (!sweep::finished(t)) lines += sweep::command_line(self, t) + "\n";
    if (a.tasks_file == "-") {
      fmt::print("{}", lines);
    } else {
      write_file_atomically(a.tasks_file, lines);
      fmt::print(stderr, "{} task lines written to {}\n",
                 std::count(lines.begin(), lines.end(), '\n'), a.tasks_file);
    }
    return 0;
  }
  if (!(a.record_every > 0.0 && std::isfinite(a.record_every)))
    throw InputError(fmt::format("--record-every must be a positive number of seconds, got {}", a.record_every));
  ensure_writable_folder(a.out);
  const int jobs = a.jobs > 0 ? a.jobs : std::max(1u, std::thread::hardware_concurrency());
  std::vector<sweep::Job> pending;
  std::vector<const sweep::Task*> pending_tasks;
  for (const auto& t : tasks) {
    if (sweep::finished(t)) continue;
    fs::create_directories(t.folder);
    std::vector<std::string> argv{self};
    argv.insert(argv.end(), t.args.begin(), t.args.end());
    pending.push_back({argv, t.folder / "decompress.log"});
    pending_tasks.push_back(&t);
  }
  if (!a.quiet)
    fmt::print(stderr, "sweep: {} runs, {} finished already, {} to run on {} processes; in {}\n",
               tasks.size(), tasks.size() - pending.size(), pending.size(), jobs, a.out);
  const auto started = std::chrono::steady_clock::now();
  const std::time_t started_at = std::time(nullptr);
  std::size_t done = 0;
  // Runs that ended without a converged result (exit 1 with a summary: a result all the
  // same, e.g. a frictional collapse not bracketed), and runs that left no summary.
  std::vector<std::string> unresolved, failed;
  // One record per session, rewritten after every run and every record_every seconds, so
  // that a killed sweep's time is kept to within that period, runs in flight included; a
  // resumed sweep's time is the sum over sessions.
  const fs::path record = fs::path(a.out) / "sweep.json";
  nlohmann::json j = fs::exists(record) ? read_json_file(record) : nlohmann::json::object();
  const std::size_t session = j.contains("sessions") ? j["sessions"].size() : 0;
  const auto write_record = [&](bool ended) {
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    j["sessions"][session] = {{"command", sweep::this_command_line()},
                              {"started", sweep::utc_time(started_at)},
                              {"wall_seconds", wall},
                              {"processes", jobs},
                              {"runs", tasks.size()},
                              {"to_run", pending.size()},
                              {"ran", done},
                              {"ended", ended},
                              {"unresolved", unresolved},
                              {"failed", failed},
                              {"machine", sweep::machine_description()}};
    double total = 0.0;
    for (const auto& s : j["sessions"]) total += s.value("wall_seconds", 0.0);
    j["wall_seconds"] = total;
    write_file_atomically(record, j.dump(2) + "\n");
    return wall;
  };
  write_record(false);
  sweep::run_jobs(pending, jobs, [&](const sweep::JobResult& r) {
    const auto& task = *pending_tasks[r.index];
    ++done;
    if (r.exit_code != 0)
      (sweep::finished(task) ? unresolved : failed).push_back(task.name);
    write_record(false);
    if (!a.quiet) fmt::print(stderr, "[{}/{}] {}\n", done, pending.size(), result_line(task, r));
  }, [&]() { write_record(false); }, a.record_every);
  const double wall = write_record(true);
  if (!a.quiet)
    fmt::print(stderr, "sweep: {} runs in {:.0f} s ({} did not converge, {} failed)\n", pending.size(),
               wall, unresolved.size(), failed.size());
  return unresolved.empty() && failed.empty() ? 0 : 1;
}

}  // namespace

Command add_sweep(CLI::App& app) {
  auto args = std::make_shared<SweepArgs>();
  auto& a = *args;
  CLI::App* sub = app.add_subcommand("sweep", "Decompressions over mu, seeds, scenes, preparations and histories");
  sub->add_option("--mu", a.mus, "Friction coefficients, comma separated")->delimiter(',')->capture_default_str();
  sub->add_option("--seeds", a.seeds, "Seeds 1..K")->capture_default_str();
  sub->add_option("--seed-list", a.seed_list, "Explicit seeds, comma separated (instead of --seeds)")
      ->delimiter(',')
      ->check(seed_value())
      ->excludes("--seeds");
  sub->add_option("--scenes", a.scenes, "Scenes: 3d-nN, 2d-nN (N particles of --dist; by default 3D monodisperse, 2D bidisperse 1:1.4)")->delimiter(',')->capture_default_str();
  add_size_options(sub, a.sizes);
  sub->add_option("--prep", a.preps, "Preparations: quench (the random start relaxed with friction on by damped MD), frictional, frictionless")->delimiter(',')->capture_default_str();
  sub->add_option("--history", a.histories, "Histories: static, reset=K, none")->delimiter(',')->capture_default_str();
  sub->add_option("--commit-interval", a.commit_interval,
                  "decompress --commit-interval of the frictional runs (default: decompress's)");
  sub->add_flag("--moduli", a.moduli, "decompress --moduli on the frictionless (mu = 0) runs");
  sub->add_option("--jobs", a.jobs, "Runs in parallel (default: all cores)");
  sub->add_option("--out", a.out, "Folder of the run folders")->capture_default_str();
  sub->add_option("--tasks", a.tasks_file,
                  "Write the unfinished runs as command lines to this file ('-': stdout) and stop");
  sub->add_option("--record-every", a.record_every,
                  "Seconds between rewrites of sweep.json (its time record) while runs are in flight")
      ->capture_default_str();
  sub->add_flag("--quiet", a.quiet, "No line per run");
  return {sub, [args, sub]() { return run_sweep(*args, sub); }, 1};
}

}  // namespace loosepack::cli
