#include "loosepack/bench/plan.hpp"

#include <algorithm>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "loosepack/core/errors.hpp"

namespace loosepack::bench {

namespace {

// Budgets per run: enough for every method that converges on these scenes, small enough
// that a stalled method costs a bounded time.
long budget_for(const Scene& s, bool quick) {
  if (s.group == "frictional") return quick ? 50'000 : 300'000;
  return quick ? 200'000 : 1'000'000;
}

bool contains(const std::vector<std::string>& list, const std::string& name) {
  return std::find(list.begin(), list.end(), name) != list.end();
}

const char* suite_name(bool quick) { return quick ? "the quick suite" : "the suite"; }

// Every filter name must be one of `valid`; a name of the full suite only is said to be so.
void check_names(const char* flag, const char* what, const std::vector<std::string>& filter,
                 const std::vector<std::string>& valid, const std::vector<std::string>& full,
                 bool quick) {
  for (const auto& name : filter)
    if (!contains(valid, name))
      throw InputError(fmt::format("{}: unknown {} '{}'{}; {} has: {}", flag, what, name,
                                   contains(full, name) ? " in the quick suite (full suite only)" : "",
                                   suite_name(quick), fmt::join(valid, ", ")));
}

// The combinations that have no run, so that a filter naming only those is not silent.
constexpr const char* gaps =
    "the failure probes run on s3d_065 and s2d_086 only, fire_coulomb on the frictional scenes "
    "only, the scaling scenes have no fire2006 "
    "and no newton above N = 16384";

}  // namespace

std::vector<std::string> plan_scene_names(bool quick) {
  auto names = suite_scene_names(quick);
  for (auto& s : scaling_scene_names(quick)) names.push_back(std::move(s));
  return names;
}

std::vector<std::string> plan_method_names(bool quick) {
  std::vector<std::string> names;
  for (const auto& m : suite_methods(0)) names.push_back(m.name);
  if (!quick) {
    for (const auto& m : probe_methods(0)) names.push_back(m.name);
    for (const auto& m : frictional_probe_methods(0)) names.push_back(m.name);
  }
  return names;
}

Plan make_plan(const PlanConfig& c) {
  check_names("--scene", "scene", c.scenes, plan_scene_names(c.quick), plan_scene_names(false), c.quick);
  check_names("--method", "method", c.methods, plan_method_names(c.quick), plan_method_names(false),
              c.quick);

  Plan plan;
  const auto add = [&](const char* kind, Scene scene, const std::vector<MethodSpec>& methods) {
    const std::size_t index = plan.scenes.size();
    const std::size_t before = plan.runs.size();
    for (const auto& m : methods) {
      if (!selected(c.methods, m.name)) continue;
      for (int k = 0; k < c.repeats; ++k) plan.runs.push_back({kind, index, m, k});
    }
    if (plan.runs.size() > before) plan.scenes.push_back(std::move(scene));
  };
  for (Scene& scene : suite_scenes(c.scenes_dir, c.quick, c.scenes)) {
    auto methods = suite_methods(budget_for(scene, c.quick));
    // The probes only on the two target scenes, where the other methods all converge, and
    // not in the quick suite (each costs several seconds).
    if (!c.quick && (scene.name == "s3d_065" || scene.name == "s2d_086"))
      for (auto& p : probe_methods(budget_for(scene, c.quick))) methods.push_back(p);
    if (!c.quick && scene.group == "frictional")
      for (auto& p : frictional_probe_methods(budget_for(scene, c.quick))) methods.push_back(p);
    add("suite", std::move(scene), methods);
  }
  for (Scene& scene : scaling_scenes(c.quick, c.scenes)) {
    std::vector<MethodSpec> methods;
    for (auto& m : suite_methods(budget_for(scene, c.quick))) {
      if (m.method == minimise::Method::Fire2006) continue;
      // A sparse Cholesky factor of 3D N = 65536 costs minutes on this machine.
      if (m.method == minimise::Method::Newton && scene.size() > 16384) continue;
      methods.push_back(m);
    }
    add("scaling", std::move(scene), methods);
  }

  for (const auto& name : c.scenes)
    if (std::none_of(plan.runs.begin(), plan.runs.end(),
                     [&](const PlannedRun& r) { return plan.scenes[r.scene].name == name; }))
      throw InputError(fmt::format("--scene {}: no run of this scene has a method of --method {} ({})",
                                   name, fmt::join(c.methods, ","), gaps));
  for (const auto& name : c.methods)
    if (std::none_of(plan.runs.begin(), plan.runs.end(),
                     [&](const PlannedRun& r) { return r.method.name == name; }))
      throw InputError(fmt::format("--method {}: no run of this method on {} ({})", name,
                                   c.scenes.empty() ? std::string(suite_name(c.quick))
                                                    : fmt::format("--scene {}", fmt::join(c.scenes, ",")),
                                   gaps));
  return plan;
}

}  // namespace loosepack::bench
