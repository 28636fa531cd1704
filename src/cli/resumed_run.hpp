#pragma once
// Opening a run folder for --resume (shear, compress): the flags the checkpoint settles are
// refused, the checkpoint is read and its state's dimension found, the folder checked and
// the temporaries of killed sessions removed.
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

namespace loosepack::cli {

struct ResumedRun {
  std::filesystem::path dir;
  std::filesystem::path checkpoint_file;
  nlohmann::json checkpoint;
  int dim = 0;
  std::string input;  // the start the checkpoint names ("input")
};

// Throws InputError when one of `settled` was given, the folder has no checkpoint.json, or
// the checkpoint holds no state.
ResumedRun open_resumed_run(const CLI::App& sub, const std::string& folder, const std::vector<std::string>& settled);

}  // namespace loosepack::cli
