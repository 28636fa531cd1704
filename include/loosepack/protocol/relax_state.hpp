#pragma once
// Relaxing one state at fixed box and reporting how the minimiser did: `loosepack minimise`
// and the Python module's relax share it, so that both give the same state and report.
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "loosepack/analysis/measure.hpp"
#include "loosepack/core/packing.hpp"
#include "loosepack/minimise/options.hpp"

namespace loosepack {

// The minimiser a protocol relaxes with when none is given, as decompress's: FIRE without
// friction, CG in passes with it (FIRE on the Coulomb law stalls and cycles where a
// frictional packing slides far: 3D N = 1024 sheared at mu = 1, 1e-3 a step, took 7 times
// the evaluations and left 2 of 500 steps unbalanced).
inline const char* default_minimiser(bool frictional) { return frictional ? "cg" : "fire"; }

struct RelaxSettings {
  std::string minimiser = "fire";
  std::string friction_solver = "auto";  // auto, coulomb or passes
  minimise::Options options;
  std::optional<double> phi;     // set: the state rescaled to this packing fraction first
  double unjammed_energy = 0.0;  // > 0: stop once the energy per particle falls below it

  // The minimiser, once the settings are checked; throws InputError naming the bad value.
  minimise::Method validated_method() const;
};

struct RelaxOutcome {
  minimise::Method method = minimise::Method::Fire;
  minimise::Summary summary;
  PackingMeasures measures;
  bool unjammed = false;  // stopped by unjammed_energy (reported as a success)
};

// Relaxes p in place (validated settings). A frictional state is one strain step:
// displacements are measured from its positions, its springs are the committed ones, and
// the relaxed state's springs are committed. `stop` (may be empty) is called once per
// iteration besides the unjamming test; returning false stops the run (StoppedByCallback).
// Throws InputError when a method that needs an energy is asked for on friction without passes.
template <int D>
RelaxOutcome relax_state(Packing<D>& p, const RelaxSettings& settings, const minimise::Callback& stop = {});

// The settings' minimiser, friction solver and options as the run files of shear and
// compress hold them (keys minimiser, friction_solver, minimiser_options, added to j), and
// read back from them (InputError naming the field; the values are checked by the caller).
void write_relax_settings(nlohmann::json& j, const RelaxSettings& settings);
RelaxSettings read_relax_settings(const nlohmann::json& j, const std::string& source);

// The report of `loosepack minimise --report`.
nlohmann::json relax_report_json(const RelaxOutcome& outcome, const RelaxSettings& settings);

}  // namespace loosepack
