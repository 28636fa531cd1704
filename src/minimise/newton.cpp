#include "loosepack/minimise/newton.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "loosepack/energy/incremental_hessian.hpp"
#include "loosepack/minimise/fire.hpp"
#include "loosepack/rigidity/dof_map.hpp"
#include "loosepack/rigidity/hessian.hpp"
#include "loosepack/rigidity/suitesparse.hpp"

namespace loosepack::minimise {

namespace {

// The contact network at x, in the layout stiffness_matrix reads.
template <int D>
rigidity::ContactNetwork<D> network_at(System<D, NoTangential>& system, const Eigen::VectorXd& x) {
  rigidity::ContactNetwork<D> net;
  net.particles = system.particles();
  for (const auto& c : system.contacts(x)) {
    rigidity::NetworkContact<D> nc;
    nc.i = c.i;
    nc.j = c.j;
    nc.normal = c.normal;
    nc.distance = c.distance;
    nc.normal_force = c.normal_force;
    net.contacts.push_back(nc);
  }
  return net;
}

// Removes the mean of every Cartesian component of the positions: the global translations
// are exact zero modes, and a shifted solve would amplify the round-off of F along them by
// 1 / lambda.
template <int D>
void remove_translation(Eigen::VectorXd& dx, int particles) {
  auto blocks = Eigen::Map<Eigen::Matrix<double, D, Eigen::Dynamic>>(dx.data(), D, particles);
  const Eigen::Matrix<double, D, 1> mean = blocks.rowwise().mean();
  blocks.colwise() -= mean;
}

// H + lambda I still indefinite at this lambda (relative to the largest column sum) is
// negative curvature that FIRE is handed. Below it the shift alone deals with it: a
// rattler's last weak contact near a minimum (-f_n / r, a few 1e-9 of the scale) would
// otherwise hand a polish from 1e-6 to FIRE (s2d_086: a 400-evaluation reference polish
// ending at 8e-9).
constexpr double negative_curvature_shift = 1e-8;

// Newton's method on any system with a Hessian: hessian_at(x) gives H = -dF/dx. Energy
// changes are measured with the system's anchor where it has one (frictionless) and from
// the totals otherwise, where the fall of |F| decides near the minimum.
template <int D, class P, class HessianAt>
Summary newton_run(P& system, Eigen::VectorXd& x, const Options& o, const Callback& cb,
                   HessianAt&& hessian_at) {
  detail::Monitor mon(Method::Newton, o, cb);
  const Eigen::Index n = x.size();
  if (system.size() != n) throw std::invalid_argument("newton: x and problem differ in size");

  Eigen::VectorXd f(n), f_trial(n), x_trial(n), dx(n);
  detail::Measure cur;
  if (auto ended = detail::start_run(system, x, f, mon, cur)) return *ended;

  rigidity::SuiteSparse ss;
  double best = cur.residual();
  int without_progress = 0;
  long handovers = 0;
  const auto done = [&](Termination t) {
    Summary s = mon.finish(t, cur);
    s.fire_handovers = handovers;
    return s;
  };
  for (;;) {
    if (!mon.budget_left()) return done(Termination::BudgetExhausted);
    const rigidity::SparseMatrix h = hessian_at(x);
    // Gershgorin: H + lambda I is positive definite for lambda above the largest absolute
    // column sum (H is symmetric).
    double scale = 1e-300;
    for (Eigen::Index c = 0; c < h.outerSize(); ++c) {
      double sum = 0.0;
      for (rigidity::SparseMatrix::InnerIterator it(h, c); it; ++it) sum += std::abs(it.value());
      scale = std::max(scale, sum);
    }
    const double f_norm = f.norm();
    const double e_start = cur.energy;
    if constexpr (AnchoredEnergy<P>) system.set_energy_anchor(x);
    bool accepted = false;
    bool lowered = false;  // the accepted step lowered the energy by a tenth of F.dx at least
    bool negative_curvature = false;
    // Levenberg-style: a shift that gives no acceptable step within a few halvings is raised
    // a hundredfold, which shortens the step along soft modes (a particle held by contacts
    // about to open) far more than along stiff ones. Near lambda = scale the step is a
    // scaled steepest descent, the last resort.
    for (double lambda = o.newton_shift * scale; !accepted && lambda <= 10.0 * scale && mon.budget_left();) {
      const rigidity::Factor factor = ss.factor(h, -lambda, rigidity::Factor::Kind::Cholesky);
      if (!factor.ok()) {  // indefinite (prestress) or singular to round-off
        if (lambda >= negative_curvature_shift * scale && handovers < o.newton_fire_handovers) {
          negative_curvature = true;
          break;
        }
        lambda *= 10.0;
        continue;
      }
      factor.solve(f.data(), dx.data());
      remove_translation<D>(dx, system.particles());
      const double largest = system.max_block_norm(dx);
      if (largest > o.max_step) dx *= o.max_step / largest;
      // F.dx > 0: dx is downhill since H + lambda I is positive definite.
      const double slope = f.dot(dx);
      double a = 1.0;
      for (int k = 0; k <= o.newton_max_backtracks && mon.budget_left(); ++k, a *= 0.5) {
        x_trial = x + a * dx;
        mon.count_eval();
        const double e_trial = system.evaluate(x_trial, f_trial);
        if (!detail::all_finite(e_trial, f_trial)) continue;
        double de = e_trial - e_start;
        if constexpr (AnchoredEnergy<P>) de = system.energy_change();
        if (de <= -o.cg_armijo * a * slope || f_trial.norm() < (1.0 - 1e-4 * a) * f_norm) {
          x.swap(x_trial);
          f.swap(f_trial);
          cur = detail::measure(system, e_trial, f);
          accepted = true;
          // Without an anchor an energy change within round-off of the total says nothing.
          lowered = de <= -0.1 * a * slope &&
                    (AnchoredEnergy<P> || de < -1e-12 * std::abs(e_start));
          break;
        }
      }
      lambda *= 100.0;
    }
    if constexpr (AnchoredEnergy<P>) system.clear_energy_anchor();
    if (negative_curvature) {
      // FIRE descends through it; its callback sees the evaluations of the whole run.
      ++handovers;
      Options fo = o;
      fo.max_force_evals = std::min(o.newton_fire_evals, o.max_force_evals - mon.force_evals());
      const long before = mon.force_evals();
      const Callback fire_cb = cb ? Callback([&cb, before](const Progress& p) {
        Progress total = p;
        total.force_evals += before;
        return cb(total);
      })
                                  : Callback{};
      const Summary fs = fire(system, x, fo, fire_cb);
      mon.count_evals(fs.force_evals);
      mon.count_eval();
      const double e = system.evaluate(x, f);
      cur = detail::measure(system, e, f);
      if (!detail::all_finite(e, f)) return done(Termination::Diverged);
      if (mon.converged(cur)) return done(Termination::Converged);
      best = std::min(best, cur.residual());
      without_progress = 0;
      continue;
    }
    if (!accepted) {
      // Leave the system's last evaluation at x, as the other minimisers do.
      mon.count_eval();
      const double e = system.evaluate(x, f);
      cur = detail::measure(system, e, f);
      if (!mon.budget_left() && !mon.converged(cur)) return done(Termination::BudgetExhausted);
      return done(mon.converged(cur) ? Termination::Converged : Termination::LineSearchFailed);
    }
    if (auto t = mon.end_iteration(cur)) return done(*t);
    // Newton steps halve the residual, or far from the minimum at least lower the energy
    // measurably, until the round-off of the forces: past that they only shuffle noise.
    if (cur.residual() < 0.5 * best || lowered) {
      best = std::min(best, cur.residual());
      without_progress = 0;
    } else if (++without_progress >= o.newton_stall_steps) {
      return done(Termination::Stalled);
    }
  }
}

}  // namespace

template <int D>
Summary newton(System<D, NoTangential>& system, Eigen::VectorXd& x, const Options& o,
               const Callback& cb) {
  const auto dofs = rigidity::DofMap<D>::full(system.particles(), false);
  return newton_run<D>(system, x, o, cb, [&](const Eigen::VectorXd& at) {
    return rigidity::stiffness_matrix(network_at(system, at), dofs);
  });
}

template <int D>
Summary newton(System<D, SpringTangential>& system, Eigen::VectorXd& x, const Options& o,
               const Callback& cb) {
  return newton_run<D>(system, x, o, cb,
                       [&](const Eigen::VectorXd& at) { return incremental_hessian(system, at); });
}

template Summary newton<2>(System<2, NoTangential>&, Eigen::VectorXd&, const Options&, const Callback&);
template Summary newton<3>(System<3, NoTangential>&, Eigen::VectorXd&, const Options&, const Callback&);
template Summary newton<2>(System<2, SpringTangential>&, Eigen::VectorXd&, const Options&, const Callback&);
template Summary newton<3>(System<3, SpringTangential>&, Eigen::VectorXd&, const Options&, const Callback&);

}  // namespace loosepack::minimise
