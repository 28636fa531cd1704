#pragma once
// One benchmark run: a method relaxing a scene, with its residual-time trace, the physics of
// the state it reached, and its distance to the Newton-polished minimum.
#include <limits>
#include <string>
#include <vector>

#include "loosepack/bench/scene.hpp"
#include "loosepack/minimise/options.hpp"

namespace loosepack::bench {

inline constexpr double nan = std::numeric_limits<double>::quiet_NaN();

struct TracePoint {
  double seconds = 0.0;
  long force_evals = 0;
  double residual = 0.0;
};

// How a method is run. newton here is the polisher protocol: FIRE 2.0 to polish_from, then
// Newton to the round-off (Options tol newton_tol, no absolute floor).
struct MethodSpec {
  std::string name;  // fire, fire2006, cg, lbfgs, newton, or a probe such as fire_dt0.5
  minimise::Method method = minimise::Method::Fire;
  minimise::Options options;
  // Frictional scenes: the method on the Coulomb-law force itself, without passes.
  bool coulomb = false;
};

// Polisher settings, shared by the newton method and the references.
inline constexpr double polish_from = 1e-6;
inline constexpr double newton_tol = 1e-14;
inline constexpr long newton_budget = 400;

struct RunResult {
  std::string scene;
  std::string group;
  int dim = 0;
  int n = 0;
  std::string method;
  int repeat = 0;
  bool applicable = true;     // false: newton on a frictional scene, not run
  minimise::Summary summary;  // for newton: the Newton stage; wall and evals include FIRE's
  double wall_seconds = 0.0;
  long force_evals = 0;
  long iterations = 0;
  std::vector<TracePoint> trace;  // residual against time and evaluations, log-spaced
  // Newton protocol only: Newton steps to a relative residual below 1e-13 (-1: never).
  long newton_steps_to_1e13 = -1;
  double start_residual = nan;  // of the Newton stage
  // Physics at the end.
  double phi = 0.0, pressure = 0.0, energy_per_particle = 0.0, z = 0.0;
  int contacts = 0, rattlers = 0;
  // Frictionless only: the run's end polished by Newton (its own minimum), and the scene's
  // reference minimum (FIRE 2.0, polished).
  double energy_error = nan;         // (E - E_own) / N
  double distance_to_own = nan;      // rms particle distance, mean translation removed
  double distance_to_reference = nan;
  double energy_to_reference = nan;  // (E_own - E_ref) / N
};

// Runs spec on scene. reference (frictionless only) is the scene's reference minimum in the
// scene's coordinates, its energy per particle reference_energy; with an empty reference the
// accuracy columns stay NaN (timing only).
RunResult run_method(const Scene& scene, const MethodSpec& spec, int repeat,
                     const std::vector<double>& reference, double reference_energy);

// FIRE 2.0 then Newton on a frictionless scene: the reference minimum (coordinates) and its
// energy per particle; throws RunError if the polish reaches neither 1e-10 of <f_n> nor
// 1e-12 k_n d.
std::vector<double> reference_minimum(const Scene& scene, double* energy_per_particle);

// The methods of the suite, with their per-scene budget.
std::vector<MethodSpec> suite_methods(long budget);
// Probes for the failure map: FIRE with too large a time step.
std::vector<MethodSpec> probe_methods(long budget);
// Probes of the frictional scenes: FIRE on the Coulomb-law force, without passes.
std::vector<MethodSpec> frictional_probe_methods(long budget);

}  // namespace loosepack::bench
