#pragma once
// JSON of the run files (checkpoints, configs): the serialisers of the minimiser settings
// and the measures, and reading that refuses what would not write back as it was read.
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "loosepack/analysis/measure.hpp"
#include "loosepack/core/errors.hpp"
#include "loosepack/minimise/options.hpp"

namespace loosepack {

namespace minimise {
NLOHMANN_JSON_SERIALIZE_ENUM(Method, {{Method::Fire, "fire"}, {Method::Cg, "cg"}, {Method::Lbfgs, "lbfgs"},
                                     {Method::Fire2006, "fire2006"}, {Method::Newton, "newton"},
                                     {Method::Damped, "damped"}, {Method::LbfgsLean, "lbfgs-lean"}})
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(Options, tol, abs_tol, max_force_evals, stall_window, max_step,
                                   fire_dt0, fire_dt_max_factor, fire_dt_min_factor, fire_n_delay,
                                   fire_f_inc, fire_f_dec, fire_alpha0, fire_f_alpha,
                                   fire_n_negative_max, fire_initial_delay, cg_restart, cg_armijo,
                                   cg_curvature, cg_max_line_evals, lbfgs_memory,
                                   lbfgs_max_restarts, lbfgs_curvature)
}  // namespace minimise

NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(PackingMeasures, phi, pressure, energy_per_particle, z, contacts,
                                   backbone_contacts, rattlers, sliding_fraction, mean_zeta,
                                   sliding_contacts, max_force,
                                   max_residual)

namespace json_checked {

using nlohmann::json;

inline std::string brief(const json& v) {
  std::string s = v.dump(-1, ' ', false, json::error_handler_t::replace);
  return s.size() <= 60 ? s : s.substr(0, 56) + "...";
}

// nlohmann casts a number to an integer field, which is undefined for a float beyond the
// integer's range: every value is first checked against the type the writer gives it.
inline void check_types(const json& value, const json& written, const std::string& name) {
  if (written.is_object()) {
    if (!value.is_object()) throw InputError(fmt::format("{} is {}, expected an object", name, brief(value)));
    for (const auto& [key, w] : written.items())
      if (const auto it = value.find(key); it != value.end()) check_types(*it, w, name + "." + key);
  } else if (written.is_number_integer() && !value.is_number_integer()) {
    throw InputError(fmt::format("{} is {}, expected an integer", name, brief(value)));
  }
}

// What was read must write back as it was: integers beyond the field's range and unknown
// names (nlohmann reads any unknown method as fire) do not.
inline void check_read_back(const json& value, const json& written, const std::string& name) {
  if (written.is_object()) {
    for (const auto& [key, w] : written.items())
      if (const auto it = value.find(key); it != value.end()) check_read_back(*it, w, name + "." + key);
  } else if (value != written) {
    throw InputError(fmt::format("{} is {}, which is out of range or unknown", name, brief(value)));
  }
}

template <class T>
T read_checked(const json& j, const json& written, const std::string& name) {
  check_types(j, written, name);
  T out = j.get<T>();
  check_read_back(j, json(out), name);
  return out;
}

inline void require(bool ok, const std::string& source, const std::string& message) {
  if (!ok) throw InputError(fmt::format("{}: {}", source, message));
}


}  // namespace json_checked

}  // namespace loosepack
