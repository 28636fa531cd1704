#pragma once
// The checkpoint of a decompression (`loosepack-checkpoint/1`): its configuration and its
// progress, written after every trial, so that a killed run resumes where it stood.
#include <string>

#include <nlohmann/json.hpp>

#include "loosepack/protocol/decompression.hpp"

namespace loosepack {

inline constexpr const char* checkpoint_format = "loosepack-checkpoint/1";

nlohmann::json config_to_json(const DecompressionConfig& config);
// Throws InputError (prefixed by source, a file name, say) when a field has the wrong type,
// does not fit its field, or is out of range (DecompressionConfig::is_valid).
DecompressionConfig config_from_json(const nlohmann::json& j, const std::string& source = "");

template <int D>
nlohmann::json checkpoint_json(const DecompressionConfig& config, const DecompressionProgress<D>& progress);

// Reads the progress back; throws InputError when the checkpoint is malformed, a value is
// out of range, or its state does not match its config (n, mu).
template <int D>
DecompressionProgress<D> progress_from_checkpoint(const nlohmann::json& checkpoint,
                                                  const std::string& source);

// trace.csv: the exact header of DESIGN.md section 6 and one row per accepted state.
std::string trace_csv(const std::vector<TraceRow>& trace);

// moduli.csv: one row per accepted state, the trace's step, phi, pressure and z beside its
// elastic constants (empty cells where it has none) and their seconds.
std::string moduli_csv(const std::vector<TraceRow>& trace, const std::vector<StateModuli>& moduli);

}  // namespace loosepack
