// libFuzzer target: the checkpoint reader (loosepack-checkpoint/1) as `decompress --resume`
// uses it: the configuration, then the progress and its state, then the fit of the trace and
// one decompression trial (with a small budget). Bad input must end in InputError.
#include <algorithm>
#include <cstdint>

#include <nlohmann/json.hpp>

#include "fuzz_input.hpp"
#include "loosepack/core/errors.hpp"
#include "loosepack/io/state_json.hpp"
#include "loosepack/protocol/checkpoint.hpp"

using namespace loosepack;

namespace {

template <int D>
void resume(const nlohmann::json& checkpoint, DecompressionConfig config, const std::string& source) {
  DecompressionProgress<D> progress = progress_from_checkpoint<D>(checkpoint, source);
  decompression_result(config, progress);
  // One trial at most, cheaply: the point is what the protocol makes of the values read.
  config.max_trials = static_cast<int>(std::min<long>(config.max_trials, progress.trials + 1));
  config.minimiser.max_force_evals = std::min(config.minimiser.max_force_evals, 500L);
  config.minimiser.stall_window = std::min(config.minimiser.stall_window, 500L);
  continue_decompression(config, progress, DecompressionHooks<D>{});
  decompression_result(config, progress);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = fuzz::as_file(data, size);
  try {
    const nlohmann::json checkpoint = read_json_file(path);
    DecompressionConfig config;
    try {
      config = config_from_json(checkpoint.at("config"));
    } catch (const nlohmann::json::exception&) {
      return 0;  // the CLI reports these as bad input
    }
    if (config.dim == 2) resume<2>(checkpoint, config, path.string());
    else resume<3>(checkpoint, config, path.string());
  } catch (const InputError&) {
  }
  return 0;
}
