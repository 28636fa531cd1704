#pragma once
// Damped dynamics (the heavy-ball method): semi-implicit Euler for unit masses with a
// constant viscous damping, v <- (1 - gamma dt) v + dt F, x <- x + dt v, and no velocity
// resets. It uses forces only, like FIRE. Where the slip law makes the force field
// non-conservative, FIRE can stall: a small self-excited oscillation somewhere in the
// packing keeps turning F.v negative, and each reset throws away the momentum along the
// soft directions that sliding contacts leave (stiffness ~ mu f_n / |xi|). A constant
// damping removes the oscillation and keeps that momentum.
#include <stdexcept>

#include <Eigen/Core>

#include "loosepack/minimise/options.hpp"

namespace loosepack::minimise {

// Minimises from x (in/out) with the shared stopping rule, budget and stall window. On
// return x is the last evaluated state, or on divergence the last state with finite energy
// and force.
template <Problem P>
Summary damped(P& problem, Eigen::VectorXd& x, const Options& o, const Callback& cb = {}) {
  detail::Monitor mon(Method::Damped, o, cb);
  const Eigen::Index n = x.size();
  if (static_cast<Eigen::Index>(problem.size()) != n)
    throw std::invalid_argument("damped: x and problem differ in size");

  Eigen::VectorXd f(n);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd dx(n);
  Eigen::VectorXd x_prev(n);

  detail::Measure cur;
  if (auto ended = detail::start_run(problem, x, f, mon, cur)) return *ended;

  const double dt = o.damped_dt;
  const double keep = 1.0 - o.damped_gamma * dt;
  for (;;) {
    if (!mon.budget_left()) return mon.finish(Termination::BudgetExhausted, cur);
    x_prev = x;
    v = keep * v + dt * f;
    dx.noalias() = dt * v;
    if (detail::cap_move(problem, dx, o.max_step)) v = dx / dt;  // the velocity of the move made
    x += dx;
    if (auto ended = detail::end_move(problem, x, x_prev, f, mon, cur)) return *ended;
  }
}

}  // namespace loosepack::minimise
