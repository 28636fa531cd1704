#pragma once
// --dist and --diameters: the diameters of a random start, as decompress, sweep and random
// take them.
#include <string>

#include <CLI/CLI.hpp>

#include "loosepack/protocol/decompression.hpp"

namespace loosepack::cli {

struct SizeOptions {
  std::string dist = "default";
  std::string diameters_file;
};

void add_size_options(CLI::App* sub, SizeOptions& options);

// The size_distribution of the options (--diameters: "file:" and its absolute path); throws
// InputError when both are given.
std::string size_distribution_of(const CLI::App* sub, const SizeOptions& options);

// Sets config.size_distribution; with --diameters also n, which --n, when given, must equal.
void apply_size_options(const CLI::App* sub, const SizeOptions& options, DecompressionConfig& config);

// Draws the start's diameters (refusing, before anything is written, those that do not fit
// the box) and warns on stderr when their mean is far from 1, the length unit of the
// protocol's skin, move cap and thresholds.
void check_start_diameters(const DecompressionConfig& config);

}  // namespace loosepack::cli
