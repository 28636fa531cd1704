#pragma once
// FIRE 2.0: Guenole et al., Comput. Mater. Sci. 175, 109584 (2020), algorithm 2 with
// semi-implicit Euler and unit masses. It uses forces only, so it stays valid where the
// force is not the gradient of the energy (the energy is only reported).
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include <Eigen/Core>

#include "loosepack/core/parallel.hpp"
#include "loosepack/minimise/options.hpp"

namespace loosepack::minimise {

// Minimises from x (in/out). On return x is the last evaluated state, or on divergence the
// last state with finite energy and force; the summary describes that state.
template <Problem P>
Summary fire(P& problem, Eigen::VectorXd& x, const Options& o, const Callback& cb = {}) {
  detail::Monitor mon(Method::Fire, o, cb);
  const Eigen::Index n = x.size();
  if (static_cast<Eigen::Index>(problem.size()) != n)
    throw std::invalid_argument("fire: x and problem differ in size");

  Eigen::VectorXd f(n);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(n);  // last move dt v, after the cap
  Eigen::VectorXd x_prev(n);

  detail::Measure cur;
  if (auto ended = detail::start_run(problem, x, f, mon, cur)) return *ended;

  const double dt_max = o.fire_dt_max_factor * o.fire_dt0;
  const double dt_min = o.fire_dt_min_factor * o.fire_dt0;
  double dt = o.fire_dt0;
  double alpha = o.fire_alpha0;
  long n_pos = 0;
  long n_neg = 0;

  for (long it = 0;; ++it) {
    if (!mon.budget_left()) return mon.finish(Termination::BudgetExhausted, cur);
    // x_prev = x and the power F.v in one pass (as the other fused passes below, each
    // block's sums are Eigen's own).
    const double power = parallel::sum_over_blocks(n, [&](Eigen::Index, Eigen::Index begin, Eigen::Index end) {
      const parallel::Segment s{begin, end - begin};
      s(x_prev) = s(x);
      return s(f).dot(s(v));
    });
    if (power > 0.0) {
      n_neg = 0;
      if (++n_pos > o.fire_n_delay) {
        dt = std::min(dt * o.fire_f_inc, dt_max);
        alpha *= o.fire_f_alpha;
      }
    } else {
      n_pos = 0;
      // Uphill for this long: the state is stuck, not converging.
      if (++n_neg > o.fire_n_negative_max) return mon.finish(Termination::Stalled, cur);
      // The initial delay keeps dt from collapsing while v builds up from rest.
      if (!(o.fire_initial_delay && it < o.fire_n_delay)) {
        dt = std::max(dt * o.fire_f_dec, dt_min);
        alpha = o.fire_alpha0;
      }
      // Half the last move back: the state has just overshot the valley floor.
      if (o.fire_half_step_back) parallel::each(n, [&](auto s) { s(x).noalias() -= 0.5 * s(dx); });
      parallel::each(n, [&](auto s) { s(v).setZero(); });
    }

    const auto [ff, vv] = parallel::sums_over_blocks<2>(n, [&](Eigen::Index, Eigen::Index begin, Eigen::Index end) {
      const parallel::Segment s{begin, end - begin};
      s(v).noalias() += dt * s(f);
      return std::array<double, 2>{s(f).squaredNorm(), s(v).squaredNorm()};
    });
    const double f_norm = std::sqrt(ff);
    const double mix = f_norm > 0.0 ? alpha * std::sqrt(vv) / f_norm : 0.0;
    parallel::each(n, [&](auto s) {
      if (f_norm > 0.0) s(v) = (1.0 - alpha) * s(v) + mix * s(f);
      s(dx).noalias() = dt * s(v);
    });
    detail::cap_move(problem, dx, o.max_step);
    parallel::each(n, [&](auto s) { s(x) += s(dx); });
    if (auto ended = detail::end_move(problem, x, x_prev, f, mon, cur)) return *ended;
  }
}

}  // namespace loosepack::minimise
