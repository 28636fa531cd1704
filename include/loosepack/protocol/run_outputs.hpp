#pragma once
// The files of a decompression run (DESIGN.md section 6) and its summary, shared by
// `loosepack decompress` and the Python module: summary.json, trace.csv, jammed.json and the
// checkpoint, each written atomically.
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "loosepack/core/packing.hpp"
#include "loosepack/protocol/decompression.hpp"

namespace loosepack {

// summary.json without its "rigidity" entry.
nlohmann::json decompression_summary_json(const DecompressionConfig& config, const DecompressionResult& result);

// The rigidity report of a state for summary.json, or {"error": ...} when the analysis
// would not fit in memory or fails: finished work is never lost to the add-on.
template <int D>
nlohmann::json rigidity_summary(const Packing<D>& p);

// decompression_summary_json of the finished progress, with its rigidity entry.
template <int D>
nlohmann::json final_summary(const DecompressionConfig& config, const DecompressionProgress<D>& progress);

// checkpoint.json of the progress so far; `dump` is the dump file as the checkpoint records it.
template <int D>
void write_checkpoint(const std::filesystem::path& dir, const DecompressionConfig& config,
                      const DecompressionProgress<D>& progress, const std::optional<std::string>& dump = {});

// trace.csv and jammed.json of the accepted states so far, and moduli.csv when the run
// computes moduli.
template <int D>
void write_accepted_states(const std::filesystem::path& dir, const DecompressionProgress<D>& progress);

// The force distributions of the last jammed state and summary.json (given: final_summary).
template <int D>
void write_final_outputs(const std::filesystem::path& dir, const DecompressionProgress<D>& progress,
                         const nlohmann::json& summary);

}  // namespace loosepack
