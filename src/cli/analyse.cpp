// loosepack analyse: rigidity and isostaticity of a state (DESIGN.md section 5).
#include <cstdio>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "validators.hpp"
#include "loosepack/core/errors.hpp"
#include "loosepack/core/memory_limit.hpp"
#include "loosepack/io/atomic_file.hpp"
#include "loosepack/io/state_json.hpp"
#include "loosepack/rigidity/analyse.hpp"
#include "run_folder.hpp"

namespace loosepack::cli {
namespace {

struct AnalyseArgs {
  std::string input;
  std::string json;
  rigidity::RigidityOptions options;
  bool moduli = false;
  bool quiet = false;
};

// Why a state has no elastic constants (analyse_rigidity leaves them empty), for --moduli.
std::string why_no_moduli(const rigidity::RigidityReport& r) {
  if (r.frictional) return fmt::format("the state is frictional (mu = {}); the moduli are computed for mu = 0", r.mu);
  if (r.max_residual > 1e-6)
    return fmt::format("the state is not balanced: max residual {:.3g} of the mean normal force, above 1e-6", r.max_residual);
  return fmt::format("the state is not jammed: {} floppy modes, {} zero and {} negative Hessian modes",
                     r.floppy_modes, r.hessian_zero_modes, r.hessian_negative_modes);
}

template <int D>
int run(const AnalyseArgs& a, const nlohmann::json& state) {
  const Packing<D> p = state_from_json<D>(state, a.input);
  require_memory(baseline_bytes + rigidity_bytes(D, p.size(), p.frictional()) +
                     protocol_bytes(D, p.size(), p.size() * max_contacts_per_particle(D), p.frictional()),
                 fmt::format("analyse of {} ({} particles)", a.input, p.size()),
                 "the sparse QR and LDL^T factors grow as N^(4/3) in 3D, N log N in 2D");
  const rigidity::RigidityReport report = rigidity::analyse_rigidity(p, a.options);
  if (a.moduli && !report.bulk_modulus)
    throw InputError(fmt::format("{} has no elastic constants: {}", a.input, why_no_moduli(report)));
  if (!a.json.empty()) {
    nlohmann::json out = rigidity::to_json(report);
    out["state"] = a.input;
    write_file_atomically(a.json, out.dump(2) + "\n");
  }
  if (!a.quiet) fmt::print("{}", rigidity::format_report(report));
  return 0;
}

}  // namespace

Command add_analyse(CLI::App& app) {
  auto args = std::make_shared<AnalyseArgs>();
  CLI::App* sub = app.add_subcommand(
      "analyse", "Rigidity of a state: rattlers, constraints, rank, floppy and zero modes, verdict");
  sub->add_option("state", args->input, "Input state (loosepack-state/1 JSON)")->required();
  sub->add_option("--json", args->json, "Write the report as JSON here");
  sub->add_option("--rank-tol", args->options.rank_tolerance,
                  "SPQR rank tolerance (negative: SPQR's default)")
      ->capture_default_str()
      ->check(finite_number());
  sub->add_option("--zero-tol", args->options.zero_eigenvalue,
                  "Hessian eigenvalues below this times max(k_n, k_t) count as zero")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_flag("--moduli", args->moduli,
                "Require the elastic constants: refuse (exit 2) a state without them, saying why");
  sub->add_flag("--quiet", args->quiet, "Print nothing on success");
  auto run_it = [args]() -> int {
    if (!args->json.empty()) ensure_writable_file(args->json, "--json");
    const auto state = read_json_file(args->input);
    const int dim = read_state_dimension(state, args->input);
    return dim == 2 ? run<2>(*args, state) : run<3>(*args, state);
  };
  return {sub, run_it};
}

}  // namespace loosepack::cli
