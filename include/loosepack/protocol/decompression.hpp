#pragma once
// The decompression protocol (DESIGN.md section 4): a random start compressed to phi_i and
// relaxed, then decompressed in adaptive steps, re-relaxed after each, until a step of the
// set resolution unjams it; then phi_c and z_c are extrapolated.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "loosepack/analysis/measure.hpp"
#include "loosepack/core/errors.hpp"
#include "loosepack/core/packing.hpp"
#include "loosepack/md/granular_md.hpp"
#include "loosepack/minimise/options.hpp"
#include "loosepack/protocol/jamming_point.hpp"

namespace loosepack {

// Default over-compressed start: above random close packing of the default scene
// (3D monodisperse phi_c ~ 0.64, 2D bidisperse 1:1.4 phi_c ~ 0.84).
inline double default_phi_init(int dim) { return dim == 2 ? 0.86 : 0.65; }

// Defaults of a frictional decompression. Such a packing unjams by a collapse at finite
// pressure, near which FIRE needs 1e5-1e6 evaluations per trial and often cycles; the
// collapse is bracketed to 1e-5 (far below the seed-to-seed spread of phi_c, ~1e-3 at
// N = 1024), and a trial not balanced within these budgets is retried at half the step.
inline constexpr double frictional_resolution = 1e-5;
inline constexpr long frictional_max_force_evals = 500'000;
inline constexpr long frictional_stall_window = 50'000;
// Springs committed every this many evaluations of a frictional relaxation: with the
// springs of the step's start alone, most trials that failed stalled or ran out of budget
// (3D N = 1024, mu = 0.1, seed 1: 28 failed trials and 1.9e7 evaluations without, none and
// 1.4e6 with).
inline constexpr long frictional_commit_interval = 50'000;
// The budget of the frictional preparation's relaxation at phi_init, in trial budgets.
inline constexpr long prep_final_budget_factor = 8;

struct DecompressionConfig {
  int dim = 3;
  int n = 1024;
  double mu = 0.0;
  std::uint64_t seed = 1;
  double phi_init = 0.65;
  // The diameters of the random start (core/size_distribution.hpp): default, mono,
  // bidisperse:RATIO[:FRACTION], uniform:MIN:MAX, lognormal:MEAN:SIGMA or file:PATH.
  std::string size_distribution = "default";
  minimise::Method method = minimise::Method::Fire;  // frictionless relaxations
  // Frictional relaxations (the spring model): CG in passes converges where FIRE on the
  // Coulomb law cycles near the frictional jamming point (README, "Friction").
  minimise::Method friction_method = minimise::Method::Cg;
  double kt_ratio = 1.0;
  // The preparation: frictionless (the random start at phi_init relaxed without friction),
  // frictional (a compression with friction from phi_init - prep_range in steps) or quench
  // (the random start at phi_init relaxed with friction on from its first evaluation).
  std::string prep = "frictionless";
  // How the quench relaxes: md (damped granular MD, then balanced by the minimiser) or
  // minimiser (the frictional relaxation alone).
  std::string prep_relaxation = "md";
  md::Options md;
  // The frictional compression starts prep_range below phi_init, in steps of prep_step.
  double prep_range = 0.15;
  double prep_step = 5e-3;
  long prep_max_evals = 20'000;  // per intermediate relaxation of the frictional compression
  // With friction: every commit_interval evaluations a relaxation commits its springs (a
  // strain step of zero) and goes on from there within its budget; 0: never.
  long commit_interval = 0;
  std::string history = "static";     // contact history: static, reset=K, none
  // How a frictional relaxation runs: "passes", outer passes of friction_method on the
  // incremental potential of frozen slip limits (minimise/frictional.hpp); "coulomb",
  // friction_method on the Coulomb-law force (FIRE or damped dynamics: it has no potential).
  std::string friction_solver = "passes";
  double resolution = 1e-6;       // smallest decompression step in phi
  double first_step = 1e-3;       // first decompression step
  double max_step = 5e-3;         // largest decompression step
  double step_fraction = 0.5;     // step = this x estimated distance to phi_c
  double unjammed_energy = 1e-16; // energy per particle (k_n d^2) below which it is unjammed
  double fit_pressure_max = 1e-4; // fit window of the jamming-point fits (k_n / d^(D-2))
  int max_trials = 100000;        // minimisations after the preparation, a guard only
  // The elastic constants of every accepted state (frictionless runs only): DecompressionProgress::moduli.
  bool moduli = false;
  minimise::Options minimiser;
  // Runs the spring model even at mu = 0 (where it must agree with the frictionless one);
  // for tests of that code path, not saved in checkpoints.
  bool spring_model_at_zero_mu = false;

  // True when every field is in range; otherwise names the first bad one in *why.
  bool is_valid(std::string* why) const;
};

// The settings of a decompression that were given (a flag of `loosepack decompress`, an
// argument of the Python module); the others take the defaults of the dimension and friction.
struct GivenSettings {
  std::optional<minimise::Method> minimiser;  // set: every relaxation, with and without friction
  bool phi_init = false;
  bool resolution = false;
  bool max_evals = false;
  bool stall_window = false;
  bool commit_interval = false;
  bool friction_solver = false;
};

// The minimiser of a decompression's relaxations by name (fire, cg, lbfgs, lbfgs-lean or newton); throws
// InputError naming the bad value.
minimise::Method decompression_minimiser(const std::string& name);

// Applies what was not given: phi_init for the dimension; with friction the frictional
// resolution, budgets, commit interval and friction solver (fire: coulomb, else passes).
void apply_setting_defaults(DecompressionConfig& config, const GivenSettings& given);

// Refuses (InputError), before anything is allocated or written, an N beyond the index range
// or a run that cannot fit in the memory free now.
void require_decompression_resources(const DecompressionConfig& config);

// The config of `loosepack random`: checks its values (InputError naming the bad one) and
// fills in the default phi for the dimension when phi is unset.
DecompressionConfig random_start_config(int dim, long long n, std::optional<double> phi,
                                        std::uint64_t seed, double mu, double kt_ratio);

// Steps between resets of every spring: 0 for static history (never), 1 for none (every
// step starts from zero springs), K for reset=K. The history string must be valid.
int history_reset_interval(const std::string& history);

// One accepted (jammed) state, as written to trace.csv. iterations, force_evals and seconds
// are those of the minimisation that produced the state.
struct TraceRow {
  int step = 0;
  PackingMeasures measures;
  long iterations = 0;
  long force_evals = 0;
  double seconds = 0.0;
};

// The elastic constants of one accepted state, with config.moduli
// (rigidity::minimum_elastic_constants): empty where the state does not qualify (not balanced
// to 1e-6 of the mean normal force, or its backbone not rigid).
struct StateModuli {
  std::optional<double> bulk, shear, bulk_affine, shear_affine;
  double seconds = 0.0;  // of their computation
};

// Everything a run needs to continue after a kill: the checkpoint holds exactly this.
template <int D>
struct DecompressionProgress {
  Packing<D> jammed;  // last accepted jammed state
  std::vector<TraceRow> trace;
  std::vector<StateModuli> moduli;  // with config.moduli: one per trace row, in its order
  double step_size = 0.0;     // next decompression step to try
  double step_ceiling = 0.0;  // steps stay below half of the last one that unjammed
  double phi_unjammed = 0.0;  // phi of the last trial that unjammed (0 before any)
  long trials = 0;            // minimisations after the preparation
  int unjammed_trials = 0;
  int unconverged_trials = 0;
  // The step fell below the resolution on a trial that unjammed: phi_c is bracketed.
  // (A run whose last trials did not converge ends at the resolution unbracketed.)
  bool bracketed = false;
  long force_evals = 0;       // over every minimisation, rejected ones included
  double wall_seconds = 0.0;  // over every session of the run, the moduli's time included
  bool finished = false;
};

struct DecompressionResult {
  JammingPointFit fit;
  PackingMeasures last_jammed;
  long steps = 0;
  long trials = 0;
  int unjammed_trials = 0;
  int unconverged_trials = 0;
  double phi_unjammed = 0.0;  // the bracket of the unjamming is [phi_unjammed, last_jammed.phi]
  long force_evals = 0;
  double wall_seconds = 0.0;
  // The unjamming was bracketed to the resolution by an unjammed trial and the fit is
  // defined (every accepted state converged by construction).
  bool converged = false;
  bool bracketed = false;  // the run ended on an unjammed trial below the resolution
};

// What became of one trial step.
enum class TrialOutcome { Accepted, Unjammed, Unconverged, Finished };

struct TrialReport {
  TrialOutcome outcome = TrialOutcome::Accepted;
  double phi = 0.0;  // packing fraction of the trial
  minimise::Summary summary;
};

// Hooks of a run: after_step is called after every trial with the progress so far (to
// checkpoint and report); an accepted trial is the last row of progress.trace.
template <int D>
struct DecompressionHooks {
  std::function<void(const DecompressionProgress<D>&, const TrialReport&)> after_step;
};

// Called after each step of a frictional compression with the state reached, the summary of
// the step's relaxation and the force evaluations of the preparation so far.
using CompressionCallback = std::function<void(const PackingMeasures&, const minimise::Summary&, long)>;
// Sees the quench's MD every md.check_every steps, and its summary at the end (final set).
using QuenchCallback = std::function<void(const md::Progress&, const md::Summary* final)>;

// A preparation whose state at phi_init did not balance; carries that state (springs
// committed) so that it can be inspected or relaxed further.
template <int D>
struct PreparationUnconverged : RunError {
  PreparationUnconverged(const std::string& what, Packing<D> last)
      : RunError(what), state(std::move(last)) {}
  Packing<D> state;
};

// The diameters of a run's random start: config.n of config.size_distribution, drawn from
// config.seed. Throws InputError when they do not fit the box at phi_init (or a file's count
// is not n).
std::vector<double> start_diameters(const DecompressionConfig& config);

// The random start of a run: start_diameters at phi_init, positions seeded by config.seed,
// with the run's mu and k_t (what `loosepack random` writes).
template <int D>
Packing<D> random_start(const DecompressionConfig& config);

// The relaxed random start at phi_init: the first accepted state. Throws
// PreparationUnconverged if its minimisation does not converge, RunError if the state is not
// jammed.
template <int D>
DecompressionProgress<D> prepare_decompression(const DecompressionConfig& config,
                                               const CompressionCallback& on_step = {},
                                               const QuenchCallback& on_quench = {});

// The same from a given start instead of the random one (its positions, diameters and box;
// the caller sets its mu and k_t and config's n and phi_init to match it).
template <int D>
DecompressionProgress<D> prepare_decompression(const DecompressionConfig& config, Packing<D> start,
                                               const CompressionCallback& on_step = {},
                                               const QuenchCallback& on_quench = {});

// The elastic constants of an accepted state, timed.
template <int D>
StateModuli state_moduli(const Packing<D>& state);

// Continues from progress until the step falls below the resolution.
template <int D>
void continue_decompression(const DecompressionConfig& config, DecompressionProgress<D>& progress,
                            const DecompressionHooks<D>& hooks);

template <int D>
DecompressionResult decompression_result(const DecompressionConfig& config,
                                         const DecompressionProgress<D>& progress);

}  // namespace loosepack
