#pragma once
// What every minimiser shares: the problem it is given, its options, its stopping rule and
// the summary it returns (DESIGN.md section 4).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <concepts>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "loosepack/core/parallel.hpp"

namespace loosepack::minimise {

// A problem is anything that evaluates an energy and a generalised force (minus the
// gradient where one exists) and measures per-particle blocks of a coordinate vector.
template <class P>
concept Problem = requires(P& p, const P& cp, const Eigen::VectorXd& x, Eigen::VectorXd& f) {
  { cp.size() } -> std::convertible_to<Eigen::Index>;
  // Energy at x; writes the generalised force into f (resized by the caller).
  { p.evaluate(x, f) } -> std::convertible_to<double>;
  // Largest Euclidean norm of one particle's block of v (force, torque/R or displacement).
  { cp.max_block_norm(x) } -> std::convertible_to<double>;
  // Mean contact normal force at the last evaluation: the scale of the stopping rule.
  { cp.force_scale() } -> std::convertible_to<double>;
};

// The round-off floor of a problem's forces (System::force_floor), 0 where it has none.
template <class P>
double force_floor_of(const P& p) {
  if constexpr (requires { { p.force_floor() } -> std::convertible_to<double>; })
    return p.force_floor();
  else
    return 0.0;
}

// A problem that can also measure energy changes precisely: after set_energy_anchor(a),
// energy_change() is E(x) - E(a) of the last evaluation, computed contact by contact from
// the displacements, so that it keeps full relative precision where E(x) - E(a) formed
// from two rounded totals would be noise. Energy-based line searches need this near a
// minimum, where the changes fall below the round-off of the energy itself.
template <class P>
concept AnchoredEnergy = requires(P& p, const P& cp, const Eigen::VectorXd& x) {
  p.set_energy_anchor(x);
  p.clear_energy_anchor();
  { cp.energy_change() } -> std::convertible_to<double>;
};

// Fire2006: FIRE with the original parameters (Bitzek et al., PRL 97, 170201, 2006), see
// fire_2006(). Newton: newton.hpp, on frictionless systems and on Pi of frictional ones. Damped:
// damped dynamics (damped.hpp), which the frictional preparation also uses where FIRE stalls.
// LbfgsLean: L-BFGS of the project's own (lbfgs.hpp); Lbfgs: NLopt's.
enum class Method { Fire, Cg, Lbfgs, Fire2006, Newton, Damped, LbfgsLean };
std::optional<Method> parse_method(std::string_view name);
std::string_view to_string(Method m);

enum class Termination {
  Converged,          // max force below tol x mean normal force (or the absolute floor)
  BudgetExhausted,    // max_force_evals reached first
  Stalled,            // no progress in the residual over stall_window iterations
  LineSearchFailed,   // no step along a downhill direction lowered the energy
  Diverged,           // non-finite energy or force
  StoppedByCallback,  // the caller's progress callback asked to stop
};
std::string_view to_string(Termination t);

struct Options {
  double tol = 1e-9;      // relative to the mean contact normal force
  double abs_tol = 1e-14; // absolute floor on the max force, near round-off of the forces
  long max_force_evals = 2'000'000;
  long stall_window = 200'000;  // iterations without a new best residual before Stalled
  double max_step = 0.1;        // cap on one particle's displacement per step (lengths)

  // FIRE 2.0, Guenole et al., Comput. Mater. Sci. 175, 109584 (2020), table 1.
  double fire_dt0 = 0.05;  // for k_n = 1, unit mass: dt_max = 0.5 stays below the stability limit
  double fire_dt_max_factor = 10.0;
  double fire_dt_min_factor = 0.02;
  int fire_n_delay = 20;
  double fire_f_inc = 1.1;
  double fire_f_dec = 0.5;
  double fire_alpha0 = 0.25;
  double fire_f_alpha = 0.99;
  int fire_n_negative_max = 2000;
  bool fire_initial_delay = true;
  bool fire_half_step_back = true;  // FIRE 2.0's correction on P <= 0; the 2006 FIRE has none

  // Damped dynamics: time step and damping rate for k_n = 1, unit mass. dt is FIRE's dt_max.
  // The preparations FIRE fails at small mu (N = 1024, seed 1) converge with gamma = 3e-2:
  // 3D mu = 0.001 keeps oscillating at 3e-3 and 1e-2; 2D mu = 0.01 converges with all three.
  double damped_dt = 0.5;
  double damped_gamma = 3e-2;

  // Nonlinear CG (Polak-Ribiere+): restart every cg_restart iterations (0: problem size).
  long cg_restart = 0;
  double cg_armijo = 1e-4;     // sufficient decrease
  double cg_curvature = 0.1;   // |F(a).h| <= c |F(0).h| ends the line search
  int cg_max_line_evals = 40;

  // L-BFGS through NLopt; restarted from its best point when NLopt's line search runs into
  // round-off, as long as the previous run made progress.
  int lbfgs_memory = 10;
  int lbfgs_max_restarts = 50;
  // lbfgs-lean's line search: |F(a).h| <= this |F(0).h| (the CG's, cg_curvature, is
  // tighter; L-BFGS's unit step mostly meets a loose one at once).
  double lbfgs_curvature = 0.9;

  // Newton polisher: (H + lambda I) dx = F from lambda = newton_shift x max_j sum_i |H_ij|, raised
  // tenfold while CHOLMOD's Cholesky fails and a hundredfold when newton_max_backtracks
  // halvings of the step find no acceptable point.
  double newton_shift = 1e-12;
  int newton_max_backtracks = 4;
  int newton_stall_steps = 3;  // steps that neither halve the residual nor lower the energy
  // Where H has negative curvature (its Cholesky fails still at a shift of 1e-8 of H's
  // largest column sum),
  // a Newton step heads for the saddle: FIRE takes over for newton_fire_evals evaluations
  // and Newton resumes from its end, at most newton_fire_handovers times per run.
  int newton_fire_handovers = 10;
  long newton_fire_evals = 2000;

  // Frictional relaxations (frictional.hpp): outer passes of minimisation at frozen slip
  // limits, each ended by a commit of the springs, before the run counts as Stalled.
  int friction_max_passes = 1000;

  // True when every option is in range; otherwise names the first bad one in *why.
  bool is_valid(std::string* why) const;
};

struct Progress {
  long iteration = 0;
  long force_evals = 0;
  double energy = 0.0;
  double residual = 0.0;  // max force relative to the mean normal force
};
// Called once per iteration; returning false stops the run (StoppedByCallback).
using Callback = std::function<bool(const Progress&)>;

struct Summary {
  Method method = Method::Fire;
  Termination termination = Termination::BudgetExhausted;
  long iterations = 0;
  long force_evals = 0;
  double energy = 0.0;
  double max_force = 0.0;     // absolute, largest particle block
  double max_residual = 0.0;  // max_force relative to the mean normal force
  double wall_seconds = 0.0;
  // When a stalled run was continued by damped dynamics: the method that stalled and its
  // evaluations (included in force_evals); 0 otherwise.
  Method stalled_method = Method::Fire;
  long stalled_evals = 0;
  // Springs committed within the relaxation (DecompressionConfig::commit_interval); the
  // counts above are those of all its parts.
  long spring_commits = 0;
  // Frictional relaxations: minimisations at frozen slip limits (frictional.hpp); 0 for a
  // single minimisation.
  long outer_passes = 0;
  // Frictional passes: evaluations of FIRE on the Coulomb law where the passes stalled
  // (included in force_evals; minimise/frictional.hpp).
  long coulomb_evals = 0;
  // Newton: stretches handed to FIRE on negative curvature (their evaluations included).
  long fire_handovers = 0;

  bool converged() const { return termination == Termination::Converged; }
  std::string brief_report() const;
};

// FIRE with the parameters of Bitzek et al. (2006): N_min 5, alpha_start 0.1, f_alpha 0.99,
// f_inc 1.1, f_dec 0.5, dt_max 10 dt_0; no dt_min, no initial delay, no half step back (v = 0
// only). The integrator stays semi-implicit Euler (the paper used velocity Verlet).
Options fire_2006(Options o);

// The shared stopping rule of DESIGN.md section 4: the absolute floor is abs_tol or the
// round-off floor of the problem's forces, whichever is larger.
inline double force_bound(double force_scale, const Options& o, double floor = 0.0) {
  return std::max({o.tol * force_scale, o.abs_tol, floor});
}
inline bool force_converged(double max_force, double force_scale, const Options& o,
                            double floor = 0.0) {
  return max_force <= force_bound(force_scale, o, floor);
}
inline double relative_residual(double max_force, double force_scale) {
  return force_scale > 0.0 ? max_force / force_scale : (max_force > 0.0 ? max_force : 0.0);
}

// Bookkeeping shared by the minimisers; not part of the public interface.
namespace detail {

// What is reported about one evaluated state.
struct Measure {
  double energy = 0.0;
  double max_force = 0.0;
  double force_scale = 0.0;
  double force_floor = 0.0;
  double residual() const { return relative_residual(max_force, force_scale); }
};

// Measured right after p.evaluate(), since force_scale() refers to the last evaluation.
template <Problem P>
Measure measure(const P& p, double energy, const Eigen::VectorXd& f) {
  return {energy, static_cast<double>(p.max_block_norm(f)), static_cast<double>(p.force_scale()),
          force_floor_of(p)};
}

inline bool all_finite(double energy, const Eigen::VectorXd& f) {
  return std::isfinite(energy) && parallel::all_finite(f);
}

// Counts evaluations and iterations, applies the stopping rule, the callback and the stall
// window, and fills the Summary. Throws InputError when the options are not valid.
class Monitor {
 public:
  Monitor(Method method, const Options& o, const Callback& cb);

  bool budget_left() const { return evals_ < o_.max_force_evals; }
  void count_eval() { ++evals_; }
  void count_evals(long k) { evals_ += k; }
  long force_evals() const { return evals_; }
  long iterations() const { return iterations_; }
  bool converged(const Measure& m) const {
    return force_converged(m.max_force, m.force_scale, o_, m.force_floor);
  }
  // Sets the reference residual of the stall window from the initial state.
  void start(const Measure& m);
  // Ends one iteration at state m: calls the callback, then applies the stopping rule (which
  // wins over a callback asking to stop), the callback's answer and the stall window.
  std::optional<Termination> end_iteration(const Measure& m);
  Summary finish(Termination t, const Measure& m) const;

 private:
  const Options& o_;
  const Callback& cb_;
  Method method_;
  std::chrono::steady_clock::time_point t0_;
  long evals_ = 0;
  long iterations_ = 0;
  double best_residual_ = 0.0;
  long since_best_ = 0;
};

// The start of a run that follows the force: evaluates x into f and cur. A non-finite or
// already converged start ends the run (its summary is returned); otherwise the stall window
// starts there.
template <Problem P>
std::optional<Summary> start_run(P& problem, const Eigen::VectorXd& x, Eigen::VectorXd& f,
                                 Monitor& mon, Measure& cur) {
  mon.count_eval();
  const double e = problem.evaluate(x, f);
  cur = measure(problem, e, f);
  if (!all_finite(e, f)) return mon.finish(Termination::Diverged, cur);
  if (mon.converged(cur)) return mon.finish(Termination::Converged, cur);
  mon.start(cur);
  return std::nullopt;
}

// Scales the move dx down so that no particle block moves further than max_step; returns
// whether it did.
template <Problem P>
bool cap_move(const P& problem, Eigen::VectorXd& dx, double max_step) {
  const double largest = problem.max_block_norm(dx);
  if (largest <= max_step) return false;
  const double scale = max_step / largest;
  parallel::each(dx.size(), [&](auto s) { s(dx) *= scale; });
  return true;
}

// After a move from x_prev to x: evaluates x into f and cur, and ends the run on a
// non-finite result (x back at x_prev, cur still the last finite state), on the stopping
// rule, on the callback or on the stall window.
template <Problem P>
std::optional<Summary> end_move(P& problem, Eigen::VectorXd& x, const Eigen::VectorXd& x_prev,
                                Eigen::VectorXd& f, Monitor& mon, Measure& cur) {
  mon.count_eval();
  const double e = problem.evaluate(x, f);
  if (!all_finite(e, f)) {
    x = x_prev;
    return mon.finish(Termination::Diverged, cur);
  }
  cur = measure(problem, e, f);
  if (auto t = mon.end_iteration(cur)) return mon.finish(*t, cur);
  return std::nullopt;
}

}  // namespace detail

}  // namespace loosepack::minimise
