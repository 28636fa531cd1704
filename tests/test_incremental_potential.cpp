// The incremental potential Pi of a strain step (DESIGN.md section 2): the force loop's force
// is minus its gradient and the Hessian of energy/incremental_hessian.hpp its second
// derivative, by finite differences, with sticking, sliding, transported and spring-less
// contacts and rotations, in 2D and 3D.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

#include "loosepack/analysis/rattlers.hpp"
#include "loosepack/contact/incremental_potential.hpp"
#include "loosepack/energy/incremental_hessian.hpp"
#include "loosepack/energy/system.hpp"
#include "loosepack/minimise/frictional.hpp"
#include "loosepack/minimise/minimise.hpp"
#include "test_helpers.hpp"

namespace loosepack {
namespace {

template <int D>
using Friction = System<D, SpringTangential>;

// A compressed random packing at the start of a strain step, its contacts carrying springs
// in their tangent planes of up to twice the Coulomb limit (some slide at once) and a few
// carrying none; and coordinates moved from it by translations and rotations of order
// `move`, so that the tangent planes have turned.
template <int D>
struct Step {
  Packing<D> packing;
  Eigen::VectorXd x;
};

template <int D>
Step<D> loaded_step(double mu, double move, std::uint64_t seed) {
  Step<D> s;
  s.packing = test::random_scene<D>(D == 2 ? 40 : 48, D == 2 ? 0.88 : 0.68, seed);
  s.packing.mu = mu;
  s.packing.kt = 0.8;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  {
    Friction<D> bare(s.packing);
    const auto contacts = bare.contacts(Friction<D>::coordinates_of(s.packing));
    REQUIRE(contacts.size() > static_cast<std::size_t>(s.packing.size()));
    int k = 0;
    for (const auto& c : contacts) {
      if (++k % 7 == 0) continue;  // left without a listed spring: zero
      Vec<D> t;
      for (int d = 0; d < D; ++d) t[d] = uniform(rng);
      t -= t.dot(c.normal) * c.normal;
      const double length = std::abs(uniform(rng)) * 2.0 * mu * c.normal_force / s.packing.kt;
      s.packing.springs.push_back({c.i, c.j, Vec<D>(t.normalized() * length)});
    }
  }
  s.x = Friction<D>::coordinates_of(s.packing);
  for (Eigen::Index k = 0; k < s.x.size(); ++k) s.x[k] += move * uniform(rng);
  return s;
}

// Central differences of the energy the system returns, against its force.
template <int D>
double worst_gradient_error(Friction<D>& system, const Eigen::VectorXd& x, double h) {
  Eigen::VectorXd f, unused;
  system.evaluate(x, f);
  double worst = 0.0, largest = 0.0;
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    Eigen::VectorXd plus = x, minus = x;
    plus[k] += h;
    minus[k] -= h;
    const double fd = -(system.evaluate(plus, unused) - system.evaluate(minus, unused)) / (2.0 * h);
    worst = std::max(worst, std::abs(fd - f[k]));
    largest = std::max(largest, std::abs(f[k]));
  }
  return worst / largest;
}

}  // namespace

TEMPLATE_TEST_CASE_SIG("the frictional force is minus the gradient of the incremental potential "
                       "with frozen slip limits",
                       "[friction][potential]", ((int D), D), 2, 3) {
  for (double mu : {0.1, 1.0}) {
    INFO("mu " << mu);
    Step<D> s = loaded_step<D>(mu, 2e-3, 7);
    Friction<D> system(s.packing);
    system.freeze_limits(Friction<D>::coordinates_of(s.packing));
    Eigen::VectorXd f;
    system.evaluate(s.x, f);
    const auto contacts = system.contacts(s.x);
    // The scene has what the test is about: sliding and sticking contacts, turned planes.
    const long sliding = system.sliding_contacts();
    CHECK(sliding > 0);
    CHECK(sliding < static_cast<long>(contacts.size()) - 3);
    CHECK(worst_gradient_error<D>(system, s.x, 1e-7) < 1e-6);
  }
}

TEMPLATE_TEST_CASE_SIG("one contact's reference gradient is the force loop's, and the derivative "
                       "of its potential",
                       "[friction][potential]", ((int D), D), 2, 3) {
  Step<D> s = loaded_step<D>(0.5, 2e-3, 11);
  Friction<D> system(s.packing);
  system.freeze_limits(Friction<D>::coordinates_of(s.packing));
  Eigen::VectorXd f;
  const double pi = system.evaluate(s.x, f);
  constexpr int R = rotation_dofs<D>;
  const int n = s.packing.size();
  // The per-contact reference, summed over the contacts.
  Eigen::VectorXd g = Eigen::VectorXd::Zero(f.size());
  double energy = 0.0;
  StepContactParameters<D> c;
  c.kn = system.kn();
  c.kt = system.kt();
  for (const auto& sc : system.step_contacts(s.x)) {
    c.spring0 = sc.spring0;
    c.sprung = sc.sprung;
    c.reach = sc.reach;
    c.limit = sc.limit;
    Vec<D> g_s;
    Rot<D> g_w;
    double e = 0.0;
    step_contact_gradient<D, double>(sc.separation, sc.displacement, sc.rotation, c, g_s, g_w, e);
    energy += e;
    g.template segment<D>(D * sc.i) += g_s;
    g.template segment<D>(D * sc.j) -= g_s;
    g.template segment<R>(D * n + R * sc.i) += g_w;
    g.template segment<R>(D * n + R * sc.j) += g_w;
    // Its own finite differences in s.
    for (int k = 0; k < D; ++k) {
      const double h = 1e-7;
      Vec<D> r_plus = sc.separation, r_minus = sc.separation, u_plus = sc.displacement,
             u_minus = sc.displacement;
      r_plus[k] += h, u_plus[k] += h, r_minus[k] -= h, u_minus[k] -= h;
      Vec<D> unused_s;
      Rot<D> unused_w;
      double e_plus = 0.0, e_minus = 0.0;
      step_contact_gradient<D, double>(r_plus, u_plus, sc.rotation, c, unused_s, unused_w, e_plus);
      step_contact_gradient<D, double>(r_minus, u_minus, sc.rotation, c, unused_s, unused_w, e_minus);
      CHECK((e_plus - e_minus) / (2.0 * h) == Approx(g_s[k]).margin(1e-9));
    }
  }
  CHECK(energy == Approx(pi).epsilon(1e-12));
  CHECK((g + f).norm() <= 1e-12 * f.norm());
}

TEMPLATE_TEST_CASE_SIG("the Hessian of the incremental potential is minus the derivative of the "
                       "force, sliding contacts included",
                       "[friction][potential]", ((int D), D), 2, 3) {
  Step<D> s = loaded_step<D>(0.5, 2e-3, 5);
  Friction<D> system(s.packing);
  system.freeze_limits(Friction<D>::coordinates_of(s.packing));
  Eigen::VectorXd f;
  system.evaluate(s.x, f);
  REQUIRE(system.sliding_contacts() > 0);
  const Eigen::MatrixXd h = Eigen::MatrixXd(incremental_hessian<D>(system, s.x));
  CHECK((h - h.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * h.cwiseAbs().maxCoeff());
  const double step = 1e-7;
  double worst = 0.0;
  Eigen::VectorXd f_plus, f_minus;
  for (Eigen::Index k = 0; k < s.x.size(); ++k) {
    Eigen::VectorXd plus = s.x, minus = s.x;
    plus[k] += step;
    minus[k] -= step;
    system.evaluate(plus, f_plus);
    system.evaluate(minus, f_minus);
    const Eigen::VectorXd column = -(f_plus - f_minus) / (2.0 * step);
    worst = std::max(worst, (column - h.col(k)).cwiseAbs().maxCoeff());
  }
  CHECK(worst <= 1e-6 * h.cwiseAbs().maxCoeff());
}

namespace {

// A random packing relaxed without friction, then given friction mu: it balances with
// every spring at zero.
template <int D>
Packing<D> jammed_with_friction(double mu, std::uint64_t seed) {
  Packing<D> p = test::random_scene<D>(D == 2 ? 40 : 48, D == 2 ? 0.88 : 0.68, seed);
  System<D> frictionless(p);
  Eigen::VectorXd x = System<D>::coordinates_of(p);
  REQUIRE(minimise::minimise(minimise::Method::Fire, frictionless, x, minimise::Options{}).converged());
  frictionless.store_positions(x, p);
  p.mu = mu;
  p.kt = 0.8;
  return p;
}

}  // namespace

TEMPLATE_TEST_CASE_SIG("outer passes relax a strained frictional packing with FIRE, CG and "
                       "lbfgs-lean, balanced under the Coulomb law",
                       "[friction][potential]", ((int D), D), 2, 3) {
  using minimise::Method;
  for (double mu : {0.1, 1.0}) {
    // Two decompression steps of a jammed packing: the second starts from loaded springs.
    Packing<D> start = jammed_with_friction<D>(mu, 3);
    minimise::Options o;
    o.max_force_evals = 200'000;
    scale_to_packing_fraction(start, packing_fraction(start) - 2e-3);
    REQUIRE(minimise::relax_frictional(Method::Cg, start, o).converged());
    scale_to_packing_fraction(start, packing_fraction(start) - 2e-3);
    for (Method m : {Method::Fire, Method::Cg, Method::LbfgsLean}) {
      INFO("mu " << mu << ", " << minimise::to_string(m));
      Packing<D> p = start;
      const minimise::Summary summary = minimise::relax_frictional(m, p, o);
      INFO(summary.brief_report());
      CHECK(summary.converged());
      CHECK(summary.outer_passes >= 1);
      test::check_frictional_state(p, o);
    }
  }
}

TEMPLATE_TEST_CASE_SIG("Newton's residual falls quadratically on a small sticking packing",
                       "[friction][potential]", ((int D), D), 2, 3) {
  Packing<D> p = jammed_with_friction<D>(10.0, 9);
  minimise::Options o;
  // A small strain: Newton from there, on Pi of the step.
  scale_to_packing_fraction(p, packing_fraction(p) - 1e-4);
  Friction<D> system(p);
  Eigen::VectorXd x = Friction<D>::coordinates_of(p);
  system.freeze_limits(x);
  std::vector<double> residuals;
  Eigen::VectorXd f;
  system.evaluate(x, f);
  residuals.push_back(system.max_block_norm(f) / system.force_scale());
  o.tol = 1e-14;
  const auto summary = minimise::newton<D>(system, x, o, [&](const minimise::Progress& p) {
    residuals.push_back(p.residual);
    return true;
  });
  for (std::size_t k = 0; k < residuals.size(); ++k)
    std::printf("newton %dD step %zu: residual %.3e\n", D, k, residuals[k]);
  CHECK(system.sliding_contacts() == 0);
  REQUIRE(residuals.size() >= 3);
  CHECK(residuals.back() < 1e-12);
  // Quadratic: each step above round-off squares the residual, within a constant.
  int quadratic = 0;
  for (std::size_t k = 1; k < residuals.size(); ++k)
    if (residuals[k - 1] < 1e-3 && residuals[k] > 1e-13) {
      CHECK(residuals[k] <= 1e3 * residuals[k - 1] * residuals[k - 1]);
      ++quadratic;
    }
  CHECK(quadratic >= 1);
  (void)summary;
}


TEMPLATE_TEST_CASE_SIG("an unfinished frictional relaxation reports the state it leaves, and its "
                       "callback counts the evaluations of every pass",
                       "[friction][potential]", ((int D), D), 2, 3) {
  Packing<D> p = jammed_with_friction<D>(1.0, 3);  // as in the test above
  scale_to_packing_fraction(p, packing_fraction(p) - 2e-3);
  minimise::Options o;
  REQUIRE(minimise::relax_frictional(minimise::Method::Cg, p, o).converged());
  scale_to_packing_fraction(p, packing_fraction(p) - 2e-3);
  o.max_force_evals = 40;  // a few passes, then out of budget within one
  long last_seen = 0;
  bool monotone = true;
  const minimise::Summary s =
      minimise::relax_frictional(minimise::Method::Cg, p, o, [&](const minimise::Progress& pr) {
        monotone = monotone && pr.force_evals >= last_seen;
        last_seen = pr.force_evals;
        return true;
      });
  INFO(s.brief_report());
  REQUIRE_FALSE(s.converged());
  CHECK(monotone);
  CHECK(last_seen <= s.force_evals);
  CHECK(last_seen > s.force_evals / 2);  // not the count of the last pass alone
  Friction<D> committed(p);
  Eigen::VectorXd f;
  committed.evaluate(Friction<D>::coordinates_of(p), f);
  CHECK(s.max_residual == Approx(committed.max_block_norm(f) / committed.force_scale()).epsilon(1e-12));
}

TEMPLATE_TEST_CASE_SIG("translating a packing moves its forces by less than the round-off floor",
                       "[friction][potential]", ((int D), D), 2, 3) {
  for (const double mu : {0.0, 0.5}) {
    Packing<D> p = test::random_scene<D>(1024, D == 2 ? 0.86 : 0.65, 7);
    p.mu = mu;
    Friction<D> system(p);
    const Eigen::VectorXd x = Friction<D>::coordinates_of(p);
    Eigen::VectorXd f0, f1;
    system.evaluate(x, f0);
    double noise = 0.0;
    for (const double shift : {0.1234567, 3.3, 0.7777777}) {
      Eigen::VectorXd moved = x;
      moved.head(D * p.size()).array() += shift;
      system.evaluate(moved, f1);
      noise = std::max(noise, system.max_block_norm(f1 - f0));
    }
    INFO("mu " << mu << ": noise " << noise << ", floor " << system.force_floor());
    CHECK(noise > 0.0);  // the round-off is there to be bounded
    CHECK(noise <= system.force_floor());
  }
}


// A packing balanced by Newton, whose last step lands at the round-off of its forces, seen
// from other origins: its max force is round-off alone there, and the floor must lie above
// it, or a minimiser asked for less burns its whole budget.
TEMPLATE_TEST_CASE_SIG("a packing balanced by Newton stays under the round-off floor when translated",
                       "[friction][potential]", ((int D), D), 2, 3) {
  const std::uint64_t seed = GENERATE(7, 8);
  Packing<D> p = test::random_scene<D>(1024, D == 2 ? 0.86 : 0.65, seed);
  using Frictionless = System<D, NoTangential>;
  minimise::Options o;
  o.tol = 1e-300;  // only the floor ends the runs
  o.abs_tol = 0.0;
  {
    Frictionless system(p);
    Eigen::VectorXd x = Frictionless::coordinates_of(p);
    o.tol = 1e-9;  // Newton then starts inside the basin
    REQUIRE(minimise::minimise(minimise::Method::Cg, system, x, o).converged());
    o.tol = 1e-300;
    const minimise::Summary s = minimise::minimise(minimise::Method::Newton, system, x, o);
    INFO(s.brief_report());
    REQUIRE(s.converged());
    REQUIRE(s.fire_handovers == 0);  // Newton's own last step
    system.store_state(x, p);
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, p.box.side);
  double largest = 0.0, floor = 0.0;
  for (int k = 0; k < 8; ++k) {
    Vec<D> shift;
    for (int d = 0; d < D; ++d) shift[d] = uniform(rng);
    Packing<D> moved = p;
    for (auto& x : moved.positions) x = moved.box.wrap(Vec<D>(x + shift));
    Frictionless system(moved);
    Eigen::VectorXd f;
    system.evaluate(Frictionless::coordinates_of(moved), f);
    largest = std::max(largest, system.max_block_norm(f));
    floor = system.force_floor();
  }
  INFO("seed " << seed << ": largest max force " << largest << ", floor " << floor);
  CHECK(largest > 0.0);
  CHECK(largest <= floor);
}

TEMPLATE_TEST_CASE_SIG("where the passes stall, FIRE on the Coulomb law continues and the result "
                       "balances under that law",
                       "[friction][potential]", ((int D), D), 2, 3) {
  Packing<D> p = jammed_with_friction<D>(1.0, 3);  // as in the tests above
  scale_to_packing_fraction(p, packing_fraction(p) - 2e-3);
  minimise::Options o;
  o.max_force_evals = 200'000;
  o.friction_max_passes = 1;  // one pass, then the handover
  const minimise::Summary s = minimise::relax_frictional(minimise::Method::Cg, p, o);
  INFO(s.brief_report());
  CHECK(s.converged());
  CHECK(s.coulomb_evals > 0);
  CHECK(s.coulomb_evals < s.force_evals);
  test::check_frictional_state(p, o);
}

}  // namespace loosepack
