// loosepack random: the random start a decompression begins from, as a state file, so that
// other tools (LAMMPS, benchmarks/lammps_md) can start from the same configuration.
#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "commands.hpp"
#include "validators.hpp"
#include "loosepack/core/memory_limit.hpp"
#include "loosepack/core/errors.hpp"
#include "loosepack/io/packing_output.hpp"
#include "loosepack/protocol/decompression.hpp"
#include "run_folder.hpp"
#include "size_options.hpp"

namespace loosepack::cli {

namespace {
struct RandomArgs {
  int dim = 3;
  int n = 1024;
  std::optional<double> phi;  // unset: decompress's default phi-init
  double mu = 0.0;
  double kt_ratio = 1.0;
  std::uint64_t seed = 1;
  SizeOptions sizes;
  std::string out;
};

template <int D>
void write_random(const RandomArgs& a, const DecompressionConfig& c) {
  write_packing_state(a.out, random_start<D>(c));
}
}  // namespace

Command add_random(CLI::App& app) {
  auto args = std::make_shared<RandomArgs>();
  CLI::App* sub = app.add_subcommand(
      "random", "Write the random start of a decompression (decompress's scene, seed and phi-init)");
  sub->add_option("--dim", args->dim, "Dimension, 2 or 3")->capture_default_str();
  sub->add_option("--n", args->n, "Number of particles")->capture_default_str()->check(particle_count());
  sub->add_option("--phi", args->phi, "Packing fraction (default: decompress's phi-init, 0.65 in 3D, 0.86 in 2D)");
  sub->add_option("--mu", args->mu, "Friction coefficient written into the state")->capture_default_str();
  sub->add_option("--kt-ratio", args->kt_ratio, "k_t / k_n written into the state")->capture_default_str();
  sub->add_option("--seed", args->seed, "Random seed, as decompress --seed")->capture_default_str()->check(seed_value());
  add_size_options(sub, args->sizes);
  sub->add_option("--out", args->out, "Output state (loosepack-state/1 JSON)")->required();
  auto run_it = [args, sub]() -> int {
    const RandomArgs& a = *args;
    DecompressionConfig c = random_start_config(a.dim, a.n, a.phi, a.seed, a.mu, a.kt_ratio);
    apply_size_options(sub, a.sizes, c);
    check_start_diameters(c);
    ensure_writable_file(a.out, "--out");
    if (a.dim == 2)
      write_random<2>(a, c);
    else
      write_random<3>(a, c);
    return 0;
  };
  return {sub, run_it};
}

}  // namespace loosepack::cli
