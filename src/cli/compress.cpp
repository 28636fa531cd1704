// loosepack compress: a state (or a random start) brought to a target pressure, or walked
// down a ladder of pressures with the jamming point fitted from its rungs
// (protocol/target_pressure.hpp).
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "validators.hpp"
#include "loosepack/core/errors.hpp"
#include "loosepack/core/memory_limit.hpp"
#include "loosepack/io/atomic_file.hpp"
#include "loosepack/io/packing_output.hpp"
#include "loosepack/io/state_json.hpp"
#include "loosepack/protocol/decompression.hpp"
#include "loosepack/protocol/target_pressure.hpp"
#include "resumed_run.hpp"
#include "run_folder.hpp"
#include "size_options.hpp"

namespace loosepack::cli {
namespace {

namespace fs = std::filesystem;

struct CompressArgs {
  std::string input;
  bool random = false;
  int dim = 3;
  int n = 1024;
  std::uint64_t seed = 1;
  std::optional<double> phi;
  double mu = 0.0;
  std::optional<double> pressure;
  std::string pressures;
  std::string sweep;
  std::string out;
  std::string resume;
  LadderConfig config;
  bool quiet = false;
};

nlohmann::json fit_json(const JammingPointFit& f) {
  if (!f.ok) return nullptr;
  return {{"phi_c", f.phi_c}, {"phi_c_err", f.phi_c_err}, {"z_c", f.z_c}, {"z_c_err", f.z_c_err},
          {"pressure_slope", f.pressure_slope}, {"z_slope", f.z_slope}, {"points", f.points},
          {"pressure_max", f.window_pressure_max}};
}

template <int D>
int run(const CompressArgs& a, const LadderConfig& config, const fs::path& dir, LadderProgress<D> progress) {
  require_memory(baseline_bytes + protocol_bytes(D, progress.state.size(),
                                                 progress.state.size() * max_contacts_per_particle(D),
                                                 progress.state.frictional()),
                 fmt::format("compress of {} particles", progress.state.size()),
                 "state, neighbour list, minimiser and output");
  fs::create_directories(dir / "states");
  const std::function<bool(const LadderProgress<D>&)> after = [&](const LadderProgress<D>& p) {
    const std::size_t k = p.rungs.size() - 1;
    const PressureOutcome& r = p.rungs.back();
    write_packing_state(dir / "states" / fmt::format("rung_{:03d}.json", k), p.state);
    write_packing_state(dir / "jammed.json", p.state);
    write_file_atomically(dir / "trace.csv", ladder_trace_csv(p.rungs));
    nlohmann::json checkpoint = ladder_checkpoint_json(config, p);
    checkpoint["input"] = a.input;
    write_file_atomically(dir / "checkpoint.json", checkpoint.dump() + "\n");
    if (!a.quiet)
      fmt::print(stderr, "rung {:>3}  P {:.4g}  p {:.6g} ({:+.2e})  phi {:.6f}  z {:.4f}  box steps {}  evals {}{}\n", k,
                 r.target, r.measures.pressure, r.pressure_error(), r.measures.phi, r.measures.z, r.box_steps,
                 r.force_evals, r.converged ? "" : r.unjams ? "  UNJAMS above P" : "  NOT CONVERGED");
    return true;
  };
  run_ladder(config, progress, after);
  long unconverged = 0, unjams = 0, evals = 0;
  nlohmann::json rungs = nlohmann::json::array();
  for (const auto& r : progress.rungs) {
    unconverged += r.converged || r.unjams ? 0 : 1;
    unjams += r.unjams ? 1 : 0;
    evals += r.force_evals;
    rungs.push_back(pressure_outcome_json(r));
  }
  const nlohmann::json summary = {{"config", ladder_config_to_json(config)},
                                  {"state", a.input},
                                  {"rungs", rungs},
                                  {"unconverged_rungs", unconverged},
                                  {"unjammed_rungs", unjams},
                                  {"fit", fit_json(ladder_fit(config, progress.rungs))},
                                  {"force_evals", evals},
                                  {"wall_seconds", progress.wall_seconds}};
  write_file_atomically(dir / "summary.json", summary.dump(2) + "\n");
  if (unconverged > 0) {
    fmt::print(stderr, "loosepack: run failed: {} of {} rungs did not reach their pressure (summary in {})\n",
               unconverged, progress.rungs.size(), (dir / "summary.json").string());
    return 1;
  }
  if (!a.quiet) {
    if (unjams > 0)
      fmt::print(stderr, "the packing unjams before p = {:g} (rung {}): the ladder ends there\n",
                 progress.rungs.back().target, progress.rungs.size() - 1);
    const auto& fit = summary["fit"];
    if (fit.is_null())
      fmt::print(stderr, "{} rungs; too few at p <= {:g} for the jamming point; {}\n", progress.rungs.size(),
                 config.fit_pressure_max, dir.string());
    else
      fmt::print(stderr, "phi_c = {:.6f} +- {:.2g}, z_c = {:.4f} +- {:.2g} from {} rungs; {}\n",
                 fit["phi_c"].get<double>(), fit["phi_c_err"].get<double>(), fit["z_c"].get<double>(),
                 fit["z_c_err"].get<double>(), fit["points"].get<int>(), dir.string());
  }
  return 0;
}

}  // namespace

Command add_compress(CLI::App& app) {
  auto args = std::make_shared<CompressArgs>();
  CLI::App* sub = app.add_subcommand(
      "compress", "Bring a state to a target pressure, or down a ladder of pressures to its jamming point");
  sub->add_option("state", args->input, "Input state (loosepack-state/1 JSON), or --random");
  sub->add_flag("--random", args->random, "Start from decompress's random start (--dim, --n, --seed, --phi, --mu)");
  sub->add_option("--dim", args->dim, "With --random: dimension, 2 or 3")->capture_default_str();
  sub->add_option("--n", args->n, "With --random: number of particles")->capture_default_str()->check(particle_count());
  sub->add_option("--seed", args->seed, "With --random: seed")->capture_default_str()->check(seed_value());
  sub->add_option("--phi", args->phi, "With --random: packing fraction (default decompress's phi-init)");
  sub->add_option("--mu", args->mu, "With --random: friction coefficient")->capture_default_str();
  auto* one = sub->add_option("--pressure", args->pressure, "Target pressure P (k_n / d^(D-2)), > 0");
  auto* list = sub->add_option("--pressures", args->pressures, "A ladder: decreasing pressures P1,P2,...");
  auto* sweep = sub->add_option("--pressure-sweep", args->sweep,
                                "A ladder PMAX:PMIN:PER_DECADE, log-spaced from PMAX down to PMIN");
  one->excludes(list)->excludes(sweep);
  list->excludes(sweep);
  PressureSettings& s = args->config.settings;
  sub->add_option("--pressure-tol", s.pressure_tol, "Relative tolerance on the pressure")->capture_default_str();
  sub->add_option("--max-step", s.max_dphi, "Largest box step, in phi")->capture_default_str();
  sub->add_option("--max-box-steps", s.max_box_steps, "Box steps allowed per pressure")->capture_default_str();
  sub->add_option("--resolution", s.resolution,
                  "A rung ends unjammed once a jammed and an unjammed state bracket P this close in phi "
                  "(0: 1e-6, 1e-5 with friction)")
      ->capture_default_str();
  sub->add_option("--fit-pressure-max", args->config.fit_pressure_max,
                  "The jamming-point fit uses the rungs with p <= this")->capture_default_str();
  sub->add_option("--minimiser", s.relax.minimiser,
                  "fire, cg, lbfgs (NLopt), lbfgs-lean, newton or damped (also fire2006); default fire, "
                  "cg (in passes) with friction");
  sub->add_option("--friction-solver", s.relax.friction_solver, "With friction: auto, coulomb or passes")
      ->capture_default_str();
  sub->add_option("--tol", s.relax.options.tol, "Max force relative to the mean normal force")->capture_default_str();
  sub->add_option("--max-evals", s.relax.options.max_force_evals, "Force evaluations allowed per relaxation")
      ->capture_default_str();
  sub->add_option("--out", args->out, "Output folder (required unless --resume)");
  sub->add_option("--resume", args->resume, "Continue the run in this folder from its checkpoint");
  sub->add_flag("--quiet", args->quiet, "No progress on stderr");
  auto run_it = [args, sub]() -> int {
    CompressArgs& a = *args;
    if (!a.resume.empty()) {
      const ResumedRun r = open_resumed_run(
          *sub, a.resume, {"state", "--random", "--pressure", "--pressures", "--pressure-sweep", "--pressure-tol",
                           "--max-step", "--max-box-steps", "--resolution", "--fit-pressure-max", "--minimiser", "--friction-solver",
                           "--tol", "--max-evals", "--out"});
      const std::string source = r.checkpoint_file.string();
      const LadderConfig config = ladder_config_from_json(r.checkpoint.value("config", nlohmann::json()), source);
      a.input = r.input;
      const auto go_on = [&]<int D>(LadderProgress<D> progress) {
        if (ladder_finished(config, progress) && fs::exists(r.dir / "summary.json")) return 0;
        return run<D>(a, config, r.dir, std::move(progress));
      };
      return r.dim == 2 ? go_on(ladder_progress_from_checkpoint<2>(r.checkpoint, source))
                        : go_on(ladder_progress_from_checkpoint<3>(r.checkpoint, source));
    }
    if (a.random == !a.input.empty()) throw InputError("compress needs a STATE or --random (one of them)");
    if (!a.random)
      for (const char* flag : {"--dim", "--n", "--seed", "--phi", "--mu"})
        if (sub->count(flag) > 0)
          throw InputError(fmt::format("{} sets the random start: it goes with --random, not with a STATE", flag));
    if (a.pressure) {
      if (!(*a.pressure > 0.0 && std::isfinite(*a.pressure)))
        throw InputError(fmt::format("--pressure must be a finite number > 0, got {}", *a.pressure));
      a.config.pressures = {*a.pressure};
    } else if (!a.pressures.empty()) {
      a.config.pressures = pressure_list(a.pressures);
    } else if (!a.sweep.empty()) {
      a.config.pressures = pressure_sweep(a.sweep);
    } else {
      throw InputError("compress needs --pressure, --pressures or --pressure-sweep");
    }
    if (a.out.empty()) throw InputError("compress needs --out DIR, the folder of its outputs");
    std::string why;
    if (!a.config.is_valid(&why)) throw InputError(why);
    const fs::path dir = a.out;
    if (fs::exists(dir / "checkpoint.json"))
      throw InputError(fmt::format("--out {} already holds a run: continue it with --resume {} or choose another folder",
                                   dir.string(), dir.string()));
    nlohmann::json state;
    int dim = a.dim;
    if (a.random) {
      DecompressionConfig c = random_start_config(a.dim, a.n, a.phi, a.seed, a.mu, 1.0);
      check_start_diameters(c);
      a.input = fmt::format("random: dim {}, n {}, seed {}, phi {}, mu {}", c.dim, c.n, c.seed, c.phi_init, c.mu);
      state = dim == 2 ? packing_state_json(random_start<2>(c)) : packing_state_json(random_start<3>(c));
    } else {
      state = read_json_file(a.input);
      dim = read_state_dimension(state, a.input);
    }
    const auto begin = [&]<int D>(LadderProgress<D> progress) {
      progress.state = state_from_json<D>(state, a.input);
      if (sub->count("--minimiser") == 0)
        a.config.settings.relax.minimiser = default_minimiser(progress.state.frictional());
      ensure_writable_folder(dir);
      const nlohmann::json run_file = {{"config", ladder_config_to_json(a.config)}, {"state", a.input}};
      write_file_atomically(dir / "run.json", run_file.dump(2) + "\n");
      return run<D>(a, a.config, dir, std::move(progress));
    };
    return dim == 2 ? begin(LadderProgress<2>{}) : begin(LadderProgress<3>{});
  };
  return {sub, run_it};
}

}  // namespace loosepack::cli
