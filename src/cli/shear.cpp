// loosepack shear: athermal quasistatic simple shear of a state (protocol/shear.hpp), with
// its stress-strain curve, the states of its plastic events and a checkpoint per step.
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "loosepack/core/errors.hpp"
#include "loosepack/core/memory_limit.hpp"
#include "loosepack/io/atomic_file.hpp"
#include "loosepack/io/packing_output.hpp"
#include "loosepack/io/state_json.hpp"
#include "loosepack/protocol/shear.hpp"
#include "loosepack/rigidity/moduli.hpp"
#include "resumed_run.hpp"
#include "run_folder.hpp"

namespace loosepack::cli {
namespace {

namespace fs = std::filesystem;

struct ShearArgs {
  std::string input;
  std::string out;
  std::string resume;
  ShearConfig config;
  bool quiet = false;
};

// C_xyxy of the relaxed start from its Hessian, where it has one (frictionless, rigid).
template <int D>
std::optional<double> hessian_shear_modulus(const Packing<D>& start) {
  if (start.frictional()) return std::nullopt;
  try {
    return rigidity::elastic_constants(start)(0, 1, 0, 1);
  } catch (const InputError&) {
    return std::nullopt;
  }
}

template <int D>
nlohmann::json shear_summary(const ShearConfig& config, const ShearProgress<D>& progress,
                             std::optional<double> modulus) {
  long events = 0, unconverged = 0;
  for (const auto& row : progress.trace) {
    events += row.event ? 1 : 0;
    unconverged += row.converged ? 0 : 1;
  }
  const auto& first = progress.trace.front();
  const auto& last = progress.trace.back();
  nlohmann::json slope;
  if (progress.trace.size() > 1)
    slope = (progress.trace[1].shear_stress - first.shear_stress) / (progress.trace[1].strain - first.strain);
  return {{"config", shear_config_to_json(config)},
          {"steps", static_cast<long>(progress.trace.size()) - 1},
          {"strain", last.strain},
          {"shear_stress", last.shear_stress},
          {"pressure", last.measures.pressure},
          {"events", events},
          {"unconverged_steps", unconverged},
          {"initial_slope", slope},
          {"shear_modulus_xy", modulus ? nlohmann::json(*modulus) : nlohmann::json()},
          {"force_evals", progress.force_evals},
          {"wall_seconds", progress.wall_seconds}};
}

template <int D>
int run(const ShearArgs& a, const ShearConfig& config, const fs::path& dir, ShearProgress<D> progress,
        std::optional<double> modulus) {
  require_memory(baseline_bytes + protocol_bytes(D, progress.state.size(),
                                                 progress.state.size() * max_contacts_per_particle(D),
                                                 progress.state.frictional()),
                 fmt::format("shear of {} particles", progress.state.size()),
                 "state, neighbour list, minimiser and output");
  fs::create_directories(dir / "events");
  const std::function<bool(const ShearProgress<D>&)> after_step = [&](const ShearProgress<D>& p) {
    const ShearRow& row = p.trace.back();
    if (row.step == 0) modulus = hessian_shear_modulus(p.state);
    // The event's state first, then the trace and the checkpoint that count it: a kill in
    // between leaves a state file that the resumed run writes again.
    if (row.event) write_packing_state(dir / "events" / fmt::format("step_{:06d}.json", row.step), p.state);
    write_packing_state(dir / "state.json", p.state);
    write_file_atomically(dir / "stress_strain.csv", shear_trace_csv(p.trace));
    nlohmann::json checkpoint = shear_checkpoint_json(config, p);
    checkpoint["input"] = a.input;
    checkpoint["start_shear_modulus"] = modulus ? nlohmann::json(*modulus) : nlohmann::json();
    write_file_atomically(dir / "checkpoint.json", checkpoint.dump() + "\n");
    if (!a.quiet)
      fmt::print(stderr, "step {:>5}  strain {:.6g}  sigma_xy {:.6g}  p {:.6g}  z {:.4f}  evals {}{}{}\n", row.step,
                 row.strain, row.shear_stress, row.measures.pressure, row.measures.z, row.force_evals,
                 row.event ? fmt::format("  event (drop {:.3g})", row.stress_drop) : "",
                 row.converged ? "" : "  NOT CONVERGED");
    return true;
  };
  run_shear(config, progress, after_step);
  nlohmann::json summary = shear_summary(config, progress, modulus);
  summary["state"] = a.input;
  write_file_atomically(dir / "summary.json", summary.dump(2) + "\n");
  const long unconverged = summary["unconverged_steps"].get<long>();
  if (unconverged > 0) {
    fmt::print(stderr, "loosepack: run failed: {} of {} steps did not converge (column converged of {})\n",
               unconverged, progress.trace.size(), (dir / "stress_strain.csv").string());
    return 1;
  }
  if (!a.quiet)
    fmt::print(stderr, "sheared to {:g} in {} steps: {} plastic events; {}\n", summary["strain"].get<double>(),
               summary["steps"].get<long>(), summary["events"].get<long>(), dir.string());
  return 0;
}

}  // namespace

Command add_shear(CLI::App& app) {
  auto args = std::make_shared<ShearArgs>();
  CLI::App* sub = app.add_subcommand(
      "shear", "Athermal quasistatic simple shear of a state (Lees-Edwards box): stress-strain and plastic events");
  sub->add_option("state", args->input, "Input state (loosepack-state/1 JSON); relaxed at its own box first");
  ShearConfig& c = args->config;
  sub->add_option("--strain-step", c.strain_step, "Shear strain of one step")->capture_default_str();
  sub->add_option("--max-strain", c.max_strain, "Total shear strain")->capture_default_str();
  sub->add_option("--event-drop", c.event_drop,
                  "A step is a plastic event when sigma_xy falls by more than this times the pressure")
      ->capture_default_str();
  sub->add_option("--minimiser", c.relax.minimiser,
                  "fire, cg, lbfgs (NLopt), lbfgs-lean, newton or damped (also fire2006); default fire, "
                  "cg (in passes) with friction");
  sub->add_option("--tol", c.relax.options.tol, "Max force relative to the mean normal force")->capture_default_str();
  sub->add_option("--abs-tol", c.relax.options.abs_tol, "Absolute floor of the max force")->capture_default_str();
  sub->add_option("--max-evals", c.relax.options.max_force_evals, "Force evaluations allowed per step")
      ->capture_default_str();
  sub->add_option("--out", args->out, "Output folder (required unless --resume)");
  sub->add_option("--resume", args->resume, "Continue the run in this folder from its checkpoint");
  sub->add_flag("--quiet", args->quiet, "No progress on stderr");
  auto run_it = [args, sub]() -> int {
    ShearArgs& a = *args;
    ShearConfig& c = a.config;
    if (!a.resume.empty()) {
      const ResumedRun r = open_resumed_run(*sub, a.resume, {"state", "--strain-step", "--max-strain", "--event-drop",
                                                               "--minimiser", "--tol", "--abs-tol", "--max-evals", "--out"});
      const std::string source = r.checkpoint_file.string();
      const ShearConfig config = shear_config_from_json(r.checkpoint.value("config", nlohmann::json()), source);
      a.input = r.input;
      std::optional<double> modulus;
      if (const auto it = r.checkpoint.find("start_shear_modulus"); it != r.checkpoint.end() && it->is_number())
        modulus = it->get<double>();
      const auto go_on = [&]<int D>(ShearProgress<D> progress) {
        if (progress.finished) return 0;
        return run<D>(a, config, r.dir, std::move(progress), modulus);
      };
      return r.dim == 2 ? go_on(shear_progress_from_checkpoint<2>(r.checkpoint, source))
                        : go_on(shear_progress_from_checkpoint<3>(r.checkpoint, source));
    }
    if (a.input.empty()) throw InputError("shear needs a STATE (or --resume DIR)");
    if (a.out.empty()) throw InputError("shear needs --out DIR, the folder of its outputs");
    std::string why;
    if (!c.is_valid(&why)) throw InputError(why);
    const fs::path dir = a.out;
    if (fs::exists(dir / "checkpoint.json"))
      throw InputError(fmt::format("--out {} already holds a run: continue it with --resume {} or choose another folder",
                                   dir.string(), dir.string()));
    const auto state = read_json_file(a.input);
    const int dim = read_state_dimension(state, a.input);
    const auto begin = [&]<int D>(ShearProgress<D> progress) {
      progress.state = state_from_json<D>(state, a.input);
      if (sub->count("--minimiser") == 0) c.relax.minimiser = default_minimiser(progress.state.frictional());
      ensure_writable_folder(dir);
      const nlohmann::json run_file = {{"config", shear_config_to_json(c)}, {"state", a.input}};
      write_file_atomically(dir / "run.json", run_file.dump(2) + "\n");
      return run<D>(a, c, dir, std::move(progress), std::nullopt);
    };
    return dim == 2 ? begin(ShearProgress<2>{}) : begin(ShearProgress<3>{});
  };
  return {sub, run_it};
}

}  // namespace loosepack::cli
