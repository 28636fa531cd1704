#include "loosepack/bench/scene.hpp"

#include <algorithm>

#include "loosepack/io/state_json.hpp"

namespace loosepack::bench {

int Scene::size() const {
  return std::visit([](const auto& p) { return p.size(); }, packing);
}

bool Scene::frictional() const {
  return std::visit([](const auto& p) { return p.frictional(); }, packing);
}

Scene load_scene(const std::filesystem::path& dir, const std::string& name, const std::string& group) {
  const auto file = dir / (name + ".json");
  const auto state = read_json_file(file);
  Scene s{name, group, Packing<3>{}};
  if (read_state_dimension(state, file.string()) == 2)
    s.packing = state_from_json<2>(state, file.string());
  else
    s.packing = state_from_json<3>(state, file.string());
  return s;
}

Scene random_scene(int dim, int n, double phi, std::uint64_t seed) {
  Scene s{"random" + std::to_string(dim) + "d_n" + std::to_string(n), "scaling", Packing<3>{}};
  if (dim == 2)
    s.packing = random_packing<2>(default_diameters<2>(n), phi, seed);
  else
    s.packing = random_packing<3>(default_diameters<3>(n), phi, seed);
  return s;
}

namespace {

struct SuiteEntry {
  const char* name;
  const char* group;
  bool quick;
};
constexpr SuiteEntry suite_table[] = {
    {"s3d_065", "shared", true},          {"s2d_086", "shared", true},
    {"s3d_070", "shared", false},         {"s3d_065_big", "shared", false},
    {"nj2d_1e-4", "near_jamming", true},  {"nj2d_1e-6", "near_jamming", false},
    {"nj3d_1e-4", "near_jamming", false}, {"nj3d_1e-6", "near_jamming", false},
    {"f3d_mu0.01", "frictional", false},  {"f3d_mu0.1", "frictional", false},
    {"f3d_mu0.2", "frictional", false},   {"f3d_mu1", "frictional", false},
    {"f3d_mu10", "frictional", false},    {"f2d_mu1", "frictional", false},
    {"f2d_mu0.5", "frictional", true},
};

std::vector<int> scaling_sizes(bool quick) {
  std::vector<int> sizes;
  for (int n = 256; n <= (quick ? 1024 : 65536); n *= 4) sizes.push_back(n);
  return sizes;
}

std::string scaling_name(int n) { return "random3d_n" + std::to_string(n); }

}  // namespace

bool selected(const std::vector<std::string>& filter, const std::string& name) {
  return filter.empty() || std::find(filter.begin(), filter.end(), name) != filter.end();
}

std::vector<std::string> suite_scene_names(bool quick) {
  std::vector<std::string> names;
  for (const auto& e : suite_table)
    if (e.quick || !quick) names.emplace_back(e.name);
  return names;
}

std::vector<std::string> scaling_scene_names(bool quick) {
  std::vector<std::string> names;
  for (int n : scaling_sizes(quick)) names.push_back(scaling_name(n));
  return names;
}

std::vector<Scene> suite_scenes(const std::filesystem::path& dir, bool quick,
                                const std::vector<std::string>& only) {
  std::vector<Scene> scenes;
  for (const auto& e : suite_table)
    if ((e.quick || !quick) && selected(only, e.name)) scenes.push_back(load_scene(dir, e.name, e.group));
  return scenes;
}

std::vector<Scene> scaling_scenes(bool quick, const std::vector<std::string>& only) {
  std::vector<Scene> scenes;
  for (int n : scaling_sizes(quick))
    if (selected(only, scaling_name(n))) scenes.push_back(random_scene(3, n, 0.65, 1));
  return scenes;
}

}  // namespace loosepack::bench
