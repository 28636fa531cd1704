#pragma once
// Nonlinear conjugate gradients, Polak-Ribiere+ with restarts. The line search works on the
// directional derivative g(a) = F(x + a h).h rather than on energy differences, which lose
// all precision near a minimum, so it stays usable where F is not an exact gradient; the
// energy only has to not rise (Armijo, with a round-off allowance).
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include <Eigen/Core>

#include "loosepack/core/parallel.hpp"
#include "loosepack/minimise/options.hpp"

namespace loosepack::minimise {

namespace detail {

enum class LineOutcome { Accepted, Failed, BudgetExhausted, Diverged };

struct LineResult {
  LineOutcome outcome = LineOutcome::Failed;
  double step = 0.0;
  Measure at;  // the state left in x and f
};

// Searches along x0 + a h from the trial step a for a point with |g(a)| <= cg_curvature g(0)
// (or converged forces) and E(a) <= E(0) - cg_armijo a g(0). Expands while g stays positive,
// then regula falsi (Illinois) on g inside the bracket, or an energy backtrack when the
// bracket's far end raised the energy. If nothing qualifies, the largest step that lowered
// the energy is accepted; with none, x and f are restored to x0, f0 (Failed). f_lo is
// scratch.
template <Problem P>
LineResult cg_line_search(P& problem, Monitor& mon, const Options& o,
                          const Eigen::VectorXd& x0, const Eigen::VectorXd& f0,
                          const Measure& m0, const Eigen::VectorXd& h, double g0, double a,
                          Eigen::VectorXd& x, Eigen::VectorXd& f, Eigen::VectorXd& f_lo) {
  const double e0 = m0.energy;
  // Energies of nearby states agree only to round-off, and near jamming a contact energy
  // k delta^2 / 2 carries the absolute error of delta (~eps L) relative to a tiny delta:
  // a rise below this is noise, and the directional derivative decides.
  const double slack = 1e-9 * std::abs(e0);
  const auto sufficient = [&](double step, double e) {
    return e <= e0 - o.cg_armijo * step * g0 + slack;
  };

  // lo: largest step known to lower the energy with g > 0; hi: a step beyond the minimum.
  double lo = 0.0, g_lo = g0;
  Measure m_lo = m0;
  double prev_lo = 0.0, prev_g = g0;
  double hi = 0.0, e_hi = 0.0;
  bool have_hi = false, hi_by_energy = false;
  // Illinois: halve the retained end's g when the same end is replaced twice running.
  double glo_eff = g0, ghi_eff = 0.0;
  enum class Side { None, Lo, Hi } last = Side::None;

  // Falls back on lo only if it really lowered the energy: a rise within the slack is
  // accepted together with the curvature condition, never alone.
  const auto settle_on_best = [&](LineOutcome outcome) -> LineResult {
    if (lo > 0.0 && m_lo.energy < e0) {
      parallel::each(x.size(), [&](auto s) { s(x).noalias() = s(x0) + lo * s(h); });
      f.swap(f_lo);
      return {outcome == LineOutcome::Failed ? LineOutcome::Accepted : outcome, lo, m_lo};
    }
    x = x0;
    f = f0;
    return {outcome, 0.0, m0};
  };

  for (int k = 0; k < o.cg_max_line_evals; ++k) {
    if (!mon.budget_left()) return settle_on_best(LineOutcome::BudgetExhausted);
    parallel::each(x.size(), [&](auto s) { s(x).noalias() = s(x0) + a * s(h); });
    mon.count_eval();
    const double e = problem.evaluate(x, f);
    if (!all_finite(e, f)) return settle_on_best(LineOutcome::Diverged);
    const Measure m = measure(problem, e, f);
    const double g = parallel::dot(f, h);
    const bool decrease = sufficient(a, e);
    if (decrease && (std::abs(g) <= o.cg_curvature * g0 || mon.converged(m)))
      return {LineOutcome::Accepted, a, m};

    if (!decrease) {
      hi = a;
      e_hi = e;
      have_hi = hi_by_energy = true;
      last = Side::None;
    } else if (g < 0.0) {
      if (last == Side::Hi) glo_eff *= 0.5;
      hi = a;
      ghi_eff = g;
      have_hi = true;
      hi_by_energy = false;
      last = Side::Hi;
    } else {
      if (last == Side::Lo) ghi_eff *= 0.5;
      prev_lo = lo;
      prev_g = g_lo;
      lo = a;
      g_lo = glo_eff = g;
      m_lo = m;
      parallel::each(f.size(), [&](auto s) { s(f_lo) = s(f); });
      last = Side::Lo;
    }

    if (!have_hi) {
      // Still downhill at lo: extrapolate the root of g through the last two points.
      double next = 4.0 * lo;
      if (g_lo < prev_g) next = lo + (lo - prev_lo) * g_lo / (prev_g - g_lo);
      a = std::clamp(next, 1.1 * lo, 10.0 * lo);
    } else {
      const double w = hi - lo;
      if (!(w > 4.0 * std::numeric_limits<double>::epsilon() * hi)) break;
      if (hi_by_energy) {
        // Minimum of the quadratic through E(lo), g(lo) and E(hi).
        const double curv = (e_hi - m_lo.energy + g_lo * w) / (w * w);
        const double s = curv > 0.0 ? g_lo / (2.0 * curv) : 0.5 * w;
        a = lo + std::clamp(s, 0.1 * w, 0.5 * w);
      } else {
        const double s = w * glo_eff / (glo_eff - ghi_eff);
        a = lo + std::clamp(s, 1e-3 * w, (1.0 - 1e-3) * w);
      }
    }
    if (!std::isfinite(a)) break;
  }
  return settle_on_best(LineOutcome::Failed);
}

// What a search-direction method does with a line search's outcome: the run ends on an
// exhausted budget, a divergence or a failed search along the force itself; a failed search
// along another direction sets *retry (to try along the force); an accepted one goes on.
inline std::optional<Summary> after_line_search(const LineResult& r, bool steepest, Monitor& mon,
                                                bool* retry) {
  *retry = false;
  switch (r.outcome) {
    case LineOutcome::BudgetExhausted: return mon.finish(Termination::BudgetExhausted, r.at);
    case LineOutcome::Diverged: return mon.finish(Termination::Diverged, r.at);
    case LineOutcome::Failed:
      if (steepest) return mon.finish(Termination::LineSearchFailed, r.at);
      *retry = true;
      return std::nullopt;
    case LineOutcome::Accepted: return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace detail

// Minimises from x (in/out). On return x is the last accepted state (the line-search start
// when a search fails); the summary describes that state. The problem's last evaluation
// may have been at a rejected trial point.
template <Problem P>
Summary cg(P& problem, Eigen::VectorXd& x, const Options& o, const Callback& cb = {}) {
  detail::Monitor mon(Method::Cg, o, cb);
  const Eigen::Index n = x.size();
  if (static_cast<Eigen::Index>(problem.size()) != n)
    throw std::invalid_argument("cg: x and problem differ in size");

  Eigen::VectorXd f(n), f0(n), f_lo(n), h(n), x0(n);

  detail::Measure cur;
  if (auto ended = detail::start_run(problem, x, f, mon, cur)) return *ended;

  const long restart_every = o.cg_restart > 0 ? o.cg_restart : std::max<long>(n, 1);
  long since_restart = 0;
  bool steepest_next = true;
  double a_prev = 0.0, g0_prev = 0.0;

  for (;;) {
    // f0 still holds the force at the previous search's start: F_old of Polak-Ribiere.
    bool steepest = steepest_next || since_restart >= restart_every;
    if (!steepest) {
      const double ff_old = parallel::squared_norm(f0);
      const double beta =
          ff_old > 0.0 ? std::max(0.0, (parallel::squared_norm(f) - parallel::dot(f, f0)) / ff_old)
                       : 0.0;
      parallel::each(n, [&](auto s) { s(h) = s(f) + beta * s(h); });
      if (!(parallel::dot(h, f) > 0.0)) steepest = true;  // not downhill
    }
    if (steepest) {
      parallel::each(n, [&](auto s) { s(h) = s(f); });
      since_restart = 0;
    }
    ++since_restart;
    steepest_next = false;

    const double g0 = parallel::dot(f, h);
    parallel::each(n, [&](auto s) {
      s(x0) = s(x);
      s(f0) = s(f);
    });

    // The first trial moves the largest block by max_step, or less if the previous step,
    // scaled by the change in slope, suggests so.
    double a = o.max_step / problem.max_block_norm(h);
    if (a_prev > 0.0) a = std::min(a, a_prev * g0_prev / g0);
    if (!(a > 0.0 && std::isfinite(a))) return mon.finish(Termination::LineSearchFailed, cur);

    const detail::LineResult r =
        detail::cg_line_search(problem, mon, o, x0, f0, cur, h, g0, a, x, f, f_lo);
    bool retry = false;
    if (auto ended = detail::after_line_search(r, steepest, mon, &retry)) return *ended;
    if (retry) {
      // A conjugate direction can be poor; retry once along the force itself.
      steepest_next = true;
      a_prev = 0.0;
      continue;
    }
    cur = r.at;
    a_prev = r.step;
    g0_prev = g0;
    if (auto t = mon.end_iteration(cur)) return mon.finish(*t, cur);
  }
}

}  // namespace loosepack::minimise
