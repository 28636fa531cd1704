#pragma once
// The checkpoint of a decompression (`loosepack-checkpoint/1`): its configuration and its
// progress, written after every trial, so that a killed run resumes where it stood.
#include <string>

#include <nlohmann/json.hpp>

#include "loosepack/protocol/decompression.hpp"

namespace loosepack {

inline constexpr const char* checkpoint_format = "loosepack-checkpoint/1";

nlohmann::json config_to_json(const DecompressionConfig& config);
DecompressionConfig config_from_json(const nlohmann::json& j);

nlohmann::json trace_row_to_json(const TraceRow& row);
TraceRow trace_row_from_json(const nlohmann::json& j);

template <int D>
nlohmann::json checkpoint_json(const DecompressionConfig& config, const DecompressionProgress<D>& progress);

// Reads the progress back; throws InputError when the checkpoint is malformed.
template <int D>
DecompressionProgress<D> progress_from_checkpoint(const nlohmann::json& checkpoint,
                                                  const std::string& source);

// trace.csv: the exact header of DESIGN.md section 6 and one row per accepted state.
std::string trace_csv(const std::vector<TraceRow>& trace);

}  // namespace loosepack
