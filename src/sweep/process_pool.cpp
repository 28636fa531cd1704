#include "loosepack/sweep/process_pool.hpp"

#include <chrono>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <map>
#include <stdexcept>

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

namespace loosepack::sweep {
namespace {

using Clock = std::chrono::steady_clock;

pid_t start(const Job& job) {
  // Everything the child needs is prepared before fork: it may only call async-signal-safe
  // functions until execv.
  std::vector<char*> argv;
  for (const auto& a : job.argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const std::string log = job.log.string();
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed: cannot start a run of the sweep");
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);  // the pool died before prctl took effect
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      close(fd);
    }
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

}  // namespace

void run_jobs(const std::vector<Job>& jobs, int parallel,
              const std::function<void(const JobResult&)>& on_done,
              const std::function<void()>& on_tick, double tick_seconds) {
  if (parallel < 1) parallel = 1;
  std::map<pid_t, std::pair<std::size_t, Clock::time_point>> running;
  std::size_t next = 0;
  auto last_tick = Clock::now();
  while (next < jobs.size() || !running.empty()) {
    while (next < jobs.size() && static_cast<int>(running.size()) < parallel) {
      running[start(jobs[next])] = {next, Clock::now()};
      ++next;
    }
    int status = 0;
    // Polled rather than blocking, so that the ticks come while every child runs for hours.
    const pid_t pid = waitpid(-1, &status, on_tick ? WNOHANG : 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error("waitpid failed while the sweep ran");
    }
    if (pid == 0) {
      if (std::chrono::duration<double>(Clock::now() - last_tick).count() >= tick_seconds) {
        last_tick = Clock::now();
        on_tick();
      }
      usleep(20'000);
      continue;
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    JobResult r;
    r.index = it->second.first;
    r.seconds = std::chrono::duration<double>(Clock::now() - it->second.second).count();
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    running.erase(it);
    if (on_done) on_done(r);
  }
}

}  // namespace loosepack::sweep
