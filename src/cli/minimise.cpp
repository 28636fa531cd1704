// loosepack minimise: relax a state at fixed box and report how the minimiser did.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "loosepack/analysis/measure.hpp"
#include "loosepack/core/errors.hpp"
#include "loosepack/core/memory_limit.hpp"
#include "loosepack/energy/system.hpp"
#include "loosepack/io/atomic_file.hpp"
#include "loosepack/io/packing_output.hpp"
#include "loosepack/io/state_json.hpp"
#include "loosepack/protocol/relax_state.hpp"
#include "run_folder.hpp"

namespace loosepack::cli {
namespace {

struct MinimiseArgs {
  std::string input;
  std::string output;
  std::string report;
  RelaxSettings settings;
  bool quiet = false;
};

template <int D>
int run(const MinimiseArgs& a, const nlohmann::json& state) {
  Packing<D> p = state_from_json<D>(state, a.input);
  require_memory(baseline_bytes + protocol_bytes(D, p.size(), p.size() * max_contacts_per_particle(D),
                                                 p.frictional()),
                 fmt::format("minimise of {} ({} particles)", a.input, p.size()),
                 "state, neighbour list, minimiser and output");
  const RelaxOutcome outcome = relax_state(p, a.settings);
  const auto& summary = outcome.summary;
  write_packing_state(a.output, p);
  if (!a.report.empty())
    write_file_atomically(a.report, relax_report_json(outcome, a.settings).dump(2) + "\n");
  if (!a.quiet) fmt::print(stderr, "{}\n", summary.brief_report());
  if (outcome.unjammed) {
    if (!a.quiet)
      fmt::print(stderr, "unjammed: the energy per particle fell below {:g}\n", a.settings.unjammed_energy);
    return 0;
  }
  if (!summary.converged()) {
    fmt::print(stderr, "loosepack: run failed: the minimisation did not converge ({}); the state "
               "reached is in {}\n", minimise::to_string(summary.termination), a.output);
    return 1;
  }
  return 0;
}

}  // namespace

Command add_minimise(CLI::App& app) {
  auto args = std::make_shared<MinimiseArgs>();
  CLI::App* sub = app.add_subcommand("minimise", "Relax a state at fixed box");
  sub->add_option("state", args->input, "Input state (loosepack-state/1 JSON)")->required();
  sub->add_option("--out", args->output, "Output state")->required();
  sub->add_option("--minimiser", args->settings.minimiser, "fire, cg, lbfgs (NLopt), lbfgs-lean, newton or damped (also fire2006)")->capture_default_str();
  sub->add_option("--friction-solver", args->settings.friction_solver,
                  "With friction: auto, coulomb (the minimiser on the Coulomb-law force) or passes "
                  "(outer passes on the incremental potential of frozen slip limits); auto is "
                  "passes for cg, lbfgs and newton, coulomb otherwise")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "coulomb", "passes"}));
  sub->add_option("--tol", args->settings.options.tol, "Max force relative to the mean normal force")->capture_default_str();
  sub->add_option("--abs-tol", args->settings.options.abs_tol, "Absolute floor of the max force")->capture_default_str();
  sub->add_option("--max-evals", args->settings.options.max_force_evals, "Force evaluations allowed")->capture_default_str();
  sub->add_option("--max-move", args->settings.options.max_step,
                  "Largest displacement of one particle in one minimiser step (lengths)")
      ->capture_default_str();
  sub->add_option("--phi", args->settings.phi,
                  "First rescale the state affinely to this packing fraction (a strain step: "
                  "springs as committed)");
  sub->add_option("--unjammed-energy", args->settings.unjammed_energy,
                  "Stop once the energy per particle falls below this (k_n d^2): the state "
                  "unjams; reported as unjammed, exit 0");
  sub->add_option("--report", args->report, "Write the minimiser's summary as JSON here");
  sub->add_flag("--quiet", args->quiet, "Print nothing on success");
  auto run_it = [args]() -> int {
    args->settings.validated_method();
    // Outputs are checked before the work, so a bad path never leaves half the outputs.
    ensure_writable_file(args->output, "--out");
    if (!args->report.empty()) ensure_writable_file(args->report, "--report");
    const auto state = read_json_file(args->input);
    const int dim = read_state_dimension(state, args->input);
    return dim == 2 ? run<2>(*args, state) : run<3>(*args, state);
  };
  return {sub, run_it};
}

}  // namespace loosepack::cli
