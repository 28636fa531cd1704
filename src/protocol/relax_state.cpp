#include "loosepack/protocol/relax_state.hpp"

#include <cmath>

#include <fmt/format.h>

#include "loosepack/core/errors.hpp"
#include "loosepack/energy/system.hpp"
#include "loosepack/minimise/frictional.hpp"
#include "loosepack/minimise/minimise.hpp"
#include "loosepack/protocol/json_checked.hpp"

namespace loosepack {

minimise::Method RelaxSettings::validated_method() const {
  const auto method = minimise::parse_method(minimiser);
  if (!method)
    throw InputError(fmt::format("--minimiser must be fire, cg, lbfgs, lbfgs-lean, damped, fire2006 or newton, got '{}'", minimiser));
  if (friction_solver != "auto" && friction_solver != "coulomb" && friction_solver != "passes")
    throw InputError(fmt::format("--friction-solver must be auto, coulomb or passes, got '{}'", friction_solver));
  std::string why;
  if (!options.is_valid(&why)) throw InputError(why);
  if (phi && !(*phi > 0.0 && *phi < 1.0)) throw InputError(fmt::format("--phi must lie in (0, 1), got {}", *phi));
  if (!(std::isfinite(unjammed_energy) && unjammed_energy >= 0.0))
    throw InputError(fmt::format("--unjammed-energy must be >= 0, got {}", unjammed_energy));
  return *method;
}

namespace {

// With passes a frictional state is relaxed in the outer passes of minimise/frictional.hpp.
template <int D, class T>
minimise::Summary relax_with(Packing<D>& p, minimise::Method method, const minimise::Options& options,
                             bool passes, const minimise::Callback& cb, PackingMeasures& measures) {
  if (T::has_springs && passes) {
    const auto summary = minimise::relax_frictional(method, p, options, cb);
    System<D, T> committed(p);  // the passes leave their state in p
    measures = measure(committed, System<D, T>::coordinates_of(p), packing_fraction(p));
    return summary;
  }
  System<D, T> system(p);
  Eigen::VectorXd x = System<D, T>::coordinates_of(p);
  const auto summary = minimise::minimise(method, system, x, options, cb);
  measures = measure(system, x, packing_fraction(p));
  system.store_state(x, p);
  return summary;
}

}  // namespace

template <int D>
RelaxOutcome relax_state(Packing<D>& p, const RelaxSettings& s, const minimise::Callback& stop) {
  using minimise::Method;
  RelaxOutcome out;
  out.method = s.validated_method();
  const Method method = out.method;
  const bool energy_method = method == Method::Cg || method == Method::Lbfgs || method == Method::LbfgsLean ||
                             method == Method::Newton;
  const bool passes = s.friction_solver == "passes" || (s.friction_solver == "auto" && energy_method);
  if (p.frictional() && energy_method && !passes)
    throw InputError(fmt::format("--minimiser {} needs an energy: with friction it runs on the "
                                 "incremental potential (--friction-solver passes)",
                                 s.minimiser));
  // A strain step, as the decompression takes one: affine, springs as committed.
  if (s.phi) scale_to_packing_fraction(p, *s.phi);
  const double threshold = s.unjammed_energy * p.size();
  bool stopped_unjammed = false;
  minimise::Callback callback;
  if (s.unjammed_energy > 0.0 || stop)
    callback = [threshold, &s, &stop, &stopped_unjammed](const minimise::Progress& progress) {
      if (stop && !stop(progress)) return false;
      if (s.unjammed_energy > 0.0 && progress.energy < threshold) {
        stopped_unjammed = true;
        return false;
      }
      return true;
    };
  out.summary = p.frictional()
                    ? relax_with<D, SpringTangential>(p, method, s.options, passes, callback, out.measures)
                    : relax_with<D, NoTangential>(p, method, s.options, false, callback, out.measures);
  out.unjammed = s.unjammed_energy > 0.0 &&
                 (stopped_unjammed || out.measures.energy_per_particle < s.unjammed_energy);
  return out;
}

void write_relax_settings(nlohmann::json& j, const RelaxSettings& s) {
  j["minimiser"] = s.minimiser;
  j["friction_solver"] = s.friction_solver;
  j["minimiser_options"] = s.options;
}

RelaxSettings read_relax_settings(const nlohmann::json& j, const std::string& source) {
  using json_checked::read_checked;
  RelaxSettings s;
  s.minimiser = read_checked<std::string>(j.at("minimiser"), "", source + ": config.minimiser");
  s.friction_solver = read_checked<std::string>(j.at("friction_solver"), "", source + ": config.friction_solver");
  s.options = read_checked<minimise::Options>(j.at("minimiser_options"), minimise::Options{},
                                              source + ": config.minimiser_options");
  return s;
}

nlohmann::json relax_report_json(const RelaxOutcome& o, const RelaxSettings& s) {
  const auto& summary = o.summary;
  const auto& m = o.measures;
  return {{"termination", minimise::to_string(summary.termination)},
          {"converged", summary.converged()},
          {"minimiser", minimise::to_string(o.method)},
          {"iterations", summary.iterations},
          {"outer_passes", summary.outer_passes},
          {"coulomb_evals", summary.coulomb_evals},
          {"fire_handovers", summary.fire_handovers},
          {"force_evaluations", summary.force_evals},
          {"wall_seconds", summary.wall_seconds},
          {"max_residual", summary.max_residual},
          {"max_force", summary.max_force},
          {"energy", summary.energy},
          {"unjammed", o.unjammed},
          {"phi", m.phi},
          {"pressure", m.pressure},
          {"z", m.z},
          {"sliding_fraction", m.sliding_fraction},
          {"tol", s.options.tol},
          {"abs_tol", s.options.abs_tol}};
}

template RelaxOutcome relax_state<2>(Packing<2>&, const RelaxSettings&, const minimise::Callback&);
template RelaxOutcome relax_state<3>(Packing<3>&, const RelaxSettings&, const minimise::Callback&);

}  // namespace loosepack
