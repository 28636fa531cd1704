// libFuzzer target: the benchmark scene reader (bench::load_scene, either dimension) and a
// short FIRE run on what it accepts, as `loosepack bench` runs a scene. Bad input must end
// in InputError.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "fuzz_input.hpp"
#include "loosepack/bench/run.hpp"
#include "loosepack/bench/scene.hpp"
#include "loosepack/core/errors.hpp"

using namespace loosepack;
namespace fs = std::filesystem;

namespace {

// A folder holding scene.json, a link to the in-memory input; removed at exit.
const fs::path& scene_dir() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("loosepack-fuzz-scene-" + std::to_string(::getpid()));
    fs::create_directories(d);
    std::atexit([] { std::error_code ec; fs::remove_all(scene_dir(), ec); });
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const fs::path input = fuzz::as_file(data, size);
  const fs::path link = scene_dir() / "scene.json";
  if (!fs::is_symlink(link)) fs::create_symlink(input, link);
  try {
    const bench::Scene scene = bench::load_scene(scene_dir(), "scene", "fuzz");
    if (scene.size() < 2 || scene.dim() < 2) std::abort();
    bench::MethodSpec spec{"fire", minimise::Method::Fire, {}};
    spec.options.max_force_evals = 300;
    bench::run_method(scene, spec, 0, {}, 0.0);
  } catch (const InputError&) {
  }
  return 0;
}
