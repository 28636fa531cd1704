#include "loosepack/protocol/decompression.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include <fmt/format.h>

#include "loosepack/core/errors.hpp"
#include "loosepack/core/memory_limit.hpp"
#include "loosepack/core/size_distribution.hpp"
#include "loosepack/energy/system.hpp"
#include "loosepack/minimise/frictional.hpp"
#include "loosepack/minimise/minimise.hpp"
#include "loosepack/rigidity/analyse.hpp"

namespace loosepack {

bool DecompressionConfig::is_valid(std::string* why) const {
  const auto fail = [why](std::string message) {
    if (why) *why = std::move(message);
    return false;
  };
  if (dim != 2 && dim != 3) return fail(fmt::format("dim must be 2 or 3, got {}", dim));
  if (n < 2) return fail(fmt::format("n must be at least 2, got {}", n));
  if (!(std::isfinite(mu) && mu >= 0.0)) return fail(fmt::format("mu must be >= 0, got {}", mu));
  if (!(phi_init > 0.0 && phi_init < 1.0))
    return fail(fmt::format("phi-init must lie in (0, 1), got {}", phi_init));
  if (!(std::isfinite(kt_ratio) && kt_ratio >= 0.0))
    return fail(fmt::format("kt-ratio must be >= 0, got {}", kt_ratio));
  try {
    parse_size_distribution(size_distribution);
  } catch (const InputError& e) {
    return fail(e.what());
  }
  if (prep != "frictionless" && prep != "frictional" && prep != "quench")
    return fail(fmt::format("prep must be frictionless, frictional or quench, got '{}'", prep));
  if (prep_relaxation != "md" && prep_relaxation != "minimiser")
    return fail(fmt::format("prep relaxation must be md or minimiser, got '{}'", prep_relaxation));
  if (prep == "quench" && prep_relaxation == "md") {
    if (!md.is_valid(why)) return false;
    // k_n = 1: the units of every scene.
    if (const std::string error = md::time_step_error(md, dim, 1.0, kt_ratio, mu > 0.0); !error.empty())
      return fail(error);
  }
  if (friction_solver != "coulomb" && friction_solver != "passes")
    return fail(fmt::format("friction solver must be coulomb or passes, got '{}'", friction_solver));
  if (mu > 0.0 && friction_solver == "coulomb" && friction_method != minimise::Method::Fire &&
      friction_method != minimise::Method::Damped && friction_method != minimise::Method::Fire2006)
    return fail(fmt::format("minimiser {} needs an energy: with friction it runs on the incremental "
                            "potential, friction solver passes",
                            minimise::to_string(friction_method)));
  if (history != "static" && history != "none" && history.rfind("reset=", 0) != 0)
    return fail(fmt::format("history must be static, reset=K or none, got '{}'", history));
  if (history.rfind("reset=", 0) == 0) {
    const std::string k = history.substr(6);
    const bool digits = !k.empty() && k.size() < 10 &&
                        std::all_of(k.begin(), k.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
    if (!digits || std::stol(k) < 1)
      return fail(fmt::format("history reset=K needs an integer K >= 1, got '{}'", history));
  }
  if (!(resolution > 0.0 && resolution < 0.1))
    return fail(fmt::format("resolution must lie in (0, 0.1), got {}", resolution));
  if (!(first_step >= resolution && first_step < phi_init))
    return fail(fmt::format("first step must lie in [resolution, phi-init), got {}", first_step));
  if (!(max_step >= first_step && max_step < phi_init))
    return fail(fmt::format("max step must lie in [first step, phi-init), got {}", max_step));
  if (!(prep_range > 0.0 && prep_range < phi_init))
    return fail(fmt::format("prep range must lie in (0, phi-init), got {}", prep_range));
  if (!(prep_step >= resolution && prep_step <= prep_range))
    return fail(fmt::format("prep step must lie in [resolution, prep range], got {}", prep_step));
  if (prep_max_evals < 1)
    return fail(fmt::format("prep max evals must be >= 1, got {}", prep_max_evals));
  if (commit_interval < 0)
    return fail(fmt::format("commit interval must be >= 0, got {}", commit_interval));
  if (!(step_fraction > 0.0 && step_fraction <= 1.0))
    return fail(fmt::format("step fraction must lie in (0, 1], got {}", step_fraction));
  if (!(unjammed_energy > 0.0 && std::isfinite(unjammed_energy)))
    return fail(fmt::format("unjammed energy must be > 0, got {}", unjammed_energy));
  if (!(fit_pressure_max > 0.0 && std::isfinite(fit_pressure_max)))
    return fail(fmt::format("fit pressure window must be > 0, got {}", fit_pressure_max));
  if (max_trials < 1) return fail(fmt::format("max trials must be >= 1, got {}", max_trials));
  if (moduli && (mu > 0.0 || spring_model_at_zero_mu))
    return fail(fmt::format("--moduli needs a frictionless run (mu = 0): the elastic constants are "
                            "computed without friction only; got mu = {}", mu));
  return minimiser.is_valid(why);
}

int history_reset_interval(const std::string& history) {
  if (history == "none") return 1;
  if (history.rfind("reset=", 0) == 0) return std::stoi(history.substr(6));
  return 0;
}

namespace {

template <int D>
struct Relaxation {
  Packing<D> packing;
  minimise::Summary summary;
  PackingMeasures measures;
  bool unjammed = false;
  double seconds = 0.0;
};

// A minimisation that stopped making progress (rather than running out of budget).
bool stalled(const minimise::Summary& s) {
  return s.termination == minimise::Termination::Stalled ||
         s.termination == minimise::Termination::LineSearchFailed;
}

// Relaxes p at fixed box with the tangential model T, within budget evaluations. The run
// stops early once the energy falls below the unjamming threshold: the minimum it would
// reach lies lower still. With a spring model the springs of the relaxed state are committed
// into the result. With damped_on_stall, a minimisation that stalls (or whose line search
// fails) is continued by damped dynamics from where it stopped, within the same budget and
// strain step.
template <int D, class T>
Relaxation<D> relax_once(Packing<D> p, const DecompressionConfig& config, long budget,
                         bool damped_on_stall) {
  const auto start = std::chrono::steady_clock::now();
  const double threshold = config.unjammed_energy * p.size();
  const minimise::Callback stop_when_unjammed = [threshold](const minimise::Progress& progress) {
    return progress.energy >= threshold;
  };
  minimise::Options options = config.minimiser;
  options.max_force_evals = budget;
  // One minimisation of the packing's system; with friction_solver "passes" a frictional
  // packing is relaxed in the outer passes of minimise/frictional.hpp instead, which leave
  // its springs committed.
  const bool passes = T::has_springs && config.friction_solver == "passes";
  std::optional<System<D, T>> system;
  Eigen::VectorXd x;
  const auto run = [&](minimise::Method method, const minimise::Options& o) {
    if constexpr (T::has_springs)
      if (passes) return minimise::relax_frictional(method, p, o, stop_when_unjammed);
    if (!system) {
      system.emplace(p);
      x = System<D, T>::coordinates_of(p);
    }
    return minimise::minimise(method, *system, x, o, stop_when_unjammed);
  };
  const minimise::Method method = T::has_springs ? config.friction_method : config.method;
  Relaxation<D> r;
  r.summary = run(method, options);
  const long budget_left = budget - r.summary.force_evals;
  if (damped_on_stall && method != minimise::Method::Damped && budget_left > 0 &&
      stalled(r.summary)) {
    minimise::Options rest = options;
    rest.max_force_evals = budget_left;
    const minimise::Summary first = r.summary;
    r.summary = run(minimise::Method::Damped, rest);
    r.summary.stalled_method = first.method;
    r.summary.stalled_evals = first.force_evals;
    r.summary.force_evals += first.force_evals;
    r.summary.iterations += first.iterations;
    r.summary.outer_passes += first.outer_passes;
    r.summary.coulomb_evals += first.coulomb_evals;
    r.summary.wall_seconds += first.wall_seconds;
  }
  if (passes) {
    System<D, T> committed(p);
    r.measures = measure(committed, System<D, T>::coordinates_of(p), packing_fraction(p));
  } else {
    r.measures = measure(*system, x, packing_fraction(p));
    system->store_state(x, p);
  }
  r.unjammed = r.summary.termination == minimise::Termination::StoppedByCallback ||
               r.measures.energy_per_particle < config.unjammed_energy ||
               r.measures.rattlers == p.size();
  r.packing = std::move(p);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

// What a relaxation with springs does where a minimisation stops short of balance.
struct Remedies {
  bool damped_on_stall = false;  // continue a stalled minimisation by damped dynamics
  bool commit_on_stall = false;  // then commit the springs and relax again
};

// relax_once within the budget of config, in rounds. With springs, a round ends after
// commit_interval evaluations (if set) or, with commit_on_stall, where it stalls; its
// springs are committed and the next round starts from its state, within what is left of
// the budget. (Against springs committed at the start of a strain step, a sliding contact
// has no stiffness along its slip and a contact formed within the step none at all;
// committing gives both theirs. Without it a chain of particles held by sticking springs
// and driven by one sliding contact can turn without end: 2D N = 1024, mu = 0.001, seed 1,
// residual 1.2e-5 over 4e6 evaluations.)
template <int D, class T>
Relaxation<D> relax_with(Packing<D> p, const DecompressionConfig& config, Remedies remedies) {
  const long budget = config.minimiser.max_force_evals;
  const long interval = T::has_springs ? config.commit_interval : 0;
  const bool commit_on_stall = T::has_springs && remedies.commit_on_stall;
  const auto round_budget = [&](long evals) {
    return interval > 0 ? std::min(interval, budget - evals) : budget - evals;
  };
  Relaxation<D> r = relax_once<D, T>(std::move(p), config, round_budget(0), remedies.damped_on_stall);
  long evals = r.summary.force_evals, iterations = r.summary.iterations, commits = 0;
  double seconds = r.seconds, minimiser_seconds = r.summary.wall_seconds;
  const auto round_cut_short = [&] {
    return (interval > 0 && r.summary.termination == minimise::Termination::BudgetExhausted) ||
           (commit_on_stall && !r.unjammed && stalled(r.summary));
  };
  while (evals < budget && round_cut_short()) {
    r = relax_once<D, T>(std::move(r.packing), config, round_budget(evals), remedies.damped_on_stall);
    ++commits;
    evals += r.summary.force_evals;
    iterations += r.summary.iterations;
    seconds += r.seconds;
    minimiser_seconds += r.summary.wall_seconds;
  }
  r.summary.force_evals = evals;
  r.summary.iterations = iterations;
  r.summary.wall_seconds = minimiser_seconds;
  r.summary.spring_commits = commits;
  r.seconds = seconds;
  return r;
}

// The spring model wherever friction is on (or forced, to test its code path at mu = 0).
template <int D>
Relaxation<D> relax(Packing<D> p, const DecompressionConfig& config, bool friction_on,
                    Remedies remedies = {}) {
  if (friction_on && (config.mu > 0.0 || config.spring_model_at_zero_mu))
    return relax_with<D, SpringTangential>(std::move(p), config, remedies);
  return relax_with<D, NoTangential>(std::move(p), config, remedies);
}

template <int D>
TraceRow row_of(int step, const Relaxation<D>& r) {
  return {step, r.measures, r.summary.iterations, r.summary.force_evals, r.seconds};
}

// Next step: a fraction of the distance to phi_c estimated from the last two states.
double next_step(const DecompressionConfig& config, const std::vector<TraceRow>& trace,
                 double current, double ceiling) {
  double proposal = current;
  if (trace.size() >= 2) {
    const auto& a = trace[trace.size() - 2].measures;
    const auto& b = trace.back().measures;
    const double slope = (a.pressure - b.pressure) / (a.phi - b.phi);
    if (slope > 0.0) proposal = config.step_fraction * b.pressure / slope;
  }
  // (std::clamp needs lo <= hi.)
  const double highest = std::max(config.resolution, std::min(config.max_step, ceiling));
  return std::clamp(proposal, config.resolution, highest);
}

}  // namespace

namespace {

// The frictional preparation: friction on during a compression in steps of prep_step from
// a relaxed random start prep_range below phi_init, each step relaxed and its springs
// committed. The intermediate relaxations get at most prep_max_evals evaluations each: a
// compression at a finite rate, since near the frictional jamming point FIRE needs
// 1e5-1e6 evaluations per step to balance to 1e-9 and those states are a path, not a
// result. The state at phi_init is relaxed to the full tolerance, with
// prep_final_budget_factor times a trial's budget: it is relaxed once per run, and at small
// mu it needs more than a trial's budget (3D N = 1024, mu = 0.01, seed 1: 1.12e6
// evaluations; 3D N = 64, mu = 0.01: 3e4 to 1.9e6 over three seeds).
template <int D>
Relaxation<D> compress_with_friction(const DecompressionConfig& config, Packing<D> start,
                                     long& force_evals, double& seconds,
                                     const CompressionCallback& on_step) {
  const double phi_start = config.phi_init - config.prep_range;
  scale_to_packing_fraction(start, phi_start);
  Relaxation<D> r = relax(std::move(start), config, false);
  force_evals += r.summary.force_evals;
  seconds += r.seconds;
  DecompressionConfig intermediate = config;
  intermediate.minimiser.max_force_evals = config.prep_max_evals;
  intermediate.minimiser.stall_window = std::min(config.minimiser.stall_window, config.prep_max_evals);
  DecompressionConfig final_relaxation = config;
  final_relaxation.minimiser.max_force_evals = prep_final_budget_factor * config.minimiser.max_force_evals;
  for (bool last = false; !last;) {
    Packing<D> trial = r.packing;
    double phi = packing_fraction(trial) + config.prep_step;
    // The last step lands on phi_init exactly, however the steps rounded.
    last = phi > config.phi_init - 0.5 * config.prep_step;
    if (last) phi = config.phi_init;
    scale_to_packing_fraction(trial, phi);
    // Only the last relaxation must converge. Where FIRE stalls there (2D mu = 0.01 and 3D
    // mu = 0.001, seed 1) damped dynamics takes over, and where that stalls too the springs
    // are committed and the state relaxed again. The decompression's trials stay FIRE-only,
    // so that runs already made with them stay comparable.
    const Remedies remedies{last, last};
    r = relax(std::move(trial), last ? final_relaxation : intermediate, true, remedies);
    force_evals += r.summary.force_evals;
    seconds += r.seconds;
    if (r.summary.termination == minimise::Termination::Diverged)
      throw RunError(fmt::format("the frictional compression diverged at phi = {}: {}",
                                 r.measures.phi, r.summary.brief_report()));
    if (on_step) on_step(r.measures, r.summary, force_evals);
  }
  return r;
}

// The quench: the random start at phi_init relaxed with friction on from its first
// evaluation, every contact carrying a spring from its first touch. With prep_relaxation md
// damped granular MD relaxes it first (a dynamical event, as in the published protocol) and
// the minimiser then balances what MD left, springs included, to the stopping rule.
template <int D>
Relaxation<D> quench(const DecompressionConfig& config, Packing<D> start, long& force_evals,
                     double& seconds, const QuenchCallback& on_quench) {
  if (config.prep_relaxation == "md") {
    const md::Callback md_progress = [&](const md::Progress& p) {
      if (on_quench) on_quench(p, nullptr);
      return true;
    };
    const md::Summary s = md::run(start, config.md, md_progress);
    seconds += s.wall_seconds;
    if (on_quench) on_quench(s.last, &s);
  }
  DecompressionConfig final_relaxation = config;
  final_relaxation.minimiser.max_force_evals = prep_final_budget_factor * config.minimiser.max_force_evals;
  Relaxation<D> r = relax(std::move(start), final_relaxation, true, Remedies{true, true});
  force_evals += r.summary.force_evals;
  seconds += r.seconds;
  return r;
}

}  // namespace

std::vector<double> start_diameters(const DecompressionConfig& config) {
  const SizeDistribution dist = parse_size_distribution(config.size_distribution);
  auto diameters = draw_diameters(dist, config.dim, config.n, config.seed);
  require_diameters_fit(diameters, config.dim, config.phi_init,
                        dist.kind == SizeDistribution::Kind::File
                            ? fmt::format("--diameters {}", dist.path.string())
                            : fmt::format("--dist {}", config.size_distribution));
  return diameters;
}

template <int D>
Packing<D> random_start(const DecompressionConfig& config) {
  auto start = random_packing<D>(start_diameters(config), config.phi_init, config.seed);
  start.mu = config.mu;
  start.kt = config.kt_ratio * start.kn;
  return start;
}

minimise::Method decompression_minimiser(const std::string& name) {
  using minimise::Method;
  const auto method = minimise::parse_method(name);
  // The protocol's relaxers; other methods (benchmark variants) are not.
  if (!method || (*method != Method::Fire && *method != Method::Cg && *method != Method::Lbfgs &&
                  *method != Method::LbfgsLean && *method != Method::Newton))
    throw InputError(fmt::format("--minimiser must be fire, cg, lbfgs, lbfgs-lean or newton, got '{}'", name));
  return *method;
}

void apply_setting_defaults(DecompressionConfig& config, const GivenSettings& given) {
  using minimise::Method;
  // Without a minimiser: FIRE on frictionless relaxations, CG in passes on frictional ones.
  if (given.minimiser) config.method = config.friction_method = *given.minimiser;
  if (!given.phi_init) config.phi_init = default_phi_init(config.dim);
  if (config.mu > 0.0) {
    if (!given.resolution) config.resolution = frictional_resolution;
    if (!given.max_evals) config.minimiser.max_force_evals = frictional_max_force_evals;
    if (!given.stall_window) config.minimiser.stall_window = frictional_stall_window;
    if (!given.commit_interval) config.commit_interval = frictional_commit_interval;
    if (!given.friction_solver)
      config.friction_solver = config.friction_method == Method::Fire ? "coulomb" : "passes";
    else if (config.friction_solver == "coulomb" && !given.minimiser)
      config.friction_method = Method::Fire;
  }
}

void require_decompression_resources(const DecompressionConfig& c) {
  const bool frictional = c.mu > 0.0;
  const double need = decompression_bytes(c.dim, c.n, frictional);
  require_memory(need,
                 fmt::format("decompress --dim {} --n {}{}", c.dim, c.n, frictional ? " with friction" : ""),
                 fmt::format("{} per particle, at most {} contacts per particle",
                             format_bytes(need / c.n), max_contacts_per_particle(c.dim)));
  if (c.n > max_particles)
    throw InputError(fmt::format("n must be at most {} (int indices of the neighbour list), got {}",
                                 max_particles, c.n));
}

DecompressionConfig random_start_config(int dim, long long n, std::optional<double> phi,
                                        std::uint64_t seed, double mu, double kt_ratio) {
  if (dim != 2 && dim != 3) throw InputError(fmt::format("--dim must be 2 or 3, got {}", dim));
  if (n < 2) throw InputError(fmt::format("--n must be at least 2, got {}", n));
  if (!phi) phi = default_phi_init(dim);
  if (!(*phi > 0.0 && *phi < 1.0)) throw InputError(fmt::format("--phi must lie in (0, 1), got {}", *phi));
  if (n > max_particles) throw InputError(fmt::format("--n must be at most {}, got {}", max_particles, n));
  if (!(std::isfinite(mu) && mu >= 0.0)) throw InputError(fmt::format("--mu must be >= 0, got {}", mu));
  if (!(std::isfinite(kt_ratio) && kt_ratio >= 0.0))
    throw InputError(fmt::format("--kt-ratio must be >= 0, got {}", kt_ratio));
  DecompressionConfig c;
  c.dim = dim;
  c.n = static_cast<int>(n);
  c.phi_init = *phi;
  c.seed = seed;
  c.mu = mu;
  c.kt_ratio = kt_ratio;
  return c;
}

template <int D>
StateModuli state_moduli(const Packing<D>& state) {
  const auto start = std::chrono::steady_clock::now();
  // Of the state as a checkpoint holds it, positions wrapped into the box: the contact vectors
  // of unwrapped positions differ in their last bits, and a resumed run's moduli would too.
  Packing<D> wrapped = state;
  for (auto& x : wrapped.positions) x = wrapped.box.wrap(x);
  StateModuli m;
  if (const auto e = rigidity::minimum_elastic_constants(wrapped)) {
    m.bulk = e->bulk();
    m.shear = e->shear();
    m.bulk_affine = e->bulk_affine();
    m.shear_affine = e->shear_affine();
  }
  m.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return m;
}

namespace {

// With config.moduli, the elastic constants of the state just accepted (the last trace row).
template <int D>
void add_state_moduli(const DecompressionConfig& config, DecompressionProgress<D>& progress) {
  if (!config.moduli) return;
  progress.moduli.push_back(state_moduli(progress.jammed));
  progress.wall_seconds += progress.moduli.back().seconds;
}

}  // namespace

template <int D>
DecompressionProgress<D> prepare_decompression(const DecompressionConfig& config,
                                               const CompressionCallback& on_step,
                                               const QuenchCallback& on_quench) {
  return prepare_decompression<D>(config, random_start<D>(config), on_step, on_quench);
}

template <int D>
DecompressionProgress<D> prepare_decompression(const DecompressionConfig& config, Packing<D> start,
                                               const CompressionCallback& on_step,
                                               const QuenchCallback& on_quench) {
  long force_evals = 0;
  double seconds = 0.0;
  // Friction is switched on after a frictionless preparation: that state balances with
  // every spring at zero, so it needs no further relaxation.
  Relaxation<D> r = config.prep == "frictional"
                        ? compress_with_friction(config, std::move(start), force_evals, seconds, on_step)
                    : config.prep == "quench"
                        ? quench(config, std::move(start), force_evals, seconds, on_quench)
                        : relax(std::move(start), config, false);
  if (config.prep == "frictionless") {
    force_evals = r.summary.force_evals;
    seconds = r.seconds;
  }
  if (r.unjammed)
    throw RunError(fmt::format("the packing at phi-init = {} is not jammed (energy per particle "
                               "{:.3g}); start from a larger --phi-init",
                               config.phi_init, r.measures.energy_per_particle));
  if (!r.summary.converged())
    throw PreparationUnconverged<D>(fmt::format("the preparation at phi = {} did not converge: {}",
                                                config.phi_init, r.summary.brief_report()),
                                    std::move(r.packing));
  DecompressionProgress<D> progress;
  progress.trace.push_back(row_of(0, r));
  progress.force_evals = force_evals;
  progress.wall_seconds = seconds;
  progress.step_size = config.first_step;
  progress.step_ceiling = config.max_step;
  progress.jammed = std::move(r.packing);
  add_state_moduli(config, progress);
  return progress;
}

template <int D>
void continue_decompression(const DecompressionConfig& config, DecompressionProgress<D>& progress,
                            const DecompressionHooks<D>& hooks) {
  const auto report = [&](TrialOutcome outcome, double phi, const minimise::Summary& summary) {
    if (hooks.after_step) hooks.after_step(progress, TrialReport{outcome, phi, summary});
  };
  while (!progress.finished) {
    if (progress.step_size < config.resolution || progress.trials >= config.max_trials) {
      progress.finished = true;
      report(TrialOutcome::Finished, progress.trace.back().measures.phi, {});
      break;
    }
    Packing<D> trial = progress.jammed;
    // The affine step is normal at every contact and leaves the springs as they are.
    scale_to_packing_fraction(trial, packing_fraction(trial) - progress.step_size);
    const int reset = history_reset_interval(config.history);
    if (reset > 0 && static_cast<int>(progress.trace.size()) % reset == 0) trial.springs.clear();
    const double phi_trial = packing_fraction(trial);
    auto r = relax(std::move(trial), config, true);
    ++progress.trials;
    progress.force_evals += r.summary.force_evals;
    progress.wall_seconds += r.seconds;
    if (r.unjammed || !r.summary.converged()) {
      // Keep the last jammed state; try half the step from there. Only an unjamming caps
      // later steps: a relaxation that stalled says nothing about the distance to phi_c
      // (frictional ones stall at any pressure).
      (r.unjammed ? progress.unjammed_trials : progress.unconverged_trials) += 1;
      progress.step_size *= 0.5;
      if (r.unjammed) {
        progress.step_ceiling = progress.step_size;
        progress.phi_unjammed = phi_trial;
      }
      progress.bracketed = r.unjammed && progress.step_size < config.resolution;
      report(r.unjammed ? TrialOutcome::Unjammed : TrialOutcome::Unconverged, phi_trial, r.summary);
      continue;
    }
    progress.trace.push_back(row_of(static_cast<int>(progress.trace.size()), r));
    progress.jammed = std::move(r.packing);
    add_state_moduli(config, progress);
    // (Checkpoints of earlier versions lowered the ceiling on stalls too.)
    if (progress.unjammed_trials == 0) progress.step_ceiling = config.max_step;
    // A step grows at most twofold over the one just accepted. Near a frictional collapse
    // the step that stalled from one state stalls from the next as well, and jumping back
    // to the step proposed from the pressure cost four failed trials per accepted step (2D
    // N = 256, mu = 1); a bound on the halved step itself instead would let trials that
    // fail at random (frictional ones, at any pressure) walk the step down to the resolution.
    const auto& trace = progress.trace;
    const double accepted = trace[trace.size() - 2].measures.phi - trace.back().measures.phi;
    const double ceiling = std::min(progress.step_ceiling, 2.0 * accepted);
    progress.step_size = next_step(config, progress.trace, progress.step_size, ceiling);
    report(TrialOutcome::Accepted, phi_trial, r.summary);
  }
}

template <int D>
DecompressionResult decompression_result(const DecompressionConfig& config,
                                         const DecompressionProgress<D>& progress) {
  DecompressionResult result;
  std::vector<JammedSample> samples;
  for (const auto& row : progress.trace)
    samples.push_back({row.measures.phi, row.measures.pressure, row.measures.z});
  result.fit = fit_jamming_point(samples, config.fit_pressure_max);
  result.last_jammed = progress.trace.back().measures;
  result.steps = static_cast<long>(progress.trace.size()) - 1;
  result.force_evals = progress.force_evals;
  result.wall_seconds = progress.wall_seconds;
  result.trials = progress.trials;
  result.unjammed_trials = progress.unjammed_trials;
  result.unconverged_trials = progress.unconverged_trials;
  result.phi_unjammed = progress.phi_unjammed;
  result.bracketed = progress.bracketed;
  result.converged = progress.finished && progress.bracketed && result.fit.ok;
  return result;
}

#define LOOSEPACK_INSTANTIATE(D)                                                              \
  template Packing<D> random_start<D>(const DecompressionConfig&);                             \
  template StateModuli state_moduli<D>(const Packing<D>&);                                     \
  template DecompressionProgress<D> prepare_decompression<D>(                                  \
      const DecompressionConfig&, const CompressionCallback&, const QuenchCallback&);            \
  template DecompressionProgress<D> prepare_decompression<D>(                                  \
      const DecompressionConfig&, Packing<D>, const CompressionCallback&, const QuenchCallback&); \
  template void continue_decompression<D>(const DecompressionConfig&, DecompressionProgress<D>&, \
                                          const DecompressionHooks<D>&);                      \
  template DecompressionResult decompression_result<D>(const DecompressionConfig&,            \
                                                       const DecompressionProgress<D>&);
LOOSEPACK_INSTANTIATE(2)
LOOSEPACK_INSTANTIATE(3)

}  // namespace loosepack
