// The compiled part of the Python package `loosepack` (python/loosepack/__init__.py): states
// as numpy views, the random start, relax, decompress and analyse. Every call goes through the
// code of the CLI's subcommands, so that its results are those of the CLI bit for bit. Long
// calls release the GIL and take it back at their callback points, to check for Ctrl-C and to
// call the caller's progress function; a Python exception there stops the C++ run and
// propagates. InputError becomes ValueError, RunError RuntimeError, with the CLI's messages.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "loosepack/build_info.hpp"
#include "loosepack/core/errors.hpp"
#include "loosepack/core/memory_limit.hpp"
#include "loosepack/core/parallel.hpp"
#include "loosepack/core/packing.hpp"
#include "loosepack/core/size_distribution.hpp"
#include "loosepack/io/atomic_file.hpp"
#include "loosepack/io/imported_scene.hpp"
#include "loosepack/io/lammps_data.hpp"
#include "loosepack/io/packing_output.hpp"
#include "loosepack/io/state_files.hpp"
#include "loosepack/io/state_json.hpp"
#include "loosepack/io/xyz.hpp"
#include "loosepack/protocol/checkpoint.hpp"
#include "loosepack/protocol/decompression.hpp"
#include "loosepack/protocol/relax_state.hpp"
#include "loosepack/protocol/run_outputs.hpp"
#include "loosepack/rigidity/analyse.hpp"

namespace py = pybind11;
namespace fs = std::filesystem;
using namespace loosepack;

namespace {

// ---- JSON <-> Python, through the json module (doubles round-trip: 17 significant digits).

py::object to_python(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

// ---- States

using AnyPacking = std::variant<Packing<2>, Packing<3>>;

struct State {
  AnyPacking packing;
  int dim() const { return packing.index() == 0 ? 2 : 3; }
};

template <class F>
decltype(auto) visit(State& s, F&& f) {
  return std::visit(std::forward<F>(f), s.packing);
}
template <class F>
decltype(auto) visit(const State& s, F&& f) {
  return std::visit(std::forward<F>(f), s.packing);
}

template <class P>
struct DimOf;
template <int D>
struct DimOf<Packing<D>> {
  static constexpr int value = D;
};
template <class P>
constexpr int dim_of = DimOf<std::decay_t<P>>::value;

using Extents = std::vector<py::ssize_t>;

// The state's arrays as numpy views of its own memory; the State object stays alive as their base.
py::array positions_view(State& s, py::handle self) {
  return visit(s, [&](auto& p) -> py::array {
    constexpr int D = dim_of<decltype(p)>;
    const auto n = static_cast<py::ssize_t>(p.positions.size());
    double* data = n > 0 ? p.positions.front().data() : nullptr;
    static double empty = 0.0;
    return py::array(py::dtype::of<double>(), Extents{n, D},
                     Extents{static_cast<py::ssize_t>(sizeof(Vec<D>)), static_cast<py::ssize_t>(sizeof(double))},
                     data ? data : &empty, self);
  });
}

py::array diameters_view(State& s, py::handle self) {
  return visit(s, [&](auto& p) -> py::array {
    py::array a(py::dtype::of<double>(), Extents{static_cast<py::ssize_t>(p.diameters.size())},
                Extents{static_cast<py::ssize_t>(sizeof(double))}, p.diameters.data(), self);
    py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
    return a;
  });
}

// springs: (M, D) committed spring vectors; spring_pairs: (M, 2) int32 particle indices i < j.
py::array springs_view(State& s, py::handle self, bool pairs) {
  return visit(s, [&](auto& p) -> py::array {
    constexpr int D = dim_of<decltype(p)>;
    using Record = SpringRecord<D>;
    const auto m = static_cast<py::ssize_t>(p.springs.size());
    const auto stride = static_cast<py::ssize_t>(sizeof(Record));
    static Record empty;
    Record* first = m > 0 ? p.springs.data() : &empty;
    py::array a;
    if (pairs) {
      a = py::array(py::dtype::of<std::int32_t>(), Extents{m, 2},
                    Extents{stride, reinterpret_cast<char*>(&first->j) - reinterpret_cast<char*>(&first->i)},
                    &first->i, self);
    } else {
      a = py::array(py::dtype::of<double>(), Extents{m, D},
                    Extents{stride, static_cast<py::ssize_t>(sizeof(double))}, first->spring.data(), self);
    }
    py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
    return a;
  });
}

// A state from arrays, read as a state file's contents would be (same checks and messages).
State state_from_arrays(py::array_t<double, py::array::c_style | py::array::forcecast> positions,
                        py::array_t<double, py::array::c_style | py::array::forcecast> diameters, double box,
                        double mu, double kn, double kt, double shear) {
  if (positions.ndim() != 2 || (positions.shape(1) != 2 && positions.shape(1) != 3))
    throw InputError(fmt::format("positions must be an N x 2 or N x 3 array, got shape ({})",
                                 [&] {
                                   std::string s;
                                   for (py::ssize_t k = 0; k < positions.ndim(); ++k)
                                     s += (k ? ", " : "") + std::to_string(positions.shape(k));
                                   return s;
                                 }()));
  if (diameters.ndim() != 1 || diameters.shape(0) != positions.shape(0))
    throw InputError(fmt::format("diameters must be an array of N = {} values, got {} values",
                                 positions.shape(0), diameters.size()));
  const int dim = static_cast<int>(positions.shape(1));
  nlohmann::json j;
  j["format"] = state_format;
  j["dim"] = dim;
  j["box"] = std::vector<double>(static_cast<std::size_t>(dim), box);
  j["shear"] = shear;  // checked by the reader: finite, |shear| <= 1/2
  j["mu"] = mu;
  j["kn"] = kn;
  j["kt"] = kt;
  const auto d = diameters.unchecked<1>();
  const auto x = positions.unchecked<2>();
  nlohmann::json ds = nlohmann::json::array(), xs = nlohmann::json::array();
  for (py::ssize_t i = 0; i < positions.shape(0); ++i) {
    ds.push_back(d(i));
    nlohmann::json row = nlohmann::json::array();
    for (int k = 0; k < dim; ++k) row.push_back(x(i, k));
    xs.push_back(std::move(row));
  }
  j["diameters"] = std::move(ds);
  j["positions"] = std::move(xs);
  j["contacts"] = nlohmann::json::array();
  State s;
  if (dim == 2) s.packing = state_from_json<2>(j, "State");
  else s.packing = state_from_json<3>(j, "State");
  return s;
}

// State.read: by extension, as `loosepack convert` reads its input.
State read_state_file(const std::string& path, std::optional<int> dim, std::optional<double> mu,
                      std::optional<double> kt_ratio) {
  if (dim && *dim != 2 && *dim != 3) throw InputError(fmt::format("--dim must be 2 or 3, got {}", *dim));
  if (mu && !(std::isfinite(*mu) && *mu >= 0.0)) throw InputError(fmt::format("--mu must be >= 0, got {}", *mu));
  if (kt_ratio && !(std::isfinite(*kt_ratio) && *kt_ratio >= 0.0))
    throw InputError(fmt::format("--kt-ratio must be >= 0, got {}", *kt_ratio));
  const FileFormat in = file_format_of(path, "input");
  if (in == FileFormat::LammpsDump)
    throw InputError(fmt::format("input {}: LAMMPS dumps are written, not read (known inputs: "
                                 ".json, .data, .lmp, .xyz, .extxyz)",
                                 path));
  State s;
  if (in == FileFormat::State) {
    const auto state = read_json_file(path);
    const int d = read_state_dimension(state, path);
    if (dim && *dim != d) throw InputError(fmt::format("--dim {}: {} is a {}D state", *dim, path, d));
    if (d == 2) s.packing = state_from_json<2>(state, path);
    else s.packing = state_from_json<3>(state, path);
  } else {
    const ImportedScene scene = in == FileFormat::LammpsData ? read_lammps_data(path, dim) : read_extended_xyz(path, dim);
    if (scene.dim == 2) s.packing = to_packing<2>(scene);
    else s.packing = to_packing<3>(scene);
  }
  visit(s, [&](auto& p) {
    if (mu) p.mu = *mu;
    if (kt_ratio) p.kt = *kt_ratio * p.kn;
    if (!p.frictional()) p.springs.clear();
  });
  return s;
}

// ---- Callback points: the GIL taken back briefly, Ctrl-C checked, the caller's function run.

void check_signals() {
  py::gil_scoped_acquire gil;
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
}

// ---- Size distributions: dist and diameters as the CLI's --dist and --diameters.

struct SizeArgs {
  std::string spec = "default";  // the config's size_distribution
  std::optional<std::vector<double>> listed;  // diameters given as an array
  std::optional<long long> count;             // of a file or an array
};

SizeArgs size_args(const std::string& dist, const py::object& diameters, bool allow_array) {
  SizeArgs a;
  a.spec = dist;
  if (diameters.is_none()) return a;
  if (dist != "default") throw InputError("--dist and --diameters exclude each other: give one");
  if (py::isinstance<py::str>(diameters) || py::hasattr(diameters, "__fspath__")) {
    const std::string path = py::module_::import("os").attr("fspath")(diameters).cast<std::string>();
    a.count = static_cast<long long>(read_diameters_file(path).size());
    a.spec = "file:" + fs::absolute(path).lexically_normal().string();
    return a;
  }
  if (!allow_array)
    throw InputError("diameters: give the path of a file of diameters; for an array, pass "
                     "start=random_state(..., diameters=array)");
  const auto array = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(diameters);
  if (!array || array.ndim() != 1)
    throw InputError("diameters must be a path or a one-dimensional array of diameters");
  const auto d = array.unchecked<1>();
  a.listed.emplace();
  for (py::ssize_t i = 0; i < d.shape(0); ++i) {
    if (!(std::isfinite(d(i)) && d(i) > 0.0))
      throw InputError(fmt::format("diameters[{}] is {}, expected a finite number > 0", i, d(i)));
    a.listed->push_back(d(i));
  }
  a.count = static_cast<long long>(a.listed->size());
  a.spec = "given";
  return a;
}

// n of a call: the count of its diameters, which n, when given, must equal.
long long particle_count_of(std::optional<long long> n, const SizeArgs& sizes) {
  if (sizes.count && n && *n != *sizes.count)
    throw InputError(fmt::format("diameters holds {} diameters, but n is {}", *sizes.count, *n));
  return sizes.count ? *sizes.count : n.value_or(1024);
}

// ---- relax

py::tuple relax(const State& state, const std::string& minimiser, double tol, double abs_tol, long max_evals,
                double max_move, const std::string& friction_solver, std::optional<double> phi,
                double unjammed_energy) {
  RelaxSettings settings;
  settings.minimiser = minimiser;
  settings.friction_solver = friction_solver;
  settings.options.tol = tol;
  settings.options.abs_tol = abs_tol;
  settings.options.max_force_evals = max_evals;
  settings.options.max_step = max_move;
  settings.phi = phi;
  settings.unjammed_energy = unjammed_energy;
  settings.validated_method();
  State out = state;
  std::optional<py::error_already_set> interrupted;
  RelaxOutcome outcome;
  {
    py::gil_scoped_release release;
    // Ctrl-C is looked for every 256 iterations; a pending one stops the minimiser cleanly
    // (StoppedByCallback) and is raised once it has returned.
    const minimise::Callback stop = [&interrupted](const minimise::Progress& p) {
      if (p.iteration % 256 != 0) return true;
      try {
        check_signals();
      } catch (py::error_already_set& e) {
        interrupted.emplace(std::move(e));
        return false;
      }
      return true;
    };
    outcome = visit(out, [&](auto& p) { return relax_state(p, settings, stop); });
  }
  if (interrupted) throw std::move(*interrupted);
  return py::make_tuple(py::cast(std::move(out)), to_python(relax_report_json(outcome, settings)));
}

// ---- decompress

// The columns of trace.csv, and with moduli those of moduli.csv (NaN where a state has none).
py::dict trace_arrays(const std::vector<TraceRow>& trace, const std::vector<StateModuli>& moduli) {
  const auto n = static_cast<py::ssize_t>(trace.size());
  py::array_t<std::int64_t> step(n), contacts(n), rattlers(n), iterations(n), force_evals(n);
  py::array_t<double> phi(n), pressure(n), energy(n), z(n), sliding(n), residual(n), seconds(n);
  for (py::ssize_t k = 0; k < n; ++k) {
    const TraceRow& r = trace[static_cast<std::size_t>(k)];
    step.mutable_at(k) = r.step;
    phi.mutable_at(k) = r.measures.phi;
    pressure.mutable_at(k) = r.measures.pressure;
    energy.mutable_at(k) = r.measures.energy_per_particle;
    z.mutable_at(k) = r.measures.z;
    contacts.mutable_at(k) = r.measures.contacts;
    rattlers.mutable_at(k) = r.measures.rattlers;
    sliding.mutable_at(k) = r.measures.sliding_fraction;
    residual.mutable_at(k) = r.measures.max_residual;
    iterations.mutable_at(k) = r.iterations;
    force_evals.mutable_at(k) = r.force_evals;
    seconds.mutable_at(k) = r.seconds;
  }
  py::dict d;
  d["step"] = step;
  d["phi"] = phi;
  d["pressure"] = pressure;
  d["energy_per_particle"] = energy;
  d["z"] = z;
  d["contacts"] = contacts;
  d["rattlers"] = rattlers;
  d["sliding_fraction"] = sliding;
  d["max_residual"] = residual;
  d["iterations"] = iterations;
  d["force_evals"] = force_evals;
  d["seconds"] = seconds;
  if (moduli.empty()) return d;
  const auto column = [&](std::optional<double> StateModuli::*field) {
    py::array_t<double> a(n);
    for (py::ssize_t k = 0; k < n; ++k)
      a.mutable_at(k) = (moduli[static_cast<std::size_t>(k)].*field).value_or(std::nan(""));
    return a;
  };
  d["bulk_modulus"] = column(&StateModuli::bulk);
  d["shear_modulus"] = column(&StateModuli::shear);
  d["bulk_modulus_affine"] = column(&StateModuli::bulk_affine);
  d["shear_modulus_affine"] = column(&StateModuli::shear_affine);
  py::array_t<double> moduli_seconds(n);
  for (py::ssize_t k = 0; k < n; ++k) moduli_seconds.mutable_at(k) = moduli[static_cast<std::size_t>(k)].seconds;
  d["moduli_seconds"] = moduli_seconds;
  return d;
}

template <int D>
py::dict step_dict(const DecompressionProgress<D>& p) {
  const TraceRow& r = p.trace.back();
  py::dict d;
  d["step"] = r.step;
  d["phi"] = r.measures.phi;
  d["pressure"] = r.measures.pressure;
  d["energy_per_particle"] = r.measures.energy_per_particle;
  d["z"] = r.measures.z;
  d["contacts"] = r.measures.contacts;
  d["rattlers"] = r.measures.rattlers;
  d["sliding_fraction"] = r.measures.sliding_fraction;
  d["max_residual"] = r.measures.max_residual;
  d["iterations"] = r.iterations;
  d["force_evals"] = r.force_evals;
  d["seconds"] = r.seconds;
  d["trials"] = p.trials;
  d["total_force_evals"] = p.force_evals;
  d["step_size"] = p.step_size;
  return d;
}

template <int D>
py::tuple run_decompression(const DecompressionConfig& config, std::optional<Packing<D>> start,
                            const std::optional<fs::path>& dir, const py::object& progress_fn) {
  nlohmann::json summary;
  DecompressionProgress<D> progress;
  {
    py::gil_scoped_release release;
    // Each accepted state: Ctrl-C checked, progress(step) called; an exception stops the run.
    const auto accepted = [&](const DecompressionProgress<D>& p) {
      py::gil_scoped_acquire gil;
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      if (!progress_fn.is_none()) progress_fn(step_dict(p));
    };
    const CompressionCallback on_step = [](const PackingMeasures&, const minimise::Summary&, long) {
      check_signals();
    };
    const QuenchCallback on_quench = [](const md::Progress&, const md::Summary*) { check_signals(); };
    try {
      progress = start ? prepare_decompression<D>(config, std::move(*start), on_step, on_quench)
                       : prepare_decompression<D>(config, on_step, on_quench);
    } catch (const PreparationUnconverged<D>& e) {
      if (!dir) throw;
      // Kept for inspection, as the CLI keeps it.
      const fs::path unconverged = *dir / "unconverged_preparation.json";
      write_packing_state(unconverged, e.state);
      throw RunError(fmt::format("{}; its state is in {}", e.what(), unconverged.string()));
    }
    if (dir) {
      write_checkpoint(*dir, config, progress);
      write_accepted_states(*dir, progress);
    }
    accepted(progress);
    DecompressionHooks<D> hooks;
    hooks.after_step = [&](const DecompressionProgress<D>& p, const TrialReport& trial) {
      if (dir) {
        write_checkpoint(*dir, config, p);
        if (trial.outcome == TrialOutcome::Accepted) write_accepted_states(*dir, p);
      }
      if (trial.outcome == TrialOutcome::Accepted) accepted(p);
      else check_signals();
    };
    continue_decompression(config, progress, hooks);
    summary = final_summary(config, progress);
    if (dir) write_final_outputs(*dir, progress, summary);
  }
  return py::make_tuple(to_python(summary), trace_arrays(progress.trace, progress.moduli));
}

py::tuple decompress(std::optional<int> dim, std::optional<long long> n, double mu, py::int_ seed,
                     std::optional<double> phi_init, const std::string& prep, const std::string& prep_relaxation,
                     const std::string& history, std::optional<std::string> minimiser, double kt_ratio,
                     double tol, std::optional<long> max_evals, std::optional<long> stall_window,
                     std::optional<long> commit_interval, std::optional<std::string> friction_solver,
                     double max_step, double prep_step, long prep_max_evals, std::optional<double> resolution,
                     std::optional<double> md_time_step, double md_restitution, double md_drag,
                     double md_kinetic_tol, double md_residual_tol, long md_max_steps,
                     std::optional<std::string> out, py::object progress, std::optional<State> start,
                     const std::string& dist, const py::object& diameters, bool moduli) {
  if (seed.cast<py::object>() < py::int_(0) || seed.cast<py::object>() > py::int_(UINT64_MAX))
    throw InputError(fmt::format("--seed: expected a whole number in [0, 2^64 - 1], got '{}'",
                                 py::str(seed).cast<std::string>()));
  DecompressionConfig c;
  const SizeArgs sizes = size_args(dist, diameters, false);
  if (start) {
    const int d = start->dim();
    const int size = visit(*start, [](const auto& p) { return p.size(); });
    if (dim && *dim != d) throw InputError(fmt::format("dim {}: the start is a {}D state", *dim, d));
    if (n && *n != size) throw InputError(fmt::format("n {}: the start has {} particles", *n, size));
    if (dist != "default" || !diameters.is_none())
      throw InputError("dist and diameters: a start brings its own diameters");
    dim = d;
    n = size;
  }
  c.dim = dim.value_or(3);
  c.size_distribution = start ? "given" : sizes.spec;
  const long long count = particle_count_of(n, sizes);
  if (count < 2) throw InputError(fmt::format("n must be at least 2, got {}", count));
  if (count > max_particles)
    throw InputError(fmt::format("n must be at most {} (int indices of the neighbour list), got {}",
                                 max_particles, count));
  c.n = static_cast<int>(count);
  c.mu = mu;
  c.seed = seed.cast<std::uint64_t>();
  c.prep = prep;
  c.prep_relaxation = prep_relaxation;
  c.history = history;
  c.kt_ratio = kt_ratio;
  c.moduli = moduli;
  c.minimiser.tol = tol;
  c.max_step = max_step;
  c.prep_step = prep_step;
  c.prep_max_evals = prep_max_evals;
  c.md.restitution = md_restitution;
  c.md.drag = md_drag;
  c.md.kinetic_tol = md_kinetic_tol;
  c.md.residual_tol = md_residual_tol;
  c.md.max_steps = md_max_steps;
  if (md_time_step) c.md.time_step = *md_time_step;
  if (max_evals) c.minimiser.max_force_evals = *max_evals;
  if (stall_window) c.minimiser.stall_window = *stall_window;
  if (commit_interval) c.commit_interval = *commit_interval;
  if (friction_solver) c.friction_solver = *friction_solver;
  if (resolution) c.resolution = *resolution;
  if (phi_init) c.phi_init = *phi_init;
  GivenSettings given;
  if (minimiser) given.minimiser = decompression_minimiser(*minimiser);
  given.phi_init = phi_init.has_value() || start.has_value();
  given.resolution = resolution.has_value();
  given.max_evals = max_evals.has_value();
  given.stall_window = stall_window.has_value();
  given.commit_interval = commit_interval.has_value();
  given.friction_solver = friction_solver.has_value();
  if (start && !phi_init) c.phi_init = visit(*start, [](const auto& p) { return packing_fraction(p); });
  apply_setting_defaults(c, given);
  std::string why;
  if (!c.is_valid(&why)) throw InputError(why);
  require_decompression_resources(c);
  if (!start) start_diameters(c);  // refused before the output folder is made

  std::optional<fs::path> dir;
  if (out) {
    dir = fs::path(*out);
    if (fs::exists(*dir / "checkpoint.json"))
      throw InputError(fmt::format("--out {} already holds a run: continue it with --resume {} "
                                   "or choose another folder", dir->string(), dir->string()));
    std::error_code ec;
    fs::create_directories(*dir, ec);
    if (ec || !fs::is_directory(*dir))
      throw InputError(fmt::format("--out {}: cannot create that folder: {}", dir->string(),
                                   ec ? ec.message() : "not a folder"));
    write_file_atomically(*dir / "run.json", config_to_json(c).dump(2) + "\n");
  }
  // The start with the call's material constants, as random_start gives them.
  const auto prepared = [&](auto p) {
    if (c.phi_init != packing_fraction(p)) scale_to_packing_fraction(p, c.phi_init);
    p.mu = c.mu;
    p.kt = c.kt_ratio * p.kn;
    p.springs.clear();
    return p;
  };
  if (c.dim == 2) {
    std::optional<Packing<2>> s;
    if (start) s = prepared(std::get<Packing<2>>(start->packing));
    return run_decompression<2>(c, std::move(s), dir, progress);
  }
  std::optional<Packing<3>> s;
  if (start) s = prepared(std::get<Packing<3>>(start->packing));
  return run_decompression<3>(c, std::move(s), dir, progress);
}

// ---- analyse

py::object analyse(const State& state, double rank_tol, double zero_tol) {
  if (!std::isfinite(rank_tol)) throw InputError(fmt::format("--rank-tol: expected a finite number, got '{}'", rank_tol));
  if (!(zero_tol > 0.0)) throw InputError(fmt::format("--zero-tol: value must be positive, got {}", zero_tol));
  rigidity::RigidityOptions options;
  options.rank_tolerance = rank_tol;
  options.zero_eigenvalue = zero_tol;
  nlohmann::json report;
  {
    py::gil_scoped_release release;
    report = visit(state, [&](const auto& p) { return rigidity::to_json(rigidity::analyse_rigidity(p, options)); });
  }
  return to_python(report);
}

}  // namespace

PYBIND11_MODULE(_loosepack, m) {
  m.doc() = "loosepack: jammed packings of frictional soft spheres (3D) and discs (2D).";
  m.attr("__version__") = LOOSEPACK_VERSION;
  m.attr("commit") = LOOSEPACK_COMMIT;
  parallel::set_threads(parallel::available_threads());  // as the command line

  py::register_exception_translator([](std::exception_ptr e) {
    try {
      if (e) std::rethrow_exception(e);
    } catch (const InputError& x) {
      PyErr_SetString(PyExc_ValueError, x.what());
    } catch (const RunError& x) {
      PyErr_SetString(PyExc_RuntimeError, x.what());
    }
  });

  py::class_<State>(m, "State", R"(A packing: periodic box of side L, particle diameters and positions, the
material constants mu, kn, kt and the committed contact springs (what a loosepack-state/1
file holds).

State(positions, diameters, box, mu=0.0, kn=1.0, kt=1.0, shear=0.0)
  positions  N x D array (D = 2 or 3), wrapped into the box
  diameters  N values
  box        side L of the square or cubic box
  shear      Lees-Edwards shear, the tilt xy over L: the images across the y faces are
             displaced along x by shear * L; |shear| <= 0.5
  mu         friction coefficient (0: frictionless, no springs)
  kn, kt     normal and tangential stiffness
The values are checked as a state file's are (ValueError naming the bad one).

positions, diameters, springs and spring_pairs are numpy views of the state's own memory
(positions writable, the others read-only); they keep the state alive.)")
      .def(py::init(&state_from_arrays), py::arg("positions"), py::arg("diameters"), py::arg("box"),
           py::arg("mu") = 0.0, py::arg("kn") = 1.0, py::arg("kt") = 1.0, py::arg("shear") = 0.0)
      .def_static("read", &read_state_file, py::arg("path"), py::arg("dim") = py::none(), py::arg("mu") = py::none(),
                  py::arg("kt_ratio") = py::none(),
                  R"(State.read(path, dim=None, mu=None, kt_ratio=None) -> State

Read a state by the extension of path, as `loosepack convert` does: .json
(loosepack-state/1), .data or .lmp (LAMMPS data, atom_style sphere), .xyz or .extxyz
(extended XYZ).
  dim       dimension of an input that does not state it (default: inferred)
  mu        friction coefficient (default: the state's; 0 for other inputs)
  kt_ratio  k_t / k_n (default: the state's; 1 for other inputs))")
      .def(
          "write",
          [](const State& s, const std::string& path) {
            const FileFormat format = file_format_of(path, "output");
            visit(s, [&](const auto& p) { write_state_as(path, format, p); });
          },
          py::arg("path"),
          R"(write(path)

Write the state atomically, the format by the extension: .json, .data/.lmp (LAMMPS data),
.xyz/.extxyz (extended XYZ) or .dump (a LAMMPS dump frame).)")
      .def(
          "to_json",
          [](const State& s) { return to_python(visit(s, [](const auto& p) { return packing_state_json(p); })); },
          "The state as the dict of its state file, with contacts, forces and pressure measured.")
      .def(
          "copy", [](const State& s) { return State(s); }, "A copy that owns its own arrays.")
      .def_property_readonly("dim", &State::dim, "Dimension, 2 or 3.")
      .def_property_readonly("n", [](const State& s) { return visit(s, [](const auto& p) { return p.size(); }); },
                             "Number of particles.")
      .def_property_readonly("phi",
                             [](const State& s) { return visit(s, [](const auto& p) { return packing_fraction(p); }); },
                             "Packing fraction: particle volume over box volume.")
      .def_property_readonly("box", [](const State& s) { return visit(s, [](const auto& p) { return p.box.side; }); },
                             "Side L of the periodic box.")
      .def_property_readonly("shear", [](const State& s) { return visit(s, [](const auto& p) { return p.box.shear; }); },
                             "Lees-Edwards shear, tilt xy over L: the images across the y faces are displaced "
                             "along x by shear * L (0: unsheared).")
      .def_property_readonly("mu", [](const State& s) { return visit(s, [](const auto& p) { return p.mu; }); },
                             "Friction coefficient.")
      .def_property_readonly("kn", [](const State& s) { return visit(s, [](const auto& p) { return p.kn; }); },
                             "Normal stiffness k_n.")
      .def_property_readonly("kt", [](const State& s) { return visit(s, [](const auto& p) { return p.kt; }); },
                             "Tangential stiffness k_t.")
      .def_property_readonly(
          "positions", [](py::object self) { return positions_view(self.cast<State&>(), self); },
          "N x D positions, wrapped into the box: a writable view of the state's memory.")
      .def_property_readonly(
          "diameters", [](py::object self) { return diameters_view(self.cast<State&>(), self); },
          "N diameters: a read-only view.")
      .def_property_readonly(
          "springs", [](py::object self) { return springs_view(self.cast<State&>(), self, false); },
          "M x D committed tangential springs xi, one per contact of spring_pairs (read-only view; "
          "empty for a frictionless state).")
      .def_property_readonly(
          "spring_pairs", [](py::object self) { return springs_view(self.cast<State&>(), self, true); },
          "M x 2 int32 particle indices i < j of the contacts that carry springs (read-only view).")
      .def("__repr__", [](const State& s) {
        return visit(s, [](const auto& p) {
          return fmt::format("<loosepack.State dim={} n={} phi={:.6f} box={:.6g} mu={:g}>", dim_of<decltype(p)>, p.size(),
                             packing_fraction(p), p.box.side, p.mu);
        });
      });

  m.def(
      "random_state",
      [](int dim, std::optional<long long> n, std::optional<double> phi, py::int_ seed, double mu,
         double kt_ratio, const std::string& dist, const py::object& diameters) {
        if (seed.cast<py::object>() < py::int_(0) || seed.cast<py::object>() > py::int_(UINT64_MAX))
          throw InputError(fmt::format("--seed: expected a whole number in [0, 2^64 - 1], got '{}'",
                                       py::str(seed).cast<std::string>()));
        const SizeArgs sizes = size_args(dist, diameters, true);
        DecompressionConfig c = random_start_config(dim, particle_count_of(n, sizes), phi,
                                                    seed.cast<std::uint64_t>(), mu, kt_ratio);
        c.size_distribution = sizes.spec;
        State s;
        const auto made = [&](auto tag) {
          constexpr int D = decltype(tag)::value;
          if (!sizes.listed) return random_start<D>(c);
          // An array: placed as a file of the same diameters would be.
          require_diameters_fit(*sizes.listed, D, c.phi_init, "diameters");
          auto p = random_packing<D>(*sizes.listed, c.phi_init, c.seed);
          p.mu = c.mu;
          p.kt = c.kt_ratio * p.kn;
          return p;
        };
        if (dim == 2) s.packing = made(std::integral_constant<int, 2>{});
        else s.packing = made(std::integral_constant<int, 3>{});
        return s;
      },
      py::arg("dim") = 3, py::arg("n") = py::none(), py::arg("phi") = py::none(), py::arg("seed") = 1,
      py::arg("mu") = 0.0, py::arg("kt_ratio") = 1.0, py::arg("dist") = "default",
      py::arg("diameters") = py::none(),
      R"(random_state(dim=3, n=None, phi=None, seed=1, mu=0.0, kt_ratio=1.0, dist="default",
             diameters=None) -> State

The random start of a decompression (decompress's scene, seed and phi-init), bit for bit
what `loosepack random` writes.
  dim        Dimension, 2 or 3
  n          Number of particles (default 1024, or the count of diameters)
  phi        Packing fraction (default: decompress's phi-init, 0.65 in 3D, 0.86 in 2D)
  seed       Random seed, as decompress --seed
  mu         Friction coefficient written into the state
  kt_ratio   k_t / k_n written into the state
  dist       Diameters: default (3D d = 1; 2D 50:50 d = 1 and 1.4), mono,
             bidisperse:RATIO[:FRACTION], uniform:MIN:MAX or lognormal:MEAN:SIGMA (mean
             diameter, standard deviation of ln d), drawn from the seed
  diameters  The diameters themselves: a path to a file of them, one a line, or an array
             (excludes dist); positions as from a file of the same diameters)");

  m.def(
      "set_threads",
      [](int count) {
        if (count < 1) throw InputError(fmt::format("threads: expected a whole number >= 1, got {}", count));
        parallel::set_threads(count);
      },
      py::arg("count"),
      R"(set_threads(count) -> None

Threads of every later call (default: every core, as the command line's --threads).
Results are the same bits for any count; systems of fewer than about 4,000 particles
run on one.)");
  m.def("threads", &parallel::threads, "threads() -> int\n\nThreads of the calls, as set by set_threads.");

  m.def("relax", &relax, py::arg("state"), py::arg("minimiser") = "fire", py::arg("tol") = 1e-9,
        py::arg("abs_tol") = 1e-14, py::arg("max_evals") = 2'000'000L, py::arg("max_move") = 0.1,
        py::arg("friction_solver") = "auto", py::arg("phi") = py::none(), py::arg("unjammed_energy") = 0.0,
        R"(relax(state, minimiser="fire", tol=1e-9, abs_tol=1e-14, max_evals=2000000, max_move=0.1,
      friction_solver="auto", phi=None, unjammed_energy=0.0) -> (State, dict)

Relax a state at fixed box (`loosepack minimise`); returns the relaxed state (a new State;
the argument is left as it was) and the report of `loosepack minimise --report`
(termination, converged, iterations, force_evaluations, wall_seconds, max_residual, ...).
A run that does not converge is reported so (report["converged"] is False), not raised.
  minimiser        fire, cg, lbfgs (NLopt), lbfgs-lean, newton or damped (also fire2006)
  friction_solver  With friction: auto, coulomb (the minimiser on the Coulomb-law force) or
                   passes (outer passes on the incremental potential of frozen slip limits);
                   auto is passes for cg, lbfgs and newton, coulomb otherwise
  tol              Max force relative to the mean normal force
  abs_tol          Absolute floor of the max force
  max_evals        Force evaluations allowed
  max_move         Largest displacement of one particle in one minimiser step (lengths)
  phi              First rescale the state affinely to this packing fraction (a strain step:
                   springs as committed)
  unjammed_energy  Stop once the energy per particle falls below this (k_n d^2): the state
                   unjams; reported as unjammed
Releases the GIL; Ctrl-C stops the minimiser and raises KeyboardInterrupt.)");

  m.def("decompress", &decompress, py::kw_only(), py::arg("dim") = py::none(), py::arg("n") = py::none(),
        py::arg("mu") = 0.0, py::arg("seed") = 1, py::arg("phi_init") = py::none(), py::arg("prep") = "frictionless",
        py::arg("prep_relaxation") = "md", py::arg("history") = "static", py::arg("minimiser") = py::none(),
        py::arg("kt_ratio") = 1.0, py::arg("tol") = 1e-9, py::arg("max_evals") = py::none(),
        py::arg("stall_window") = py::none(), py::arg("commit_interval") = py::none(),
        py::arg("friction_solver") = py::none(), py::arg("max_step") = 5e-3, py::arg("prep_step") = 5e-3,
        py::arg("prep_max_evals") = 20'000L, py::arg("resolution") = py::none(), py::arg("md_time_step") = py::none(),
        py::arg("md_restitution") = 0.0, py::arg("md_drag") = 1e-3, py::arg("md_kinetic_tol") = 1e-6,
        py::arg("md_residual_tol") = 1e-3, py::arg("md_max_steps") = 2'000'000L, py::arg("out") = py::none(),
        py::arg("progress") = py::none(), py::arg("start") = py::none(), py::arg("dist") = "default",
        py::arg("diameters") = py::none(), py::arg("moduli") = false,
        R"(decompress(*, dim=3, n=1024, mu=0.0, seed=1, phi_init=None, prep="frictionless",
           prep_relaxation="md", history="static", minimiser=None, kt_ratio=1.0, tol=1e-9,
           max_evals=None, stall_window=None, commit_interval=None, friction_solver=None,
           max_step=5e-3, prep_step=5e-3, prep_max_evals=20000, resolution=None,
           md_time_step=None, md_restitution=0.0, md_drag=1e-3, md_kinetic_tol=1e-6,
           md_residual_tol=1e-3, md_max_steps=2000000, out=None, progress=None, start=None,
           dist="default", diameters=None, moduli=False)
  -> (summary, trace)

Find the jamming point of a random packing by decompression (`loosepack decompress`).
Returns the summary (the dict of summary.json, rigidity included) and the trace (a dict of
numpy arrays, the columns of trace.csv). A run that ends unbracketed has
summary["converged"] False; a preparation that fails raises RuntimeError.
  dim              Dimension, 2 or 3 (default 3, or the start's)
  n                Number of particles (default 1024, or the start's, or the count of
                   diameters)
  mu               Friction coefficient
  seed             Random seed of the initial positions
  dist             Diameters of the random start: default (3D d = 1; 2D 50:50 d = 1 and
                   1.4), mono, bidisperse:RATIO[:FRACTION], uniform:MIN:MAX or
                   lognormal:MEAN:SIGMA (mean diameter, standard deviation of ln d)
  diameters        Path to a file of the start's diameters, one a line (excludes dist);
                   for an array, pass start=random_state(..., diameters=array)
  phi_init         Packing fraction of the over-compressed start (default 0.65 in 3D, 0.86
                   in 2D; with start, the start's)
  prep             Preparation: frictionless (the random start relaxed without friction),
                   frictional (compressed with friction from phi_init - 0.15) or quench (the
                   random start relaxed with friction on)
  prep_relaxation  How prep quench relaxes: md (damped granular MD, then balanced by the
                   minimiser) or minimiser
  md_time_step     Quench MD time step (default: 0.03 of the stability bound 2 / omega_max
                   of one contact)
  md_restitution   Quench MD normal restitution e_n in [0, 1] (0: critical damping)
  md_drag          Quench MD viscous drag rate gamma_v (sqrt(k_n / m))
  md_kinetic_tol   Quench MD ends once its kinetic energy is below this fraction of the
                   elastic energy...
  md_residual_tol  ...and this max force over the mean normal force
  md_max_steps     Quench MD step budget
  history          Contact history: static, reset=K or none
  minimiser        Minimiser of every relaxation: fire, cg, lbfgs, lbfgs-lean or newton (default: fire
                   without friction, cg in passes with it)
  kt_ratio         Tangential over normal stiffness k_t / k_n
  tol              Max force relative to the mean normal force at convergence
  max_evals        Force evaluations allowed per minimisation (default 2000000; 500000
                   with friction)
  stall_window     Iterations without a new lowest residual before a minimisation stalls
                   (default 200000; 50000 with friction)
  commit_interval  With friction: commit the springs every K evaluations of a relaxation
                   and go on from there (default 50000; 0: only at the end of each step)
  friction_solver  With friction: passes (outer passes of the minimiser on the incremental
                   potential of frozen slip limits; the default except for minimiser fire)
                   or coulomb (the minimiser on the Coulomb-law force; fire only)
  max_step         Largest decompression step in phi
  prep_step        Step in phi of the frictional preparation's compression
  prep_max_evals   Force evaluations allowed per intermediate relaxation of the frictional
                   preparation (its compression rate)
  resolution       Smallest decompression step in phi (default 1e-6; 1e-5 with friction)
  out              Output folder: the CLI's files (run.json, checkpoint.json, trace.csv,
                   jammed.json, summary.json, force distributions), each written atomically;
                   an interrupted run can be continued with `loosepack decompress --resume`
  progress         Called as progress(step) with a dict per accepted state (the trace row,
                   trials, total_force_evals, step_size); an exception it raises stops the
                   run and propagates
  start            A State to start from instead of the random one (its positions,
                   diameters and box; mu and kt_ratio of this call; rescaled to phi_init if
                   given); the summary's size_distribution is then "given")
  moduli           Frictionless runs: also the elastic constants of every accepted state,
                   as `loosepack decompress --moduli` (moduli.csv in out): the trace gains
                   bulk_modulus, shear_modulus, bulk_modulus_affine, shear_modulus_affine
                   (NaN where a state has none) and moduli_seconds
Releases the GIL; Ctrl-C (checked at each trial and preparation step) stops the run and
raises KeyboardInterrupt.)");

  m.def("analyse", &analyse, py::arg("state"), py::arg("rank_tol") = -1.0, py::arg("zero_tol") = 1e-10,
        R"(analyse(state, rank_tol=-1.0, zero_tol=1e-10) -> dict

Rigidity of a state (`loosepack analyse --json`): rattlers, constraints, rank, floppy and
zero modes, isostatic count, excess and verdict, as a dict.
  rank_tol  SPQR rank tolerance (negative: SPQR's default)
  zero_tol  Hessian eigenvalues below this times max(k_n, k_t) count as zero
Releases the GIL while it runs.)");
}
