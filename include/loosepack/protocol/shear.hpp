#pragma once
// Athermal quasistatic shear (AQS): simple shear x -> x + dgamma y of the positions and
// the Lees-Edwards box in steps, each affine and then relaxed at the new box, from a state
// relaxed at its own box (step 0). A step is a plastic event when the shear stress falls.
// Frictional states carry their springs from step to step, as a decompression does.
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "loosepack/analysis/measure.hpp"
#include "loosepack/analysis/stress.hpp"
#include "loosepack/core/packing.hpp"
#include "loosepack/protocol/relax_state.hpp"

namespace loosepack {

inline constexpr const char* shear_checkpoint_format = "loosepack-shear-checkpoint/1";

struct ShearConfig {
  double strain_step = 1e-3;
  double max_strain = 0.1;
  // A step is a plastic event when sigma_xy falls by more than event_drop times the
  // pressure (the elastic branches rise, so any fall above round-off is one).
  double event_drop = 1e-6;
  RelaxSettings relax;

  // Steps to max_strain: the last one shorter when dgamma does not divide it.
  long steps() const;
  // The strain after step k (0 for step 0).
  double strain_after(long step) const;
  // True when every field is in range; otherwise names the first bad one in *why.
  bool is_valid(std::string* why) const;
};

struct ShearRow {
  long step = 0;
  double strain = 0.0;        // total applied strain gamma
  double shear_stress = 0.0;  // sigma_xy of the contact stress (tension positive)
  double normal_stress_difference = 0.0;  // sigma_xx - sigma_yy
  PackingMeasures measures;
  bool converged = false;
  bool event = false;         // the shear stress fell in this step
  double stress_drop = 0.0;   // sigma_xy before minus after, when it fell
  long force_evals = 0;
  double seconds = 0.0;
};

template <int D>
struct ShearProgress {
  Packing<D> state;  // the last relaxed state
  std::vector<ShearRow> trace;
  long force_evals = 0;
  double wall_seconds = 0.0;  // over every session of the run
  bool finished = false;
};

// Simple shear of the box and the positions by dgamma: the box shear grows by dgamma and
// is brought back into [-1/2, 1/2] by whole lattice vectors (the same lattice), the
// positions are carried affinely and wrapped. A frictional state commits the affine move
// as a strain step: every spring takes up its contact's affine displacement (across the
// sheared faces too), projected onto the Coulomb cone, before the relaxation.
template <int D>
void apply_simple_shear(Packing<D>& p, double dgamma);

// The contact stress of a state at its positions, with its committed springs.
template <int D>
Stress<D> state_stress(const Packing<D>& p);

// Runs the steps left in progress (step 0 first if the trace is empty). after_step is
// called after each step with the progress so far and returns false to stop (the run is
// then left unfinished, to be resumed from that progress). Throws InputError for a bad
// config.
template <int D>
void run_shear(const ShearConfig& config, ShearProgress<D>& progress,
               const std::function<bool(const ShearProgress<D>&)>& after_step = {});

nlohmann::json shear_config_to_json(const ShearConfig& config);
ShearConfig shear_config_from_json(const nlohmann::json& j, const std::string& source);

template <int D>
nlohmann::json shear_checkpoint_json(const ShearConfig& config, const ShearProgress<D>& progress);
template <int D>
ShearProgress<D> shear_progress_from_checkpoint(const nlohmann::json& checkpoint, const std::string& source);

// stress_strain.csv: one row per step.
std::string shear_trace_csv(const std::vector<ShearRow>& trace);

}  // namespace loosepack
