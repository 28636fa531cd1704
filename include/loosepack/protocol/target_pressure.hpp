#pragma once
// Packings at a target pressure: the box is scaled isotropically, as a decompression's
// strain step (affine, springs committed), and the positions relaxed, until the relaxed
// contact pressure is P. For a frictionless packing this is the minimum of the enthalpy
// E + P V over the box with the positions relaxed: its V-derivative is P - p, and the box
// steps are Newton's on it, with the Hessian's bulk modulus as the curvature, then
// bracketed secant steps. A ladder walks down a list of pressures, each rung from the last.
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "loosepack/analysis/measure.hpp"
#include "loosepack/core/packing.hpp"
#include "loosepack/protocol/jamming_point.hpp"
#include "loosepack/protocol/relax_state.hpp"

namespace loosepack {

inline constexpr const char* compress_checkpoint_format = "loosepack-compress-checkpoint/1";

struct PressureSettings {
  double pressure_tol = 1e-3;  // |p - P| <= pressure_tol P
  double max_dphi = 5e-3;      // largest box step, in phi
  int max_box_steps = 200;     // box updates per target
  // Narrowest bracket in phi between a jammed state above the target and an unjammed one
  // below it: the packing unjams before P. 0: decompress's, 1e-6 (1e-5 with friction).
  double resolution = 0.0;
  RelaxSettings relax;         // of every relaxation
  // True when every field is in range; otherwise names the first bad one in *why.
  bool is_valid(std::string* why) const;
};

struct PressureOutcome {
  PackingMeasures measures;  // of the state reached
  double target = 0.0;
  bool converged = false;    // |p - P| <= tol P with the forces balanced
  bool unjams = false;       // it unjams before P: jammed above, unjammed below, within the resolution
  int box_steps = 0;
  long force_evals = 0;
  long iterations = 0;
  double seconds = 0.0;
  double pressure_error() const { return target > 0.0 ? (measures.pressure - target) / target : 0.0; }
};

// Relaxes p (in/out) to pressure target > 0. With friction each box step is a strain step:
// the springs of the state before it are carried and committed after it. A step whose
// relaxation unjams is dropped: the next starts from the last jammed state, and p is left
// jammed. slope_hint (may be null), dp/dphi, is the first step's slope when set and > 0
// (the next rung's of a ladder), and returns the last one.
template <int D>
PressureOutcome relax_to_pressure(Packing<D>& p, double target, const PressureSettings& settings,
                                  double* slope_hint = nullptr);

// The pressures of a ladder from its flags: a list "P1,P2,..." or a sweep
// "PMAX:PMIN:PER_DECADE" (log-spaced, PER_DECADE per decade, PMIN included). Throws
// InputError naming the bad value; the result is decreasing and positive.
std::vector<double> pressure_list(const std::string& list);
std::vector<double> pressure_sweep(const std::string& sweep);

struct LadderConfig {
  std::vector<double> pressures;
  PressureSettings settings;
  double fit_pressure_max = 1e-4;  // the jamming-point fit's window, as decompress's
  bool is_valid(std::string* why) const;
};

template <int D>
struct LadderProgress {
  Packing<D> state;  // the last rung's state (or the start)
  std::vector<PressureOutcome> rungs;
  double wall_seconds = 0.0;  // over every session of the run
};

// Runs the rungs left, down to the last or to one where the packing unjams before its
// pressure (the rungs below are not run); after_rung returns false to stop (resumable
// from the progress).
template <int D>
void run_ladder(const LadderConfig& config, LadderProgress<D>& progress,
                const std::function<bool(const LadderProgress<D>&)>& after_rung = {});

// Every rung run, or the last one run unjammed.
template <int D>
bool ladder_finished(const LadderConfig& config, const LadderProgress<D>& progress);

// The jamming point from the ladder's converged rungs (decompress's fit).
JammingPointFit ladder_fit(const LadderConfig& config, const std::vector<PressureOutcome>& rungs);

nlohmann::json ladder_config_to_json(const LadderConfig& config);
LadderConfig ladder_config_from_json(const nlohmann::json& j, const std::string& source);
nlohmann::json pressure_outcome_json(const PressureOutcome& o);
template <int D>
nlohmann::json ladder_checkpoint_json(const LadderConfig& config, const LadderProgress<D>& progress);
template <int D>
LadderProgress<D> ladder_progress_from_checkpoint(const nlohmann::json& checkpoint, const std::string& source);
// trace.csv of the rungs, decompress's columns.
std::string ladder_trace_csv(const std::vector<PressureOutcome>& rungs);

}  // namespace loosepack
