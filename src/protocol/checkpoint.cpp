#include "loosepack/protocol/checkpoint.hpp"

#include <fmt/format.h>

#include "loosepack/core/errors.hpp"
#include "loosepack/io/packing_output.hpp"
#include "loosepack/io/state_json.hpp"

namespace loosepack {

namespace minimise {
NLOHMANN_JSON_SERIALIZE_ENUM(Method, {{Method::Fire, "fire"}, {Method::Cg, "cg"}, {Method::Lbfgs, "lbfgs"},
                                     {Method::Fire2006, "fire2006"}, {Method::Newton, "newton"}})
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(Options, tol, abs_tol, max_force_evals, stall_window, max_step,
                                   fire_dt0, fire_dt_max_factor, fire_dt_min_factor, fire_n_delay,
                                   fire_f_inc, fire_f_dec, fire_alpha0, fire_f_alpha,
                                   fire_n_negative_max, fire_initial_delay, cg_restart, cg_armijo,
                                   cg_curvature, cg_max_line_evals, lbfgs_memory,
                                   lbfgs_max_restarts)
}  // namespace minimise

NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(DecompressionConfig, dim, n, mu, seed, phi_init, method, kt_ratio, prep,
                                   prep_range, prep_step, prep_max_evals, history,
                                   resolution, first_step, max_step, step_fraction, unjammed_energy,
                                   fit_pressure_max, max_trials, minimiser)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(PackingMeasures, phi, pressure, energy_per_particle, z, contacts,
                                   backbone_contacts, rattlers, sliding_fraction, mean_zeta,
                                   sliding_contacts, max_force,
                                   max_residual)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(TraceRow, step, measures, iterations, force_evals, seconds)

nlohmann::json config_to_json(const DecompressionConfig& config) { return config; }
DecompressionConfig config_from_json(const nlohmann::json& j) { return j.get<DecompressionConfig>(); }
nlohmann::json trace_row_to_json(const TraceRow& row) { return row; }
TraceRow trace_row_from_json(const nlohmann::json& j) { return j.get<TraceRow>(); }

template <int D>
nlohmann::json checkpoint_json(const DecompressionConfig& config, const DecompressionProgress<D>& progress) {
  return {{"format", checkpoint_format},
          {"config", config},
          {"progress",
           {{"trace", progress.trace},
            {"step_size", progress.step_size},
            {"step_ceiling", progress.step_ceiling},
            {"phi_unjammed", progress.phi_unjammed},
            {"trials", progress.trials},
            {"unjammed_trials", progress.unjammed_trials},
            {"unconverged_trials", progress.unconverged_trials},
            {"bracketed", progress.bracketed},
            {"force_evals", progress.force_evals},
            {"wall_seconds", progress.wall_seconds},
            {"finished", progress.finished}}},
          {"state", packing_state_json(progress.jammed)}};
}

template <int D>
DecompressionProgress<D> progress_from_checkpoint(const nlohmann::json& checkpoint,
                                                  const std::string& source) {
  try {
    if (checkpoint.value("format", "") != checkpoint_format)
      throw InputError(fmt::format("{}: not a {} file", source, checkpoint_format));
    const auto& p = checkpoint.at("progress");
    DecompressionProgress<D> progress;
    progress.trace = p.at("trace").get<std::vector<TraceRow>>();
    if (progress.trace.empty()) throw InputError(fmt::format("{}: the trace is empty", source));
    p.at("step_size").get_to(progress.step_size);
    p.at("step_ceiling").get_to(progress.step_ceiling);
    progress.phi_unjammed = p.value("phi_unjammed", 0.0);  // absent from older checkpoints
    p.at("trials").get_to(progress.trials);
    p.at("unjammed_trials").get_to(progress.unjammed_trials);
    p.at("unconverged_trials").get_to(progress.unconverged_trials);
    p.at("bracketed").get_to(progress.bracketed);
    p.at("force_evals").get_to(progress.force_evals);
    p.at("wall_seconds").get_to(progress.wall_seconds);
    p.at("finished").get_to(progress.finished);
    progress.jammed = state_from_json<D>(checkpoint.at("state"), source + ": state");
    return progress;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("{}: malformed checkpoint: {}", source, e.what()));
  }
}

std::string trace_csv(const std::vector<TraceRow>& trace) {
  std::string out =
      "step,phi,pressure,energy_per_particle,z,contacts,rattlers,sliding_fraction,max_residual,"
      "iterations,force_evals,seconds\n";
  for (const auto& r : trace) {
    const auto& m = r.measures;
    out += fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g},{},{},{:.17g},{:.17g},{},{},{:.6f}\n",
                       r.step, m.phi, m.pressure, m.energy_per_particle, m.z, m.contacts,
                       m.rattlers, m.sliding_fraction, m.max_residual, r.iterations,
                       r.force_evals, r.seconds);
  }
  return out;
}

template nlohmann::json checkpoint_json<2>(const DecompressionConfig&, const DecompressionProgress<2>&);
template nlohmann::json checkpoint_json<3>(const DecompressionConfig&, const DecompressionProgress<3>&);
template DecompressionProgress<2> progress_from_checkpoint<2>(const nlohmann::json&, const std::string&);
template DecompressionProgress<3> progress_from_checkpoint<3>(const nlohmann::json&, const std::string&);

}  // namespace loosepack
