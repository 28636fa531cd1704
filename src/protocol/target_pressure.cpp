#include "loosepack/protocol/target_pressure.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include <fmt/format.h>

#include "loosepack/core/errors.hpp"
#include "loosepack/io/packing_output.hpp"
#include "loosepack/io/state_json.hpp"
#include "loosepack/protocol/checkpoint.hpp"
#include "loosepack/protocol/json_checked.hpp"
#include "loosepack/rigidity/moduli.hpp"

namespace loosepack {

namespace {

using Clock = std::chrono::steady_clock;

// A relaxed state's energy per particle below this counts as unjammed (decompress's).
constexpr double unjammed_energy = 1e-16;

bool fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

}  // namespace

bool PressureSettings::is_valid(std::string* why) const {
  if (!(pressure_tol > 0.0 && pressure_tol < 1.0))
    return fail(why, fmt::format("--pressure-tol must lie in (0, 1), got {}", pressure_tol));
  if (!(max_dphi > 0.0 && max_dphi < 0.5))
    return fail(why, fmt::format("--max-step must lie in (0, 0.5), got {}", max_dphi));
  if (max_box_steps < 1) return fail(why, fmt::format("--max-box-steps must be >= 1, got {}", max_box_steps));
  if (!(resolution >= 0.0 && resolution < 0.1))
    return fail(why, fmt::format("--resolution must lie in [0, 0.1), got {}", resolution));
  try {
    relax.validated_method();
  } catch (const InputError& e) {
    return fail(why, e.what());
  }
  return true;
}

bool LadderConfig::is_valid(std::string* why) const {
  if (pressures.empty()) return fail(why, "the ladder has no pressures");
  for (std::size_t k = 0; k < pressures.size(); ++k)
    if (!(pressures[k] > 0.0 && std::isfinite(pressures[k])))
      return fail(why, fmt::format("pressure {} must be a finite number > 0, got {}", k + 1, pressures[k]));
  if (!(fit_pressure_max > 0.0 && std::isfinite(fit_pressure_max)))
    return fail(why, fmt::format("--fit-pressure-max must be a finite number > 0, got {}", fit_pressure_max));
  return settings.is_valid(why);
}

template <int D>
PressureOutcome relax_to_pressure(Packing<D>& p, double target, const PressureSettings& s, double* slope_hint) {
  if (!(target > 0.0 && std::isfinite(target)))
    throw InputError(fmt::format("--pressure must be a finite number > 0, got {}", target));
  std::string why;
  if (!s.is_valid(&why)) throw InputError(why);
  const auto t0 = Clock::now();
  PressureOutcome out;
  out.target = target;
  RelaxSettings relax = s.relax;
  relax.phi.reset();
  relax.unjammed_energy = unjammed_energy;
  bool balanced = false, unjammed = false;
  const double resolution = s.resolution > 0.0 ? s.resolution : (p.frictional() ? 1e-5 : 1e-6);
  const auto relax_here = [&] {
    const RelaxOutcome r = relax_state(p, relax);
    out.force_evals += r.summary.force_evals;
    out.iterations += r.summary.iterations;
    out.measures = r.measures;
    balanced = r.summary.converged() || r.unjammed;
    unjammed = r.unjammed;
    if (r.unjammed) out.measures.pressure = 0.0;  // stopped above its (tiny) minimum
  };
  relax_here();
  // An unjammed trial is dropped, as a decompression drops it: the next box step starts
  // from the last jammed state (its springs too).
  Packing<D> jammed = p;
  PackingMeasures jammed_measures = out.measures;
  bool have_jammed = !unjammed;
  // Bracket of the target: phi below (p < P) and above (p > P), once seen.
  double phi_low = 0.0, phi_high = 1.0, p_low = -1.0, p_high = -1.0;
  double phi_before = std::numeric_limits<double>::quiet_NaN(), p_before = 0.0;
  double slope = slope_hint ? *slope_hint : 0.0;
  for (;;) {
    const double phi = packing_fraction(p), pressure = out.measures.pressure;
    if (balanced && std::abs(pressure - target) <= s.pressure_tol * target) {
      out.converged = true;
      break;
    }
    if (out.box_steps >= s.max_box_steps) break;
    if (pressure < target) {
      phi_low = phi;
      p_low = pressure;
    } else {
      phi_high = phi;
      p_high = pressure;
    }
    // Jammed above the target and unjammed below it, closer than the resolution: the
    // packing unjams before it reaches P (a decompression's trace ends there too).
    if (p_low == 0.0 && p_high >= 0.0 && phi_high - phi_low < resolution) {
      out.unjams = true;
      break;
    }
    // dp/dphi: a secant of the last two jammed states, or from the bulk modulus
    // B = phi dp/dphi of a rigid frictionless state, or the last rung's, or a guess (p
    // linear in phi - phi_c, phi_c 2 % lower).
    if (std::isfinite(phi_before) && phi != phi_before && pressure > 0.0 && p_before > 0.0 &&
        (pressure - p_before) / (phi - phi_before) > 0.0)
      slope = (pressure - p_before) / (phi - phi_before);
    else if (!p.frictional() && pressure > 0.0) {
      try {
        slope = rigidity::elastic_constants(p).bulk() / phi;
      } catch (const InputError&) {
      }
    }
    if (!(slope > 0.0)) slope = std::max(pressure, target) / (0.02 * phi);
    const double from = unjammed && have_jammed ? packing_fraction(jammed) : phi;
    const double from_pressure = unjammed && have_jammed ? jammed_measures.pressure : pressure;
    double next = from - (from_pressure - target) / slope;
    next = std::clamp(next, from - s.max_dphi, from + s.max_dphi);
    // Inside a known bracket: bisect where the step leaves it.
    if (p_low >= 0.0 && p_high >= 0.0 && !(next > phi_low && next < phi_high)) next = 0.5 * (phi_low + phi_high);
    if (!(next > 0.0 && next < 1.0)) next = 0.5 * (from + (next <= 0.0 ? 0.0 : 1.0));
    if (unjammed && have_jammed) {
      p = jammed;
      phi_before = std::numeric_limits<double>::quiet_NaN();
    } else {
      phi_before = phi;
      p_before = pressure;
    }
    scale_to_packing_fraction(p, next);
    ++out.box_steps;
    relax_here();
    if (!unjammed) {
      jammed = p;
      jammed_measures = out.measures;
      have_jammed = true;
    }
  }
  if (unjammed && have_jammed) {
    p = jammed;
    out.measures = jammed_measures;
  }
  if (slope_hint && slope > 0.0) *slope_hint = slope;
  out.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}

std::vector<double> pressure_list(const std::string& list) {
  std::vector<double> out;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || !(v > 0.0 && std::isfinite(v)))
      throw InputError(fmt::format("--pressures: '{}' is not a finite pressure > 0", item));
    if (!out.empty() && !(v < out.back()))
      throw InputError(fmt::format("--pressures must decrease: {} follows {}", v, out.back()));
    out.push_back(v);
  }
  if (out.empty()) throw InputError("--pressures is empty");
  return out;
}

std::vector<double> pressure_sweep(const std::string& sweep) {
  double high = 0.0, low = 0.0, per_decade = 0.0;
  char c1 = 0, c2 = 0, extra = 0;
  std::stringstream in(sweep);
  if (!(in >> high >> c1 >> low >> c2 >> per_decade) || c1 != ':' || c2 != ':' || (in >> extra))
    throw InputError(fmt::format("--pressure-sweep must be PMAX:PMIN:PER_DECADE, got '{}'", sweep));
  if (!(high > 0.0 && std::isfinite(high) && low > 0.0 && std::isfinite(low) && low < high))
    throw InputError(fmt::format("--pressure-sweep needs PMAX > PMIN > 0, got {} and {}", high, low));
  if (!(per_decade >= 1.0 && per_decade <= 100.0 && per_decade == std::floor(per_decade)))
    throw InputError(fmt::format("--pressure-sweep PER_DECADE must be a whole number in [1, 100], got {}", per_decade));
  const double decades = std::log10(high / low);
  const long steps = static_cast<long>(std::ceil(decades * per_decade - 1e-9));
  std::vector<double> out;
  for (long k = 0; k < steps; ++k) out.push_back(high * std::pow(10.0, -static_cast<double>(k) / per_decade));
  out.push_back(low);
  return out;
}

template <int D>
void run_ladder(const LadderConfig& config, LadderProgress<D>& progress,
                const std::function<bool(const LadderProgress<D>&)>& after_rung) {
  std::string why;
  if (!config.is_valid(&why)) throw InputError(why);
  const auto t0 = Clock::now();
  const double wall_before = progress.wall_seconds;
  // Each rung's first box step takes the last rung's dp/dphi: p falls with phi - phi_c.
  double slope = 0.0;
  for (std::size_t k = progress.rungs.size(); k < config.pressures.size(); ++k) {
    progress.rungs.push_back(relax_to_pressure(progress.state, config.pressures[k], config.settings, &slope));
    progress.wall_seconds = wall_before + std::chrono::duration<double>(Clock::now() - t0).count();
    if (after_rung && !after_rung(progress)) return;
    if (progress.rungs.back().unjams) return;
  }
}

template <int D>
bool ladder_finished(const LadderConfig& config, const LadderProgress<D>& progress) {
  return progress.rungs.size() == config.pressures.size() || (!progress.rungs.empty() && progress.rungs.back().unjams);
}

JammingPointFit ladder_fit(const LadderConfig& config, const std::vector<PressureOutcome>& rungs) {
  std::vector<JammedSample> samples;
  for (const auto& r : rungs)
    if (r.converged && r.measures.pressure > 0.0)
      samples.push_back({r.measures.phi, r.measures.pressure, r.measures.z});
  return fit_jamming_point(samples, config.fit_pressure_max);
}

NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(PressureOutcome, measures, target, converged, unjams, box_steps, force_evals,
                                   iterations, seconds)

nlohmann::json pressure_outcome_json(const PressureOutcome& o) {
  nlohmann::json j = o;
  j["pressure_error"] = o.pressure_error();
  return j;
}

nlohmann::json ladder_config_to_json(const LadderConfig& c) {
  nlohmann::json j = {{"pressures", c.pressures},
                      {"pressure_tol", c.settings.pressure_tol},
                      {"max_dphi", c.settings.max_dphi},
                      {"max_box_steps", c.settings.max_box_steps},
                      {"resolution", c.settings.resolution},
                      {"fit_pressure_max", c.fit_pressure_max}};
  write_relax_settings(j, c.settings.relax);
  return j;
}

LadderConfig ladder_config_from_json(const nlohmann::json& j, const std::string& source) {
  using json_checked::read_checked;
  LadderConfig c;
  try {
    c.pressures = read_checked<std::vector<double>>(j.at("pressures"), std::vector<double>{}, source + ": config.pressures");
    c.settings.pressure_tol = read_checked<double>(j.at("pressure_tol"), 0.0, source + ": config.pressure_tol");
    c.settings.max_dphi = read_checked<double>(j.at("max_dphi"), 0.0, source + ": config.max_dphi");
    c.settings.max_box_steps = read_checked<int>(j.at("max_box_steps"), 0, source + ": config.max_box_steps");
    c.settings.resolution = read_checked<double>(j.at("resolution"), 0.0, source + ": config.resolution");
    c.fit_pressure_max = read_checked<double>(j.at("fit_pressure_max"), 0.0, source + ": config.fit_pressure_max");
    c.settings.relax = read_relax_settings(j, source);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("{}: malformed config: {}", source, e.what()));
  }
  std::string why;
  if (!c.is_valid(&why)) throw InputError(fmt::format("{}: {}", source, why));
  return c;
}

template <int D>
nlohmann::json ladder_checkpoint_json(const LadderConfig& config, const LadderProgress<D>& progress) {
  nlohmann::json rungs = nlohmann::json::array();
  for (const auto& r : progress.rungs) rungs.push_back(r);
  return {{"format", compress_checkpoint_format},
          {"config", ladder_config_to_json(config)},
          {"progress", {{"rungs", rungs}, {"wall_seconds", progress.wall_seconds}}},
          {"state", packing_state_json(progress.state)}};
}

template <int D>
LadderProgress<D> ladder_progress_from_checkpoint(const nlohmann::json& checkpoint, const std::string& source) {
  using json_checked::read_checked;
  try {
    if (!checkpoint.is_object() || checkpoint.value("format", "") != compress_checkpoint_format)
      throw InputError(fmt::format("{}: not a {} file", source, compress_checkpoint_format));
    const LadderConfig config = ladder_config_from_json(checkpoint.at("config"), source);
    LadderProgress<D> progress;
    const auto& rungs = checkpoint.at("progress").at("rungs");
    json_checked::require(rungs.is_array() && rungs.size() <= config.pressures.size(), source,
                          fmt::format("progress.rungs is {}, expected at most {} rungs", json_checked::brief(rungs),
                                      config.pressures.size()));
    for (std::size_t k = 0; k < rungs.size(); ++k) {
      auto r = read_checked<PressureOutcome>(rungs[k], PressureOutcome{}, fmt::format("{}: progress.rungs[{}]", source, k));
      json_checked::require(r.target == config.pressures[k], source,
                            fmt::format("progress.rungs[{}] has target {}, the config {}", k, r.target, config.pressures[k]));
      progress.rungs.push_back(r);
    }
    progress.wall_seconds =
        read_checked<double>(checkpoint.at("progress").at("wall_seconds"), 0.0, source + ": progress.wall_seconds");
    progress.state = state_from_json<D>(checkpoint.at("state"), source + ": state");
    return progress;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("{}: malformed checkpoint: {}", source, e.what()));
  }
}

std::string ladder_trace_csv(const std::vector<PressureOutcome>& rungs) {
  std::vector<TraceRow> rows;
  for (std::size_t k = 0; k < rungs.size(); ++k) {
    const auto& r = rungs[k];
    rows.push_back({static_cast<int>(k), r.measures, r.iterations, r.force_evals, r.seconds});
  }
  return trace_csv(rows);
}

template PressureOutcome relax_to_pressure<2>(Packing<2>&, double, const PressureSettings&, double*);
template PressureOutcome relax_to_pressure<3>(Packing<3>&, double, const PressureSettings&, double*);
template void run_ladder<2>(const LadderConfig&, LadderProgress<2>&, const std::function<bool(const LadderProgress<2>&)>&);
template void run_ladder<3>(const LadderConfig&, LadderProgress<3>&, const std::function<bool(const LadderProgress<3>&)>&);
template bool ladder_finished<2>(const LadderConfig&, const LadderProgress<2>&);
template bool ladder_finished<3>(const LadderConfig&, const LadderProgress<3>&);
template nlohmann::json ladder_checkpoint_json<2>(const LadderConfig&, const LadderProgress<2>&);
template nlohmann::json ladder_checkpoint_json<3>(const LadderConfig&, const LadderProgress<3>&);
template LadderProgress<2> ladder_progress_from_checkpoint<2>(const nlohmann::json&, const std::string&);
template LadderProgress<3> ladder_progress_from_checkpoint<3>(const nlohmann::json&, const std::string&);

}  // namespace loosepack
