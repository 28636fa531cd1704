#pragma once
// The scenes of the minimiser benchmark: a starting state, what kind it is, and how it was
// made. Every scene is either a versioned file under data/scenes/ or built from a fixed seed.
#include <filesystem>
#include <string>
#include <variant>
#include <vector>

#include "loosepack/core/packing.hpp"

namespace loosepack::bench {

struct Scene {
  std::string name;   // e.g. s3d_065
  std::string group;  // shared, near_jamming, frictional, scaling
  std::variant<Packing<2>, Packing<3>> packing;

  int dim() const { return packing.index() == 0 ? 2 : 3; }
  int size() const;
  bool frictional() const;
};

// NAME.json from dir (a loosepack-state/1 file).
Scene load_scene(const std::filesystem::path& dir, const std::string& name, const std::string& group);

// Uniformly random positions of the default diameters at phi (seeded): the scaling scenes.
Scene random_scene(int dim, int n, double phi, std::uint64_t seed);

// The scenes of the suite, read from dir (data/scenes; benchmarks/make_scenes.sh made the
// near-jamming and frictional ones). quick: the two target scenes, one near-jamming and one
// frictional scene. Scaling: 3D phi = 0.65, N = 256..65536 (quick: 256 and 1024), seed 1,
// named random3d_nN. With `only` not empty, just the scenes named in it (in suite order).
std::vector<Scene> suite_scenes(const std::filesystem::path& dir, bool quick,
                                const std::vector<std::string>& only = {});
std::vector<Scene> scaling_scenes(bool quick, const std::vector<std::string>& only = {});

// A name filter of the suite (scenes, methods): an empty one selects every name.
bool selected(const std::vector<std::string>& filter, const std::string& name);

// The names of those scenes, in the same order, without loading or building them.
std::vector<std::string> suite_scene_names(bool quick);
std::vector<std::string> scaling_scene_names(bool quick);

}  // namespace loosepack::bench
