#pragma once
// L-BFGS of the project's own (Nocedal, Math. Comp. 35, 773, 1980: the two-loop recursion)
// with the line search of the CG, which works on the directional derivative of the force
// rather than on energy differences. Its vector work is the recursion's 4 m passes over
// contiguous storage, against NLopt's (lbfgs_nlopt.hpp), whose own bookkeeping costs more
// than the force at large N; NLopt's stays as the peer.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <Eigen/Core>

#include "loosepack/core/parallel.hpp"
#include "loosepack/minimise/cg.hpp"
#include "loosepack/minimise/options.hpp"

namespace loosepack::minimise {

// Minimises from x (in/out). On return x is the last accepted state; the summary describes
// that state.
template <Problem P>
Summary lbfgs_lean(P& problem, Eigen::VectorXd& x, const Options& o, const Callback& cb = {}) {
  detail::Monitor mon(Method::LbfgsLean, o, cb);
  const Eigen::Index n = x.size();
  if (static_cast<Eigen::Index>(problem.size()) != n)
    throw std::invalid_argument("lbfgs-lean: x and problem differ in size");

  const int m = std::max(1, o.lbfgs_memory);
  // Pairs s = x_{k+1} - x_k and y = F_k - F_{k+1} (the change of the gradient) in a ring of
  // m columns, the newest at `newest`, with s.y and y.y.
  Eigen::MatrixXd s(n, m), y(n, m);
  std::vector<double> rho(static_cast<std::size_t>(m)), yy(static_cast<std::size_t>(m)),
      alpha(static_cast<std::size_t>(m));
  int stored = 0, newest = -1;

  Eigen::VectorXd f(n), f0(n), f_lo(n), h(n), x0(n);
  detail::Measure cur;
  if (auto ended = detail::start_run(problem, x, f, mon, cur)) return *ended;

  // The line search's curvature condition: loose, as L-BFGS's unit step is usually good.
  Options line = o;
  line.cg_curvature = o.lbfgs_curvature;

  // h = H F by the two-loop recursion with H_0 = gamma I, gamma = s.y / y.y of the newest
  // pair (Eigen's vectorised passes, 4 per stored pair). Returns h.F.
  const auto direction = [&]() {
    const auto back = [&](int k) { return (newest + m - k) % m; };  // the k-th newest pair
    parallel::each(n, [&](auto seg) { seg(h) = seg(f); });
    for (int k = 0; k < stored; ++k) {
      const int c = back(k);
      alpha[c] = rho[c] * parallel::dot(s.col(c), h);
      parallel::each(n, [&](auto seg) { seg(h).noalias() -= alpha[c] * seg(y.col(c)); });
    }
    const double gamma = 1.0 / (rho[newest] * yy[newest]);
    parallel::each(n, [&](auto seg) { seg(h) *= gamma; });
    for (int k = stored - 1; k >= 0; --k) {
      const int c = back(k);
      const double beta = alpha[c] - rho[c] * parallel::dot(y.col(c), h);
      parallel::each(n, [&](auto seg) { seg(h).noalias() += beta * seg(s.col(c)); });
    }
    return parallel::dot(h, f);
  };

  bool steepest_next = true;
  for (;;) {
    bool steepest = steepest_next || stored == 0;
    double g0 = 0.0;
    if (!steepest) {
      g0 = direction();
      if (!(g0 > 0.0)) steepest = true;  // not downhill: the memory misleads
    }
    if (steepest) {
      parallel::each(n, [&](auto seg) { seg(h) = seg(f); });
      g0 = parallel::squared_norm(f);
      stored = 0;
    }
    steepest_next = false;

    parallel::each(n, [&](auto seg) {
      seg(x0) = seg(x);
      seg(f0) = seg(f);
    });
    // The unit step, or less where it would move a particle further than max_step; along the
    // force, which has no scale, max_step itself.
    const double cap = o.max_step / problem.max_block_norm(h);
    const double a = steepest ? cap : std::min(1.0, cap);
    if (!(a > 0.0 && std::isfinite(a))) return mon.finish(Termination::LineSearchFailed, cur);

    const detail::LineResult r = detail::cg_line_search(problem, mon, line, x0, f0, cur, h, g0, a, x, f, f_lo);
    bool retry = false;
    if (auto ended = detail::after_line_search(r, steepest, mon, &retry)) return *ended;
    if (retry) {
      steepest_next = true;  // forget the memory and try along the force
      continue;
    }
    cur = r.at;
    // The new pair, kept only with positive curvature (s.y > 0), as BFGS needs.
    const int next = (newest + 1) % m;
    parallel::each(n, [&](auto seg) {
      seg(s.col(next)) = seg(x) - seg(x0);
      seg(y.col(next)) = seg(f0) - seg(f);
    });
    const double sy = parallel::dot(s.col(next), y.col(next));
    const double yy_next = parallel::squared_norm(y.col(next));
    if (sy > 0.0 && std::isfinite(sy) && yy_next > 0.0) {
      rho[next] = 1.0 / sy;
      yy[next] = yy_next;
      newest = next;
      stored = std::min(stored + 1, m);
    } else if (stored == m) {
      stored = m - 1;  // the oldest pair, in column next, was overwritten
    }
    if (auto t = mon.end_iteration(cur)) return mon.finish(*t, cur);
  }
}

}  // namespace loosepack::minimise
