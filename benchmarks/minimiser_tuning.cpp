// The evaluations a minimiser needs on a scene with some of its options changed: the
// measurement behind the defaults of FIRE and CG (docs/benchmarks.md, "Choosing the
// minimiser defaults").
// Usage: minimiser_tuning SCENE.json METHOD [OPTION=VALUE ...]
// Options: tol, max_step, dt0, dt_max_factor, dt_min_factor, n_delay, f_inc, f_dec, alpha0,
// f_alpha, initial_delay, half_step_back, cg_restart, cg_armijo, cg_curvature,
// cg_max_line_evals, lbfgs_memory, lbfgs_curvature. Prints one CSV row: scene,method,options,termination,
// force_evals,iterations,seconds,max_residual.
#include <cstdio>
#include <functional>
#include <map>
#include <string>

#include <fmt/format.h>

#include "loosepack/core/errors.hpp"
#include "loosepack/io/state_json.hpp"
#include "loosepack/protocol/relax_state.hpp"

using namespace loosepack;

namespace {

using Setter = std::function<void(minimise::Options&, double)>;

const std::map<std::string, Setter>& setters() {
  static const std::map<std::string, Setter> s{
      {"tol", [](auto& o, double v) { o.tol = v; }},
      {"max_step", [](auto& o, double v) { o.max_step = v; }},
      {"dt0", [](auto& o, double v) { o.fire_dt0 = v; }},
      {"dt_max_factor", [](auto& o, double v) { o.fire_dt_max_factor = v; }},
      {"dt_min_factor", [](auto& o, double v) { o.fire_dt_min_factor = v; }},
      {"n_delay", [](auto& o, double v) { o.fire_n_delay = static_cast<int>(v); }},
      {"f_inc", [](auto& o, double v) { o.fire_f_inc = v; }},
      {"f_dec", [](auto& o, double v) { o.fire_f_dec = v; }},
      {"alpha0", [](auto& o, double v) { o.fire_alpha0 = v; }},
      {"f_alpha", [](auto& o, double v) { o.fire_f_alpha = v; }},
      {"initial_delay", [](auto& o, double v) { o.fire_initial_delay = v != 0.0; }},
      {"half_step_back", [](auto& o, double v) { o.fire_half_step_back = v != 0.0; }},
      {"cg_restart", [](auto& o, double v) { o.cg_restart = static_cast<long>(v); }},
      {"cg_armijo", [](auto& o, double v) { o.cg_armijo = v; }},
      {"cg_curvature", [](auto& o, double v) { o.cg_curvature = v; }},
      {"cg_max_line_evals", [](auto& o, double v) { o.cg_max_line_evals = static_cast<int>(v); }},
      {"lbfgs_memory", [](auto& o, double v) { o.lbfgs_memory = static_cast<int>(v); }},
      {"lbfgs_curvature", [](auto& o, double v) { o.lbfgs_curvature = v; }},
  };
  return s;
}

template <int D>
RelaxOutcome relax(const nlohmann::json& state, const std::string& source, const RelaxSettings& settings) {
  Packing<D> p = state_from_json<D>(state, source);
  return relax_state(p, settings);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: minimiser_tuning SCENE.json METHOD [OPTION=VALUE ...]\n");
    return 2;
  }
  try {
    RelaxSettings settings;
    settings.minimiser = argv[2];
    std::string label;
    for (int k = 3; k < argc; ++k) {
      const std::string arg = argv[k];
      const auto eq = arg.find('=');
      const auto it = eq == std::string::npos ? setters().end() : setters().find(arg.substr(0, eq));
      if (it == setters().end()) throw InputError(fmt::format("unknown option '{}'", arg));
      it->second(settings.options, std::stod(arg.substr(eq + 1)));
      label += (label.empty() ? "" : ";") + arg;
    }
    const auto method = settings.validated_method();
    (void)method;
    const auto state = read_json_file(argv[1]);
    const int dim = read_state_dimension(state, argv[1]);
    const RelaxOutcome r = dim == 2 ? relax<2>(state, argv[1], settings) : relax<3>(state, argv[1], settings);
    const auto& s = r.summary;
    fmt::print("{},{},{},{},{},{},{:.3f},{:.3e}\n", argv[1], argv[2], label.empty() ? "default" : label,
               minimise::to_string(s.termination), s.force_evals, s.iterations, s.wall_seconds, s.max_residual);
    return s.converged() ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "minimiser_tuning: %s\n", e.what());
    return 2;
  }
}
