#include "loosepack/protocol/checkpoint.hpp"

#include <climits>
#include <cmath>
#include <optional>
#include <utility>

#include <fmt/format.h>

#include "loosepack/core/errors.hpp"
#include "loosepack/io/packing_output.hpp"
#include "loosepack/io/state_json.hpp"
#include "loosepack/protocol/json_checked.hpp"

namespace loosepack {

namespace md {
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(Options, time_step, restitution, tangential_damping_ratio, drag,
                                   kinetic_tol, residual_tol, max_steps, check_every)
}  // namespace md

NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(DecompressionConfig, dim, n, mu, seed, phi_init, size_distribution, method, friction_method, kt_ratio, prep,
                                   prep_relaxation, md, prep_range, prep_step, prep_max_evals, commit_interval, history, friction_solver,
                                   resolution, first_step, max_step, step_fraction, unjammed_energy,
                                   fit_pressure_max, max_trials, moduli, minimiser)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(TraceRow, step, measures, iterations, force_evals, seconds)

using nlohmann::json;

namespace {

json optional_number(const std::optional<double>& x) { return x ? json(*x) : json(); }

json moduli_json(const StateModuli& m) {
  return {{"bulk_modulus", optional_number(m.bulk)},
          {"shear_modulus", optional_number(m.shear)},
          {"bulk_modulus_affine", optional_number(m.bulk_affine)},
          {"shear_modulus_affine", optional_number(m.shear_affine)},
          {"seconds", m.seconds}};
}

// One entry of progress.moduli: the four moduli all numbers or all null, and the seconds.
StateModuli moduli_from_json(const json& j, const std::string& name) {
  if (!j.is_object()) throw InputError(fmt::format("{} is {}, expected an object", name, json_checked::brief(j)));
  StateModuli m;
  int given = 0;
  for (auto [key, field] : {std::pair{"bulk_modulus", &m.bulk}, std::pair{"shear_modulus", &m.shear},
                            std::pair{"bulk_modulus_affine", &m.bulk_affine},
                            std::pair{"shear_modulus_affine", &m.shear_affine}}) {
    const json& v = j.at(key);
    if (v.is_null()) continue;
    if (!v.is_number() || !std::isfinite(v.get<double>()))
      throw InputError(fmt::format("{}.{} is {}, expected a finite number or null", name, key, json_checked::brief(v)));
    *field = v.get<double>();
    ++given;
  }
  if (given != 0 && given != 4)
    throw InputError(fmt::format("{}: the moduli are all numbers or all null", name));
  const json& seconds = j.at("seconds");
  if (!seconds.is_number() || !(seconds.get<double>() >= 0.0))
    throw InputError(fmt::format("{}.seconds is {}, expected a number >= 0", name, json_checked::brief(seconds)));
  m.seconds = seconds.get<double>();
  return m;
}

}  // namespace

nlohmann::json config_to_json(const DecompressionConfig& config) { return config; }

DecompressionConfig config_from_json(const nlohmann::json& j, const std::string& source) {
  const std::string name = source.empty() ? "config" : source + ": config";
  // Runs started before commit_interval existed never committed within a relaxation.
  if (j.is_object() && !j.contains("commit_interval")) {
    json with = j;
    with["commit_interval"] = 0;
    return config_from_json(with, source);
  }
  // Runs started before friction_solver existed relaxed with the Coulomb law.
  if (j.is_object() && !j.contains("friction_solver")) {
    json with = j;
    with["friction_solver"] = "coulomb";
    return config_from_json(with, source);
  }
  // Runs started before the quench existed never used its settings.
  if (j.is_object() && (!j.contains("prep_relaxation") || !j.contains("md"))) {
    json with = j;
    if (!j.contains("prep_relaxation")) with["prep_relaxation"] = DecompressionConfig{}.prep_relaxation;
    if (!j.contains("md")) with["md"] = DecompressionConfig{}.md;
    return config_from_json(with, source);
  }
  // Runs started before lbfgs-lean existed never used its line-search setting.
  if (j.is_object() && j.contains("minimiser") && j["minimiser"].is_object() &&
      !j["minimiser"].contains("lbfgs_curvature")) {
    json with = j;
    with["minimiser"]["lbfgs_curvature"] = minimise::Options{}.lbfgs_curvature;
    return config_from_json(with, source);
  }
  // Runs started before moduli existed computed none.
  if (j.is_object() && !j.contains("moduli")) {
    json with = j;
    with["moduli"] = false;
    return config_from_json(with, source);
  }
  // Runs started before size distributions existed had the default diameters.
  if (j.is_object() && !j.contains("size_distribution")) {
    json with = j;
    with["size_distribution"] = DecompressionConfig{}.size_distribution;
    return config_from_json(with, source);
  }
  // Runs started before friction_method existed relaxed every state with one method.
  if (j.is_object() && !j.contains("friction_method") && j.contains("method")) {
    json with = j;
    with["friction_method"] = j["method"];
    return config_from_json(with, source);
  }
  const auto config = json_checked::read_checked<DecompressionConfig>(j, DecompressionConfig{}, name);
  std::string why;
  if (!config.is_valid(&why)) throw InputError(fmt::format("{}: {}", name, why));
  return config;
}

template <int D>
nlohmann::json checkpoint_json(const DecompressionConfig& config, const DecompressionProgress<D>& progress) {
  json checkpoint = {{"format", checkpoint_format},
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
  if (config.moduli) {
    json& moduli = checkpoint["progress"]["moduli"] = json::array();
    for (const auto& m : progress.moduli) moduli.push_back(moduli_json(m));
  }
  return checkpoint;
}

template <int D>
DecompressionProgress<D> progress_from_checkpoint(const nlohmann::json& checkpoint,
                                                  const std::string& source) {
  try {
    if (!checkpoint.is_object() || checkpoint.value("format", "") != checkpoint_format)
      throw InputError(fmt::format("{}: not a {} file", source, checkpoint_format));
    const DecompressionConfig config = config_from_json(checkpoint.at("config"), source);
    const auto& p = checkpoint.at("progress");
    DecompressionProgress<D> progress;
    const auto& trace = p.at("trace");
    json_checked::require(trace.is_array() && !trace.empty(), source,
            fmt::format("progress.trace is {}, expected a non-empty array", json_checked::brief(trace)));
    for (std::size_t k = 0; k < trace.size(); ++k) {
      const std::string name = fmt::format("{}: progress.trace[{}]", source, k);
      const auto row = json_checked::read_checked<TraceRow>(trace[k], TraceRow{}, name);
      const auto& m = row.measures;
      json_checked::require(m.phi > 0.0 && m.phi < 1.0 && std::isfinite(m.pressure) && std::isfinite(m.z), source,
              fmt::format("progress.trace[{}] has phi {}, pressure {}, z {}", k, m.phi, m.pressure, m.z));
      progress.trace.push_back(row);
    }
    // progress.moduli: with config.moduli, one entry per trace row; absent without.
    json_checked::require(p.contains("moduli") == config.moduli, source,
                          config.moduli ? "progress.moduli is missing, and the config computes moduli"
                                        : "progress.moduli is given, and the config computes no moduli");
    if (config.moduli) {
      const auto& moduli = p.at("moduli");
      json_checked::require(moduli.is_array() && moduli.size() == progress.trace.size(), source,
                            fmt::format("progress.moduli is {}, expected an array of {} entries, one per "
                                        "trace row", json_checked::brief(moduli), progress.trace.size()));
      for (std::size_t k = 0; k < moduli.size(); ++k)
        progress.moduli.push_back(moduli_from_json(moduli[k], fmt::format("{}: progress.moduli[{}]", source, k)));
    }
    const auto number = [&](const char* key, double lo) {
      const double x = json_checked::read_checked<double>(p.at(key), 0.0, fmt::format("{}: progress.{}", source, key));
      json_checked::require(std::isfinite(x) && x >= lo, source,
              fmt::format("progress.{} is {}, expected a finite number >= {}", key, x, lo));
      return x;
    };
    const auto count = [&](const char* key, long hi) {
      const auto n = json_checked::read_checked<long>(p.at(key), 0L, fmt::format("{}: progress.{}", source, key));
      json_checked::require(n >= 0 && n <= hi, source, fmt::format("progress.{} is {}, expected a count >= 0", key, n));
      return n;
    };
    progress.step_size = number("step_size", 0.0);
    json_checked::require(progress.step_size > 0.0, source, "progress.step_size is 0, expected a step > 0");
    progress.step_ceiling = number("step_ceiling", 0.0);
    if (p.contains("phi_unjammed")) progress.phi_unjammed = number("phi_unjammed", 0.0);  // absent from older checkpoints
    progress.trials = count("trials", LONG_MAX);
    progress.unjammed_trials = static_cast<int>(count("unjammed_trials", INT_MAX));
    progress.unconverged_trials = static_cast<int>(count("unconverged_trials", INT_MAX));
    p.at("bracketed").get_to(progress.bracketed);
    progress.force_evals = count("force_evals", LONG_MAX);
    progress.wall_seconds = number("wall_seconds", 0.0);
    p.at("finished").get_to(progress.finished);
    progress.jammed = state_from_json<D>(checkpoint.at("state"), source + ": state");
    json_checked::require(progress.jammed.size() == config.n && progress.jammed.mu == config.mu, source,
            fmt::format("the state has {} particles and mu = {}, the config n = {} and mu = {}",
                        progress.jammed.size(), progress.jammed.mu, config.n, config.mu));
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

namespace {

std::string optional_cell(const std::optional<double>& x) { return x ? fmt::format("{:.17g}", *x) : ""; }

}  // namespace

std::string moduli_csv(const std::vector<TraceRow>& trace, const std::vector<StateModuli>& moduli) {
  std::string out =
      "step,phi,pressure,z,bulk_modulus,shear_modulus,bulk_modulus_affine,shear_modulus_affine,seconds\n";
  for (std::size_t k = 0; k < trace.size() && k < moduli.size(); ++k) {
    const auto& m = trace[k].measures;
    const auto& e = moduli[k];
    out += fmt::format("{},{:.17g},{:.17g},{:.17g},{},{},{},{},{:.6f}\n", trace[k].step, m.phi, m.pressure, m.z,
                       optional_cell(e.bulk), optional_cell(e.shear), optional_cell(e.bulk_affine),
                       optional_cell(e.shear_affine), e.seconds);
  }
  return out;
}

template nlohmann::json checkpoint_json<2>(const DecompressionConfig&, const DecompressionProgress<2>&);
template nlohmann::json checkpoint_json<3>(const DecompressionConfig&, const DecompressionProgress<3>&);
template DecompressionProgress<2> progress_from_checkpoint<2>(const nlohmann::json&, const std::string&);
template DecompressionProgress<3> progress_from_checkpoint<3>(const nlohmann::json&, const std::string&);

}  // namespace loosepack
