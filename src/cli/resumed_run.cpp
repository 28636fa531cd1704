#include "resumed_run.hpp"

#include <fmt/format.h>

#include "loosepack/core/errors.hpp"
#include "loosepack/io/atomic_file.hpp"
#include "loosepack/io/state_json.hpp"
#include "run_folder.hpp"

namespace loosepack::cli {

ResumedRun open_resumed_run(const CLI::App& sub, const std::string& folder, const std::vector<std::string>& settled) {
  for (const auto& flag : settled)
    if (sub.count(flag) > 0)
      throw InputError(fmt::format("--resume takes the run's settings from its checkpoint; do not pass {}", flag));
  ResumedRun run;
  run.dir = folder;
  run.checkpoint_file = run.dir / "checkpoint.json";
  if (!std::filesystem::exists(run.checkpoint_file))
    throw InputError(fmt::format("--resume {}: no checkpoint.json in that folder", run.dir.string()));
  run.checkpoint = read_json_file(run.checkpoint_file);
  const std::string source = run.checkpoint_file.string();
  if (!run.checkpoint.is_object() || !run.checkpoint.contains("state"))
    throw InputError(fmt::format("{}: the checkpoint has no state", source));
  run.dim = read_state_dimension(run.checkpoint.at("state"), source);
  if (const auto it = run.checkpoint.find("input"); it != run.checkpoint.end() && it->is_string())
    run.input = it->get<std::string>();
  ensure_writable_folder(run.dir);
  remove_stale_temporaries(run.dir);
  return run;
}

}  // namespace loosepack::cli
