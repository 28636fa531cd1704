// The CSV files of the benchmark suite.
#include <algorithm>
#include <map>
#include <string>
#include <tuple>

#include <fmt/format.h>

#include "loosepack/bench/suite.hpp"
#include "loosepack/io/atomic_file.hpp"

namespace loosepack::bench {

namespace {

std::string termination(const RunResult& r) {
  return r.applicable ? std::string(minimise::to_string(r.summary.termination)) : "not_applicable";
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

constexpr const char* columns =
    "scene,group,dim,n,method,termination,wall_seconds,force_evals,iterations,max_residual,"
    "newton_start_residual,newton_steps_to_1e-13,energy_error,distance_to_own_minimum,"
    "distance_to_reference,energy_to_reference,phi,pressure,z,contacts,rattlers";

std::string row(const RunResult& r, double wall) {
  return fmt::format("{},{},{},{},{},{},{:.6g},{},{},{:.6g},{:.6g},{},{:.6g},{:.6g},{:.6g},{:.6g},"
                     "{:.10g},{:.6g},{:.6g},{},{}",
                     r.scene, r.group, r.dim, r.n, r.method, termination(r), wall, r.force_evals,
                     r.iterations, r.summary.max_residual, r.start_residual,
                     r.newton_steps_to_1e13, r.energy_error, r.distance_to_own,
                     r.distance_to_reference, r.energy_to_reference, r.phi, r.pressure, r.z,
                     r.contacts, r.rattlers);
}

// One row per (scene, method): the first repeat's figures with the median wall time.
void write_medians(const std::vector<RunResult>& runs, std::string& f) {
  std::vector<std::pair<std::string, std::string>> order;
  std::map<std::pair<std::string, std::string>, std::vector<const RunResult*>> groups;
  for (const auto& r : runs) {
    const auto key = std::make_pair(r.scene, r.method);
    if (groups[key].empty()) order.push_back(key);
    groups[key].push_back(&r);
  }
  for (const auto& key : order) {
    std::vector<double> walls;
    for (const auto* r : groups[key]) walls.push_back(r->wall_seconds);
    f += row(*groups[key].front(), median(walls)) + '\n';
  }
}

}  // namespace

void write_csv(const SuiteResult& result, const std::filesystem::path& dir) {
  // Each file whole or not at all (write_file_atomically), as every output of the CLI.
  std::filesystem::create_directories(dir);
  std::string runs = std::string("repeat,") + columns + '\n';
  for (const auto& r : result.runs) runs += fmt::format("{},{}\n", r.repeat, row(r, r.wall_seconds));
  write_file_atomically(dir / "runs.csv", runs);
  std::string summary = std::string(columns) + '\n';
  write_medians(result.runs, summary);
  write_file_atomically(dir / "summary.csv", summary);
  std::string scaling = std::string(columns) + '\n';
  write_medians(result.scaling, scaling);
  write_file_atomically(dir / "scaling.csv", scaling);
  std::string traces = "scene,method,seconds,force_evals,residual\n";
  for (const auto& r : result.runs)
    if (r.repeat == 0)
      for (const auto& p : r.trace)
        traces += fmt::format("{},{},{:.6g},{},{:.6g}\n", r.scene, r.method, p.seconds,
                              p.force_evals, p.residual);
  write_file_atomically(dir / "traces.csv", traces);
}

}  // namespace loosepack::bench
