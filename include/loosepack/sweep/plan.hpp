#pragma once
// A sweep: decompressions over friction coefficients x seeds x scenes x preparations x
// histories, each one `loosepack decompress` run in its own folder.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace loosepack::sweep {

struct Scene {
  int dim = 3;
  int n = 1024;
};
// "3d-n1024" or "2d-n1024"; throws InputError naming the text otherwise.
Scene parse_scene(const std::string& text);
std::string to_string(const Scene& scene);

struct Plan {
  std::vector<double> mus{0.0, 0.001, 0.01, 0.1, 0.2, 0.5, 1.0, 10.0};
  std::vector<std::uint64_t> seeds{1, 2, 3, 4, 5};
  std::vector<Scene> scenes{{3, 1024}, {2, 1024}};
  std::vector<std::string> preps{"quench"};
  std::vector<std::string> histories{"static"};
  // decompress --commit-interval of the frictional runs; unset: decompress's default. (The
  // run names do not carry it: a folder holding a run with another interval is refused.)
  std::optional<long> commit_interval;
  // decompress --dist of every run, or "file:PATH" for --diameters PATH (whose count must be
  // every scene's N). The run names do not carry it either.
  std::string size_distribution = "default";
  // decompress --moduli on the frictionless runs (the others have no elastic constants).
  bool moduli = false;
  // decompress --threads of every run.
  int threads = 1;
};

// One decompression: its folder and the arguments after the executable. The arguments
// carry --continue, so running a task again resumes or skips it.
struct Task {
  std::string name;
  std::filesystem::path folder;
  std::vector<std::string> args;
};

// Every task of the plan, seed by seed, and within a seed 3D first, then large N and large
// mu: a sweep stopped part way (runs of hours, over several sessions) holds a few seeds of
// every setting rather than every seed of some, and its tail is the short 2D frictionless
// runs. Throws InputError naming the first setting a run would refuse.
std::vector<Task> tasks_of(const Plan& plan, const std::filesystem::path& out);

// A run folder holding summary.json has finished.
bool finished(const Task& task);

// A task as one shell command line, with the executable and folder quoted.
std::string command_line(const std::string& executable, const Task& task);

}  // namespace loosepack::sweep
