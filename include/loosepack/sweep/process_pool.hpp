#pragma once
// Runs command lines as child processes, at most `jobs` at a time. Children die with the
// pool (PR_SET_PDEATHSIG), so a killed sweep leaves no orphan writing into its folders;
// what they lose is the step in flight, since each run checkpoints every step.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace loosepack::sweep {

struct Job {
  std::vector<std::string> argv;  // argv[0] is the executable's path
  std::filesystem::path log;      // stdout and stderr are appended here
};

struct JobResult {
  std::size_t index = 0;  // into the jobs given
  int exit_code = 0;      // 128 + signal if it was killed
  double seconds = 0.0;
};

// Returns when every job has ended, calling on_done as each one does, and on_tick (if set)
// every tick_seconds in between, so that a caller can keep a record of a long run current.
void run_jobs(const std::vector<Job>& jobs, int parallel,
              const std::function<void(const JobResult&)>& on_done,
              const std::function<void()>& on_tick = {}, double tick_seconds = 60.0);

}  // namespace loosepack::sweep
