// The Newton polisher and the FIRE 2006 preset: on packings, both dimensions.
#include <cmath>

#include <catch2/catch.hpp>

#include "loosepack/core/errors.hpp"
#include "loosepack/energy/system.hpp"
#include "loosepack/minimise/minimise.hpp"

namespace lm = loosepack::minimise;
using loosepack::Packing;
using loosepack::System;

namespace {

template <int D>
Packing<D> small_packing(int n, double phi, std::uint64_t seed) {
  return loosepack::random_packing<D>(loosepack::default_diameters<D>(n), phi, seed);
}

// FIRE to tol, then Newton as far as the round-off allows.
template <int D>
lm::Summary polish(System<D>& system, Eigen::VectorXd& x, double from, long* newton_steps_below) {
  lm::Options fo;
  fo.tol = from;
  REQUIRE(lm::fire(system, x, fo).converged());
  lm::Options no;
  no.tol = 1e-14;
  no.abs_tol = 0.0;
  long steps = 0;
  bool below = false;
  const lm::Summary s = lm::newton<D>(system, x, no, [&](const lm::Progress& p) {
    if (!below) ++steps;
    below = below || p.residual < 1e-11;
    return true;
  });
  *newton_steps_below = below ? steps : -1;
  return s;
}

}  // namespace

TEMPLATE_TEST_CASE_SIG("Newton takes a relaxed packing from 1e-6 to the round-off in a few steps",
                       "[minimise][newton]", ((int D), D), 2, 3) {
  auto p = small_packing<D>(D == 2 ? 256 : 512, D == 2 ? 0.9 : 0.7, 4);
  System<D> system(p);
  Eigen::VectorXd x = System<D>::coordinates_of(p);
  long steps = 0;
  const lm::Summary s = polish<D>(system, x, 1e-6, &steps);
  INFO(s.brief_report());
  // Quadratic convergence: 1e-6 -> 1e-11 within 4 steps; the floor of the forces' round-off
  // (about 1e-15 absolute, coordinates of order L) lies near 1e-13 relative here.
  CHECK(steps >= 1);
  CHECK(steps <= 4);
  CHECK(s.max_residual < 1e-11);
  CHECK((s.termination == lm::Termination::Stalled || s.converged()));
  // The summary describes x.
  Eigen::VectorXd f;
  system.evaluate(x, f);
  CHECK(system.max_block_norm(f) == Approx(s.max_force).epsilon(1e-12));
}

TEMPLATE_TEST_CASE_SIG("Newton from huge overlaps stays finite and lowers the energy",
                       "[minimise][newton]", ((int D), D), 2, 3) {
  auto p = small_packing<D>(64, D == 2 ? 1.0 : 0.9, 9);
  p.positions[1] = p.positions[0] + loosepack::Vec<D>::Constant(1e-9);
  System<D> system(p);
  Eigen::VectorXd x = System<D>::coordinates_of(p);
  Eigen::VectorXd f;
  const double e0 = system.evaluate(x, f);
  lm::Options o;
  o.max_force_evals = 20'000;
  const lm::Summary s = lm::minimise(lm::Method::Newton, system, x, o);
  INFO(s.brief_report());
  CHECK(s.method == lm::Method::Newton);
  CHECK(s.converged());
  CHECK(std::isfinite(s.energy));
  CHECK(s.energy < e0);
}

TEST_CASE("Newton hands negative curvature to FIRE and resumes from its end", "[minimise][newton]") {
  // A compressed straight chain of discs wrapping the periodic box: every contact has
  // transverse stiffness -f_n / r, so H has negative curvature along the chain's buckling.
  // One disc nudged off the line is pushed further off; Newton's step heads back to the line.
  Packing<2> p;
  const int n = 8;
  const double spacing = 0.95;
  p.box.side = n * spacing;
  for (int i = 0; i < n; ++i) {
    p.diameters.push_back(1.0);
    p.positions.push_back(loosepack::Vec<2>(0.5 * spacing + i * spacing, 0.5 * p.box.side));
  }
  System<2> line(p);
  Eigen::VectorXd f;
  const double e_line = line.evaluate(System<2>::coordinates_of(p), f);
  REQUIRE(e_line > 0.0);
  p.positions[3][1] += 1e-3;
  System<2> system(p);
  Eigen::VectorXd x = System<2>::coordinates_of(p);
  lm::Options o;
  o.max_force_evals = 100'000;
  long last_evals = 0;
  bool monotonic = true;
  const lm::Summary s = lm::newton<2>(system, x, o, [&](const lm::Progress& pr) {
    monotonic = monotonic && pr.force_evals >= last_evals;
    last_evals = pr.force_evals;
    return true;
  });
  INFO(s.brief_report());
  CHECK(s.fire_handovers >= 1);
  CHECK(s.converged());
  // The chain buckled: far below the energy of the straight line it started next to.
  CHECK(s.energy < 1e-3 * e_line);
  CHECK(monotonic);
  CHECK_THAT(s.brief_report(), Catch::Contains("handovers to FIRE on negative curvature"));
  // Without handovers the shifted Newton steps end elsewhere or take longer: the count is
  // what the option allows.
  lm::Options none = o;
  none.newton_fire_handovers = 0;
  Eigen::VectorXd y = System<2>::coordinates_of(p);
  System<2> again(p);
  CHECK(lm::newton<2>(again, y, none).fire_handovers == 0);
}

// A problem with no Hessian: one free coordinate in a harmonic well.
struct Well {
  Eigen::Index size() const { return 1; }
  double evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& f) {
    f.resize(1);
    f[0] = -x[0];
    return 0.5 * x[0] * x[0];
  }
  double max_block_norm(const Eigen::VectorXd& v) const { return std::abs(v[0]); }
  double force_scale() const { return 1.0; }
};

TEST_CASE("Newton is refused on a problem that is not a packing", "[minimise][newton]") {
  Well well;
  Eigen::VectorXd x = Eigen::VectorXd::Constant(1, 0.5);
  CHECK_THROWS_AS(lm::minimise(lm::Method::Newton, well, x, lm::Options{}), loosepack::InputError);
  CHECK(lm::minimise(lm::Method::Fire, well, x, lm::Options{}).converged());
}

TEMPLATE_TEST_CASE_SIG("FIRE 2006 relaxes packings along another path than FIRE 2.0",
                       "[minimise]", ((int D), D), 2, 3) {
  const lm::Options o = lm::fire_2006(lm::Options{});
  REQUIRE(o.is_valid(nullptr));
  CHECK_FALSE(o.fire_half_step_back);
  CHECK(o.fire_n_delay == 5);
  CHECK(o.fire_alpha0 == 0.1);
  const auto p = small_packing<D>(128, D == 2 ? 0.9 : 0.7, 5);
  auto relax = [&p](lm::Method m) {
    System<D> system(p);
    Eigen::VectorXd x = System<D>::coordinates_of(p);
    return lm::minimise(m, system, x, lm::Options{});
  };
  const lm::Summary a = relax(lm::Method::Fire2006);
  const lm::Summary b = relax(lm::Method::Fire);
  INFO(a.brief_report());
  CHECK(a.method == lm::Method::Fire2006);
  CHECK(a.converged());
  CHECK(b.converged());
  CHECK(a.force_evals != b.force_evals);  // the preset is really in use
  for (lm::Method m : {lm::Method::Fire2006, lm::Method::Newton})
    CHECK(lm::parse_method(lm::to_string(m)) == m);
}
