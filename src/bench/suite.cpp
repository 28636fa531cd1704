#include "loosepack/bench/suite.hpp"

#include <chrono>

#include <fmt/format.h>

namespace loosepack::bench {

namespace {

// Budgets per run: enough for every method that converges on these scenes, small enough
// that a stalled method costs a bounded time.
long budget_for(const Scene& s, bool quick) {
  if (s.group == "frictional") return quick ? 50'000 : 300'000;
  return quick ? 200'000 : 1'000'000;
}

void say(const SuiteConfig& c, const RunResult& r) {
  if (!c.log) return;
  c.log(fmt::format("{:<12} {:<17} #{}  {:<20} evals {:>8}  residual {:.2e}  {:.3f} s", r.scene,
                    r.method, r.repeat,
                    r.applicable ? std::string(minimise::to_string(r.summary.termination)) : "not_applicable",
                    r.force_evals, r.summary.max_residual, r.wall_seconds));
}

}  // namespace

SuiteResult run_suite(const SuiteConfig& config) {
  const auto t0 = std::chrono::steady_clock::now();
  SuiteResult out;
  for (const Scene& scene : suite_scenes(config.scenes_dir, config.quick)) {
    std::vector<double> reference;
    double reference_energy = 0.0;
    if (!scene.frictional()) reference = reference_minimum(scene, &reference_energy);
    auto methods = suite_methods(budget_for(scene, config.quick));
    // The probes only on the two target scenes, where the other methods all converge, and
    // not in the quick suite (each costs several seconds).
    if (!config.quick && (scene.name == "s3d_065" || scene.name == "s2d_086"))
      for (auto& p : probe_methods(budget_for(scene, config.quick))) methods.push_back(p);
    for (const auto& m : methods)
      for (int k = 0; k < config.repeats; ++k) {
        out.runs.push_back(run_method(scene, m, k, reference, reference_energy));
        say(config, out.runs.back());
        if (!out.runs.back().applicable) break;
      }
  }
  for (const Scene& scene : scaling_scenes(config.quick)) {
    for (const auto& m : suite_methods(budget_for(scene, config.quick))) {
      if (m.method == minimise::Method::Fire2006) continue;
      // A sparse Cholesky factor of 3D N = 65536 costs minutes on this machine.
      if (m.method == minimise::Method::Newton && scene.size() > 16384) continue;
      for (int k = 0; k < config.repeats; ++k) {
        out.scaling.push_back(run_method(scene, m, k, {}, 0.0));
        say(config, out.scaling.back());
      }
    }
  }
  out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace loosepack::bench
