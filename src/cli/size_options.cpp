#include "size_options.hpp"

#include <filesystem>
#include <numeric>

#include <fmt/format.h>

#include "loosepack/core/errors.hpp"
#include "loosepack/core/size_distribution.hpp"

namespace loosepack::cli {

void add_size_options(CLI::App* sub, SizeOptions& options) {
  sub->add_option("--dist", options.dist,
                  "Diameters of the random start: default (3D d = 1; 2D 50:50 d = 1 and 1.4), mono, "
                  "bidisperse:RATIO[:FRACTION], uniform:MIN:MAX or lognormal:MEAN:SIGMA (mean "
                  "diameter, standard deviation of ln d)")
      ->capture_default_str();
  sub->add_option("--diameters", options.diameters_file,
                  "File of the start's diameters, one a line (excludes --dist)");
}

std::string size_distribution_of(const CLI::App* sub, const SizeOptions& options) {
  if (options.diameters_file.empty()) return options.dist;
  if (sub->count("--dist") > 0) throw InputError("--dist and --diameters exclude each other: give one");
  return "file:" + std::filesystem::absolute(options.diameters_file).lexically_normal().string();
}

void apply_size_options(const CLI::App* sub, const SizeOptions& options, DecompressionConfig& config) {
  config.size_distribution = size_distribution_of(sub, options);
  if (options.diameters_file.empty()) return;
  const auto count = static_cast<long long>(read_diameters_file(options.diameters_file).size());
  if (sub->count("--n") == 0) {
    if (count > max_particles)
      throw InputError(fmt::format("--diameters {}: holds {} diameters, more than the largest supported N, {}",
                                   options.diameters_file, count, max_particles));
    config.n = static_cast<int>(count);
  } else if (count != config.n) {
    throw InputError(fmt::format("--diameters {}: holds {} diameters, but --n is {}", options.diameters_file,
                                 count, config.n));
  }
}

void check_start_diameters(const DecompressionConfig& config) {
  const auto d = start_diameters(config);
  const double mean = std::accumulate(d.begin(), d.end(), 0.0) / static_cast<double>(d.size());
  if (mean < 0.5 || mean > 2.0)
    fmt::print(stderr,
               "loosepack: note: the mean diameter is {:.4g}; the neighbour skin, the move cap and the "
               "unjamming and fit thresholds are set for diameters near 1\n",
               mean);
}

}  // namespace loosepack::cli
