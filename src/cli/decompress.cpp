// loosepack decompress: the jamming point of a random packing (DESIGN.md sections 4, 6).
#include <charconv>
#include <chrono>
#include <climits>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <new>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "loosepack/core/errors.hpp"
#include "loosepack/core/memory_limit.hpp"
#include "loosepack/io/atomic_file.hpp"
#include "loosepack/io/lammps_dump.hpp"
#include "loosepack/io/packing_output.hpp"
#include "loosepack/io/state_json.hpp"
#include "loosepack/protocol/checkpoint.hpp"
#include "loosepack/protocol/run_outputs.hpp"
#include "run_folder.hpp"
#include "size_options.hpp"
#include "validators.hpp"

namespace loosepack::cli {
namespace {

namespace fs = std::filesystem;

struct DecompressArgs {
  DecompressionConfig config;
  std::string minimiser = "fire";
  std::string out;
  std::string resume;
  std::string dump;
  SizeOptions sizes;
  bool continue_run = false;
  bool quiet = false;
};

std::string mu_label(double mu) { return fmt::format("{:g}", mu); }

// --continue on a folder that holds a run: its settings must be those asked for.
void require_same_settings(const DecompressionConfig& config, const fs::path& checkpoint) {
  const auto saved = read_json_file(checkpoint);
  if (!saved.contains("config"))
    throw InputError(fmt::format("{}: malformed checkpoint: no config", checkpoint.string()));
  // Read as a resume reads it: settings that older runs lack take the value they ran with.
  const nlohmann::json held = config_to_json(config_from_json(saved["config"], checkpoint.string()));
  const nlohmann::json asked = config_to_json(config);
  for (const auto& [key, value] : asked.items())
    if (!held.contains(key) || held[key] != value)
      throw InputError(fmt::format("--continue: {} holds a run with {} = {}, not {}",
                                   checkpoint.parent_path().string(), key,
                                   held.value(key, nlohmann::json()).dump(), value.dump()));
}

// A finished run is not run again: its exit status is read from its summary.
int finished_run_status(const fs::path& dir, bool quiet) {
  const auto summary = read_json_file(dir / "summary.json");
  if (!quiet) fmt::print(stderr, "{} has finished; nothing to do\n", dir.string());
  return summary.value("converged", false) ? 0 : 1;
}

// The dump of a run: the file, and how its checkpoint records it (relative to the run
// folder when inside it, so that a copied run folder takes its dump along).
struct DumpTarget {
  fs::path file;  // empty: no dump
  std::string recorded;
};

// The folder a file directly inside dir would have, spelt as the parent of a dump path is.
fs::path folder_path(const fs::path& dir) { return (fs::absolute(dir) / "x").lexically_normal().parent_path(); }

DumpTarget dump_target(const fs::path& file, const fs::path& dir) {
  if (file.empty()) return {};
  const fs::path absolute = fs::absolute(file).lexically_normal();
  const fs::path relative = absolute.lexically_relative(folder_path(dir));
  const bool inside = !relative.empty() && *relative.begin() != "..";
  return {file, inside ? relative.string() : absolute.string()};
}

// A new run: --dump, which must not be one of the run's own files.
DumpTarget new_dump(const std::string& dump, const fs::path& dir) {
  if (dump.empty()) return {};
  const fs::path file(dump);
  const fs::path above = folder_path(dir).lexically_relative(fs::absolute(file).lexically_normal());
  if (!above.empty() && *above.begin() != "..")
    throw InputError(fmt::format("--dump {}: that is the run folder or one that holds it", dump));
  if (fs::absolute(file).lexically_normal().parent_path() == folder_path(dir))
    for (const char* own : {"checkpoint.json", "trace.csv", "moduli.csv", "jammed.json", "summary.json", "run.json",
                            "force_fn.csv", "force_ft.csv", "zeta.csv", "unconverged_preparation.json"})
      if (file.filename() == own)
        throw InputError(fmt::format("--dump {}: that is the run's own {}", dump, own));
  return dump_target(file, dir);
}

// A resumed run: the dump its checkpoint records, which --dump may repeat but not add or move
// (the frames of the steps before could not be written again).
DumpTarget resumed_dump(const std::string& dump, const fs::path& dir) {
  const fs::path checkpoint = dir / "checkpoint.json";
  const auto saved = read_json_file(checkpoint);
  fs::path recorded;
  if (const auto it = saved.find("dump"); it != saved.end()) {
    if (!it->is_string() || it->get<std::string>().empty())
      throw InputError(fmt::format("{}: dump is {}, expected a file name", checkpoint.string(), it->dump()));
    recorded = it->get<std::string>();
    if (recorded.is_relative()) recorded = dir / recorded;
  }
  if (!dump.empty()) {
    if (recorded.empty())
      throw InputError(fmt::format("--dump {}: the run in {} was started without --dump, and the "
                                   "frames of its steps so far cannot be written now",
                                   dump, dir.string()));
    // Spelt differently, the same file (links resolved where the path exists).
    const auto resolved = [](const fs::path& p) {
      std::error_code ec;
      const fs::path canonical = fs::weakly_canonical(p, ec);
      return ec ? fs::absolute(p).lexically_normal() : canonical;
    };
    if (resolved(dump) != resolved(recorded))
      throw InputError(fmt::format("--dump {}: the run in {} writes its dump to {}; give that or no --dump",
                                   dump, dir.string(), recorded.string()));
  }
  return dump_target(recorded, dir);
}

// On resume the dump holds a frame per accepted step of the checkpoint's trace, or one fewer
// (a kill between the checkpoint's write and the frame's), and perhaps a partial frame after
// them (a kill mid-append): cut back to the frames of the trace, then the last state's added.
template <int D>
void bring_dump_level(const fs::path& dump, const DecompressionProgress<D>& progress) {
  const DumpScan scan = scan_lammps_dump(dump, progress.jammed.size());
  const auto& trace = progress.trace;
  std::size_t kept = 0;
  while (kept < scan.steps.size() && kept < trace.size() && scan.steps[kept] == trace[kept].step) ++kept;
  if (kept + 1 < trace.size())
    throw InputError(fmt::format(
        "dump {} holds the frames of {} of the run's {} accepted steps, and the checkpoint keeps "
        "the last state only: restore the dump, or remove \"dump\" from checkpoint.json to go on "
        "without it", dump.string(), kept, trace.size()));
  keep_lammps_dump_frames(dump, scan, kept);
  if (kept < trace.size()) append_lammps_dump_frame(dump, progress.jammed, trace.back().step);
}

class ProgressPrinter {
 public:
  explicit ProgressPrinter(bool quiet) : quiet_(quiet) {}

  template <int D>
  void operator()(const DecompressionProgress<D>& p, const TrialReport& trial) const {
    if (quiet_) return;
    const auto& m = p.trace.back().measures;
    switch (trial.outcome) {
      case TrialOutcome::Accepted:
        fmt::print(stderr, "step {:4d}  phi {:.8f}  p {:.3e}  z {:.4f}  rattlers {:4d}  evals {:>9d}  "
                   "total {:>10d}  {:.1f} s\n",
                   p.trace.back().step, m.phi, m.pressure, m.z, m.rattlers, trial.summary.force_evals,
                   p.force_evals, p.wall_seconds);
        break;
      case TrialOutcome::Unjammed:
        fmt::print(stderr, "      phi {:.8f} unjammed  evals {:>9d}  total {:>10d}; step halved to {:.2e}\n",
                   trial.phi, trial.summary.force_evals, p.force_evals, p.step_size);
        break;
      case TrialOutcome::Unconverged:
        fmt::print(stderr, "      phi {:.8f} not resolved ({}, residual {:.2e}, energy {:.3e})  evals {:>9d}  "
                   "total {:>10d}; step halved to {:.2e}\n",
                   trial.phi, minimise::to_string(trial.summary.termination), trial.summary.max_residual,
                   trial.summary.energy, trial.summary.force_evals, p.force_evals, p.step_size);
        break;
      case TrialOutcome::Finished:
        break;
    }
  }

 private:
  bool quiet_;
};

template <int D>
int run(const DecompressArgs& args, const DecompressionConfig& config, const fs::path& dir,
        bool resuming, const DumpTarget& dump) {
  const fs::path checkpoint_path = dir / "checkpoint.json";
  const ProgressPrinter print(args.quiet);
  const auto write_accepted = [&](const DecompressionProgress<D>& p) { write_accepted_states(dir, p); };
  const auto write_outputs = [&](const DecompressionProgress<D>& p, const TrialReport& trial) {
    write_checkpoint(dir, config, p, dump.file.empty() ? std::nullopt : std::optional(dump.recorded));
    if (trial.outcome != TrialOutcome::Accepted) return;
    write_accepted(p);
    if (dump.file.empty()) return;
    // The frame of the state as the checkpoint holds it (positions wrapped, springs as
    // listed), which is what a resumed run starts from: its frames are the same bytes.
    const Packing<D> state =
        state_from_json<D>(checkpoint_json(config, p).at("state"), checkpoint_path.string());
    const long step = p.trace.back().step;
    if (p.trace.size() == 1) write_file_atomically(dump.file, lammps_dump_frame(state, step));
    else append_lammps_dump_frame(dump.file, state, step);
  };
  DecompressionProgress<D> progress;
  if (resuming) {
    progress = progress_from_checkpoint<D>(read_json_file(checkpoint_path), checkpoint_path.string());
    if (progress.jammed.size() != config.n)
      throw InputError(fmt::format("{}: the state has {} particles but the config says n = {}",
                                   checkpoint_path.string(), progress.jammed.size(), config.n));
    // A kill after the checkpoint's write can leave these a step behind it, and no later
    // accepted step need come to rewrite them.
    if (!dump.file.empty()) bring_dump_level(dump.file, progress);
    write_accepted(progress);
    if (!args.quiet)
      fmt::print(stderr, "resuming {} at step {} (phi {:.8f}) after {} trials\n", dir.string(),
                 progress.trace.back().step, progress.trace.back().measures.phi, progress.trials);
  } else {
    if (!args.quiet)
      fmt::print(stderr, "preparing {}D, N = {}, seed {}: {}\n", D, config.n, config.seed,
                 config.prep == "frictional"
                     ? fmt::format("compressing with friction from phi = {} to {}",
                                   config.phi_init - config.prep_range, config.phi_init)
                 : config.prep == "quench"
                     ? fmt::format("quenching a random packing at phi = {} with friction on, by {}",
                                   config.phi_init,
                                   config.prep_relaxation == "md" ? "damped MD, then the minimiser"
                                                                  : "the minimiser")
                     : fmt::format("relaxing a random packing at phi = {}", config.phi_init));
    const CompressionCallback compression_progress = [&](const PackingMeasures& m,
                                                         const minimise::Summary& s, long total) {
      if (args.quiet) return;
      fmt::print(stderr, "compress  phi {:.8f}  p {:.3e}  z {:.4f}  evals {:>9d}  total {:>10d}\n",
                 m.phi, m.pressure, m.z, s.force_evals, total);
      if (s.stalled_evals > 0) fmt::print(stderr, "          {}\n", s.brief_report());
    };
    // One line per 10,000 MD steps of the quench, and its ending.
    const QuenchCallback quench_progress = [&](const md::Progress& p, const md::Summary* final) {
      if (args.quiet || (!final && p.step % 10'000 != 0)) return;
      fmt::print(stderr, "md  step {:>9d}  t {:.4g}  kinetic {:.3e}  residual {:.3e}  p {:.3e}  contacts {}{}\n",
                 p.step, p.time, p.kinetic_per_particle, p.residual, p.pressure, p.contacts,
                 final ? fmt::format("  {} ({:.1f} s, time step {:.4g})", final->ending,
                                     final->wall_seconds, final->time_step)
                       : "");
    };
    const fs::path unconverged = dir / "unconverged_preparation.json";
    fs::remove(unconverged);  // from an earlier attempt in this folder
    try {
      progress = prepare_decompression<D>(config, compression_progress, quench_progress);
    } catch (const PreparationUnconverged<D>& e) {
      // Kept for inspection: `loosepack analyse` or `minimise` take it from here.
      write_packing_state(unconverged, e.state);
      throw RunError(fmt::format("{}; its state is in {}", e.what(), unconverged.string()));
    }
    const TrialReport first{TrialOutcome::Accepted, config.phi_init, {}};
    write_outputs(progress, first);
    print(progress, first);
  }
  DecompressionHooks<D> hooks;
  // The line before the checkpoint: a run killed between the two has logged the trial it
  // repeats, and the log's "resuming ... after K trials" says which lines count.
  hooks.after_step = [&](const DecompressionProgress<D>& p, const TrialReport& trial) {
    print(p, trial);
    write_outputs(p, trial);
  };
  continue_decompression(config, progress, hooks);
  const auto result = decompression_result(config, progress);
  write_final_outputs(dir, progress, final_summary(config, progress));
  fmt::print("phi_c = {:.6f} +- {:.1e}\nz_c   = {:.4f} +- {:.1e}\n", result.fit.phi_c,
             result.fit.phi_c_err, result.fit.z_c, result.fit.z_c_err);
  fmt::print("results in {}\n", dir.string());
  if (!result.converged) {
    fmt::print(stderr,
               "loosepack: run failed: the unjamming was not bracketed to the resolution {} by an "
               "unjammed trial with a valid fit ({} trials did not converge; see {})\n",
               config.resolution, result.unconverged_trials, (dir / "summary.json").string());
    return 1;
  }
  return 0;
}

}  // namespace

Command add_decompress(CLI::App& app) {
  auto args = std::make_shared<DecompressArgs>();
  auto& c = args->config;
  CLI::App* sub = app.add_subcommand("decompress", "Find the jamming point of a random packing by decompression");
  sub->add_option("--dim", c.dim, "Dimension, 2 or 3")->capture_default_str();
  sub->add_option("--n", c.n, "Number of particles")->capture_default_str()->check(particle_count());
  sub->add_option("--mu", c.mu, "Friction coefficient")->capture_default_str();
  sub->add_option("--seed", c.seed, "Random seed of the initial positions")
      ->capture_default_str()
      ->check(seed_value());
  add_size_options(sub, args->sizes);
  sub->add_option("--phi-init", c.phi_init, "Packing fraction of the over-compressed start (default 0.65 in 3D, 0.86 in 2D)");
  sub->add_option("--prep", c.prep,
                  "Preparation: frictionless (the random start relaxed without friction), "
                  "frictional (compressed with friction from phi-init - 0.15) or quench (the "
                  "random start relaxed with friction on)")
      ->capture_default_str();
  sub->add_option("--prep-relaxation", c.prep_relaxation,
                  "How --prep quench relaxes: md (damped granular MD, then balanced by the "
                  "minimiser) or minimiser")
      ->capture_default_str();
  sub->add_option("--md-time-step", c.md.time_step,
                  "Quench MD time step (default: 0.03 of the stability bound 2 / omega_max of one contact)");
  sub->add_option("--md-restitution", c.md.restitution,
                  "Quench MD normal restitution e_n in [0, 1] (0: critical damping)")
      ->capture_default_str();
  sub->add_option("--md-drag", c.md.drag, "Quench MD viscous drag rate gamma_v (sqrt(k_n / m))")
      ->capture_default_str();
  sub->add_option("--md-kinetic-tol", c.md.kinetic_tol,
                  "Quench MD ends once its kinetic energy is below this fraction of the elastic energy...")
      ->capture_default_str();
  sub->add_option("--md-residual-tol", c.md.residual_tol,
                  "...and this max force over the mean normal force")
      ->capture_default_str();
  sub->add_option("--md-max-steps", c.md.max_steps, "Quench MD step budget")->capture_default_str();
  sub->add_option("--history", c.history, "Contact history: static, reset=K or none")->capture_default_str();
  sub->add_option("--minimiser", args->minimiser,
                  "Minimiser of every relaxation: fire, cg, lbfgs, lbfgs-lean or newton (default: fire without "
                  "friction, cg in passes with it)");
  sub->add_option("--kt-ratio", c.kt_ratio, "Tangential over normal stiffness k_t / k_n")->capture_default_str();
  sub->add_option("--tol", c.minimiser.tol, "Max force relative to the mean normal force at convergence")->capture_default_str();
  sub->add_option("--max-evals", c.minimiser.max_force_evals,
                  fmt::format("Force evaluations allowed per minimisation (default {}; {} with friction)",
                              c.minimiser.max_force_evals, frictional_max_force_evals));
  sub->add_option("--stall-window", c.minimiser.stall_window,
                  fmt::format("Iterations without a new lowest residual before a minimisation "
                              "stalls (default {}; {} with friction)",
                              c.minimiser.stall_window, frictional_stall_window));
  sub->add_option("--commit-interval", c.commit_interval,
                  fmt::format("With friction: commit the springs every K evaluations of a relaxation "
                              "and go on from there (default {}; 0: only at the end of each strain step)",
                              frictional_commit_interval));
  sub->add_option("--friction-solver", c.friction_solver,
                  "With friction: passes (outer passes of the minimiser on the incremental "
                  "potential of frozen slip limits; the default except for --minimiser fire) or "
                  "coulomb (the minimiser on the Coulomb-law force; fire only)");
  sub->add_option("--max-step", c.max_step, "Largest decompression step in phi")->capture_default_str();
  sub->add_option("--prep-step", c.prep_step,
                  "Step in phi of the frictional preparation's compression")->capture_default_str();
  sub->add_option("--prep-max-evals", c.prep_max_evals,
                  "Force evaluations allowed per intermediate relaxation of the frictional "
                  "preparation (its compression rate)")->capture_default_str();
  sub->add_option("--resolution", c.resolution,
                  fmt::format("Smallest decompression step in phi (default {:g}; {:g} with friction)",
                              c.resolution, frictional_resolution));
  sub->add_option("--out", args->out, "Output folder (default runs/<dim>d-n<N>-mu<MU>-seed<S>)");
  sub->add_option("--resume", args->resume, "Continue the run in this folder from its checkpoint");
  sub->add_flag("--continue", args->continue_run,
                "With --out: continue the run in that folder if it holds one with the same "
                "settings, skip it if it has finished, start it otherwise (for task lists)");
  sub->add_option("--dump", args->dump,
                  "Also write every accepted state as a frame of this LAMMPS dump (TIMESTEP = the "
                  "step; id type x y z radius fx fy fz); a resumed run goes on with the dump its "
                  "checkpoint names");
  sub->add_flag("--moduli", c.moduli,
                "Frictionless runs: also compute the elastic constants (B, G and their affine parts) of "
                "every accepted state into moduli.csv");
  sub->add_flag("--quiet", args->quiet, "No progress on stderr");

  auto run_it = [args, sub]() -> int {
    DecompressArgs& a = *args;
    fs::path dir;
    DecompressionConfig config = a.config;
    DumpTarget dump;
    bool resuming = !a.resume.empty();
    if (a.continue_run && a.out.empty())
      throw InputError("--continue needs --out: the folder of the run to continue or start");
    if (resuming) {
      for (const char* flag : {"--dim", "--n", "--mu", "--seed", "--dist", "--diameters", "--phi-init", "--prep",
                               "--prep-relaxation",
                               "--md-time-step", "--md-restitution", "--md-drag", "--md-kinetic-tol",
                               "--md-residual-tol", "--md-max-steps", "--history",
                               "--minimiser", "--kt-ratio", "--tol", "--max-evals", "--stall-window",
                               "--resolution", "--commit-interval", "--friction-solver", "--max-step",
                               "--prep-step", "--prep-max-evals", "--moduli", "--out"})
        if (sub->count(flag) > 0)
          throw InputError(fmt::format("--resume takes the run's settings from its checkpoint; "
                                       "do not pass {}", flag));
      dir = a.resume;
      const fs::path checkpoint = dir / "checkpoint.json";
      if (!fs::exists(checkpoint))
        throw InputError(fmt::format("--resume {}: no checkpoint.json in that folder", dir.string()));
      const auto j = read_json_file(checkpoint);
      try {
        config = config_from_json(j.at("config"), checkpoint.string());
      } catch (const nlohmann::json::exception& e) {
        throw InputError(fmt::format("{}: malformed checkpoint: {}", checkpoint.string(), e.what()));
      }
      // A hand-edited or foreign checkpoint is held to the rules of a new run.
      std::string why;
      if (!config.is_valid(&why)) throw InputError(fmt::format("{}: {}", checkpoint.string(), why));
      require_decompression_resources(config);
      ensure_writable_folder(dir);
      remove_stale_temporaries(dir);
      dump = resumed_dump(a.dump, dir);
      if (!dump.file.empty()) ensure_writable_file(dump.file, "--dump");
    } else {
      apply_size_options(sub, a.sizes, config);
      GivenSettings given;
      if (sub->count("--minimiser") > 0) given.minimiser = decompression_minimiser(a.minimiser);
      else decompression_minimiser(a.minimiser);  // the default, checked all the same
      given.phi_init = sub->count("--phi-init") > 0;
      given.resolution = sub->count("--resolution") > 0;
      given.max_evals = sub->count("--max-evals") > 0;
      given.stall_window = sub->count("--stall-window") > 0;
      given.commit_interval = sub->count("--commit-interval") > 0;
      given.friction_solver = sub->count("--friction-solver") > 0;
      apply_setting_defaults(config, given);
      std::string why;
      if (!config.is_valid(&why)) throw InputError(why);
      require_decompression_resources(config);
      // A run to continue has drawn its start already.
      if (a.out.empty() || !fs::exists(fs::path(a.out) / "checkpoint.json")) check_start_diameters(config);
      if (a.out.empty()) {
        dir = fresh_folder(fs::path("runs") / fmt::format("{}d-n{}-mu{}-seed{}", config.dim, config.n,
                                                          mu_label(config.mu), config.seed));
      } else {
        dir = a.out;
        if (fs::exists(dir / "checkpoint.json")) {
          if (!a.continue_run)
            throw InputError(fmt::format("--out {} already holds a run: continue it with --resume {} "
                                         "or choose another folder", dir.string(), dir.string()));
          require_same_settings(config, dir / "checkpoint.json");
          if (fs::exists(dir / "summary.json")) return finished_run_status(dir, a.quiet);
          resuming = true;
        }
      }
      // A dump outside the run folder is checked before the folder is made, so that a bad
      // path leaves nothing behind; one inside it, once the folder exists.
      const bool dump_inside =
          !a.dump.empty() && fs::absolute(a.dump).lexically_normal().parent_path() == folder_path(dir);
      if (!resuming) {
        dump = new_dump(a.dump, dir);
        if (!dump.file.empty() && !dump_inside) ensure_writable_file(dump.file, "--dump");
      }
      ensure_writable_folder(dir);
      if (resuming) {
        remove_stale_temporaries(dir);
        dump = resumed_dump(a.dump, dir);
        if (!dump.file.empty()) ensure_writable_file(dump.file, "--dump");
      } else {
        if (dump_inside) ensure_writable_file(dump.file, "--dump");
        write_file_atomically(dir / "run.json", config_to_json(config).dump(2) + "\n");
      }
    }
    return config.dim == 2 ? run<2>(a, config, dir, resuming, dump) : run<3>(a, config, dir, resuming, dump);
  };
  return {sub, run_it};
}

}  // namespace loosepack::cli
