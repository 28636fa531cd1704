#include "loosepack/protocol/shear.hpp"

#include <chrono>
#include <cmath>
#include <climits>

#include <fmt/format.h>

#include "loosepack/core/errors.hpp"
#include "loosepack/energy/system.hpp"
#include "loosepack/io/packing_output.hpp"
#include "loosepack/io/state_json.hpp"
#include "loosepack/protocol/json_checked.hpp"

namespace loosepack {

NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(ShearRow, step, strain, shear_stress, normal_stress_difference, measures,
                                   converged, event, stress_drop, force_evals, seconds)

long ShearConfig::steps() const {
  // A last step shorter than 1e-9 of a step is rounding of max_strain / strain_step.
  return static_cast<long>(std::ceil(max_strain / strain_step - 1e-9));
}

double ShearConfig::strain_after(long step) const {
  return step >= steps() ? max_strain : static_cast<double>(step) * strain_step;
}

bool ShearConfig::is_valid(std::string* why) const {
  const auto fail = [why](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  if (!(strain_step > 0.0 && std::isfinite(strain_step)))
    return fail(fmt::format("--strain-step must be a finite number > 0, got {}", strain_step));
  if (!(max_strain > 0.0 && std::isfinite(max_strain)))
    return fail(fmt::format("--max-strain must be a finite number > 0, got {}", max_strain));
  if (!(strain_step <= 0.5))
    return fail(fmt::format("--strain-step must be at most 0.5 (the box shear range), got {}", strain_step));
  if (max_strain / strain_step > 1e8)
    return fail(fmt::format("--max-strain {} / --strain-step {} is more than 1e8 steps", max_strain, strain_step));
  if (!(event_drop >= 0.0 && std::isfinite(event_drop)))
    return fail(fmt::format("--event-drop must be a finite number >= 0, got {}", event_drop));
  try {
    relax.validated_method();
  } catch (const InputError& e) {
    return fail(e.what());
  }
  if (relax.phi) return fail("a shear run keeps the packing fraction of its state (no phi)");
  return true;
}

template <int D>
void apply_simple_shear(Packing<D>& p, double dgamma) {
  if (p.frictional()) {
    // The affine move as a strain step of its own, committed: each spring takes up the
    // tangential part of its contact's affine displacement, projected onto the cone.
    System<D, SpringTangential> system(p);
    Eigen::VectorXd x = System<D, SpringTangential>::coordinates_of(p);
    for (int i = 0; i < p.size(); ++i) x[D * i] += dgamma * x[D * i + 1];
    system.shear_box(dgamma);
    system.store_state(x, p);
    p.box = system.box();
    return;
  }
  p.box.shear += dgamma;
  for (auto& x : p.positions) x[0] += dgamma * x[1];
  // (s L, L) and ((s - 1) L, L) span the same lattice with (L, 0).
  if (p.box.shear > 0.5) p.box.shear -= 1.0;
  if (p.box.shear < -0.5) p.box.shear += 1.0;
  for (auto& x : p.positions) x = p.box.wrap(x);
}

template <int D>
Stress<D> state_stress(const Packing<D>& p) {
  if (p.frictional()) {
    System<D, SpringTangential> system(p);
    return contact_stress(system.contacts(System<D, SpringTangential>::coordinates_of(p)), p.box.volume());
  }
  System<D> system(p);
  return contact_stress(system.contacts(System<D>::coordinates_of(p)), p.box.volume());
}

namespace {

using Clock = std::chrono::steady_clock;

template <int D>
ShearRow relaxed_row(Packing<D>& state, const ShearConfig& config, long step) {
  const auto t0 = Clock::now();
  const RelaxOutcome outcome = relax_state(state, config.relax);
  const Stress<D> sigma = state_stress(state);
  ShearRow row;
  row.step = step;
  row.strain = config.strain_after(step);
  row.shear_stress = sigma(0, 1);
  row.normal_stress_difference = sigma(0, 0) - sigma(1, 1);
  row.measures = outcome.measures;
  row.converged = outcome.summary.converged();
  row.force_evals = outcome.summary.force_evals;
  row.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return row;
}

}  // namespace

template <int D>
void run_shear(const ShearConfig& config, ShearProgress<D>& progress,
               const std::function<bool(const ShearProgress<D>&)>& after_step) {
  std::string why;
  if (!config.is_valid(&why)) throw InputError(why);
  const auto t0 = Clock::now();
  const double wall_before = progress.wall_seconds;
  const auto record = [&](ShearRow row) {
    if (!progress.trace.empty()) {
      const ShearRow& before = progress.trace.back();
      const double drop = before.shear_stress - row.shear_stress;
      row.event = drop > config.event_drop * std::abs(row.measures.pressure);
      row.stress_drop = row.event ? drop : 0.0;
    }
    progress.force_evals += row.force_evals;
    progress.trace.push_back(row);
    progress.finished = static_cast<long>(progress.trace.size()) > config.steps();
    progress.wall_seconds = wall_before + std::chrono::duration<double>(Clock::now() - t0).count();
    return !after_step || after_step(progress);
  };
  if (progress.trace.empty() && !record(relaxed_row(progress.state, config, 0))) return;
  for (long step = static_cast<long>(progress.trace.size()); step <= config.steps(); ++step) {
    apply_simple_shear(progress.state, config.strain_after(step) - config.strain_after(step - 1));
    if (!record(relaxed_row(progress.state, config, step))) return;
  }
}

nlohmann::json shear_config_to_json(const ShearConfig& c) {
  nlohmann::json j = {{"strain_step", c.strain_step}, {"max_strain", c.max_strain}, {"event_drop", c.event_drop}};
  write_relax_settings(j, c.relax);
  return j;
}

ShearConfig shear_config_from_json(const nlohmann::json& j, const std::string& source) {
  using json_checked::read_checked;
  if (!j.is_object()) throw InputError(fmt::format("{}: config is {}, expected an object", source, json_checked::brief(j)));
  ShearConfig c;
  try {
    c.strain_step = read_checked<double>(j.at("strain_step"), 0.0, source + ": config.strain_step");
    c.max_strain = read_checked<double>(j.at("max_strain"), 0.0, source + ": config.max_strain");
    c.event_drop = read_checked<double>(j.at("event_drop"), 0.0, source + ": config.event_drop");
    c.relax = read_relax_settings(j, source);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("{}: malformed config: {}", source, e.what()));
  }
  std::string why;
  if (!c.is_valid(&why)) throw InputError(fmt::format("{}: {}", source, why));
  return c;
}

template <int D>
nlohmann::json shear_checkpoint_json(const ShearConfig& config, const ShearProgress<D>& progress) {
  return {{"format", shear_checkpoint_format},
          {"config", shear_config_to_json(config)},
          {"progress",
           {{"trace", progress.trace},
            {"force_evals", progress.force_evals},
            {"wall_seconds", progress.wall_seconds},
            {"finished", progress.finished}}},
          {"state", packing_state_json(progress.state)}};
}

template <int D>
ShearProgress<D> shear_progress_from_checkpoint(const nlohmann::json& checkpoint, const std::string& source) {
  using json_checked::read_checked;
  using json_checked::require;
  try {
    if (!checkpoint.is_object() || checkpoint.value("format", "") != shear_checkpoint_format)
      throw InputError(fmt::format("{}: not a {} file", source, shear_checkpoint_format));
    const ShearConfig config = shear_config_from_json(checkpoint.at("config"), source);
    const auto& p = checkpoint.at("progress");
    ShearProgress<D> progress;
    const auto& trace = p.at("trace");
    require(trace.is_array() && static_cast<long>(trace.size()) <= config.steps() + 1, source,
            fmt::format("progress.trace is {}, expected an array of at most {} steps",
                        json_checked::brief(trace), config.steps() + 1));
    for (std::size_t k = 0; k < trace.size(); ++k) {
      const auto row = read_checked<ShearRow>(trace[k], ShearRow{}, fmt::format("{}: progress.trace[{}]", source, k));
      require(row.step == static_cast<long>(k) && std::isfinite(row.shear_stress) && std::isfinite(row.strain),
              source, fmt::format("progress.trace[{}] has step {}, strain {}, shear stress {}", k, row.step,
                                  row.strain, row.shear_stress));
      progress.trace.push_back(row);
    }
    progress.force_evals = read_checked<long>(p.at("force_evals"), 0L, source + ": progress.force_evals");
    progress.wall_seconds = read_checked<double>(p.at("wall_seconds"), 0.0, source + ": progress.wall_seconds");
    require(progress.force_evals >= 0 && progress.wall_seconds >= 0.0 && std::isfinite(progress.wall_seconds),
            source, "progress.force_evals and progress.wall_seconds must be >= 0");
    p.at("finished").get_to(progress.finished);
    progress.state = state_from_json<D>(checkpoint.at("state"), source + ": state");
    return progress;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("{}: malformed checkpoint: {}", source, e.what()));
  }
}

std::string shear_trace_csv(const std::vector<ShearRow>& trace) {
  std::string out =
      "step,strain,shear_stress,normal_stress_difference,pressure,energy_per_particle,z,contacts,"
      "rattlers,sliding_fraction,max_residual,converged,event,stress_drop,force_evals,seconds\n";
  for (const auto& r : trace) {
    const auto& m = r.measures;
    out += fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{},{},{:.17g},{:.17g},{},{},{:.17g},{},{:.6f}\n",
                       r.step, r.strain, r.shear_stress, r.normal_stress_difference, m.pressure,
                       m.energy_per_particle, m.z, m.contacts, m.rattlers, m.sliding_fraction,
                       m.max_residual, r.converged ? 1 : 0, r.event ? 1 : 0, r.stress_drop,
                       r.force_evals, r.seconds);
  }
  return out;
}

template void apply_simple_shear<2>(Packing<2>&, double);
template void apply_simple_shear<3>(Packing<3>&, double);
template Stress<2> state_stress<2>(const Packing<2>&);
template Stress<3> state_stress<3>(const Packing<3>&);
template void run_shear<2>(const ShearConfig&, ShearProgress<2>&, const std::function<bool(const ShearProgress<2>&)>&);
template void run_shear<3>(const ShearConfig&, ShearProgress<3>&, const std::function<bool(const ShearProgress<3>&)>&);
template nlohmann::json shear_checkpoint_json<2>(const ShearConfig&, const ShearProgress<2>&);
template nlohmann::json shear_checkpoint_json<3>(const ShearConfig&, const ShearProgress<3>&);
template ShearProgress<2> shear_progress_from_checkpoint<2>(const nlohmann::json&, const std::string&);
template ShearProgress<3> shear_progress_from_checkpoint<3>(const nlohmann::json&, const std::string&);

}  // namespace loosepack
