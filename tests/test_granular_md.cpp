// The damped MD of the quench (md/granular_md.hpp): restitution of a normal bounce, the
// analytic spring-dashpot solution of an oblique frictionless collision, Coulomb's limit
// while a pressed pair slides, energy conservation without dashpots, and bad options.
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "loosepack/core/errors.hpp"
#include "loosepack/energy/system.hpp"
#include "loosepack/md/granular_md.hpp"
#include "loosepack/minimise/minimise.hpp"
#include "test_helpers.hpp"

namespace loosepack {
namespace {

// Two unit spheres (discs) in a large box, a gap apart along x, centred.
template <int D>
Packing<D> pair_at_gap(double gap, double mu) {
  Packing<D> p;
  p.box.side = 20.0;
  p.diameters = {1.0, 1.0};
  Vec<D> a = Vec<D>::Constant(10.0), b = a;
  a[0] -= 0.5 * (1.0 + gap);
  b[0] += 0.5 * (1.0 + gap);
  p.positions = {a, b};
  p.mu = mu;
  return p;
}

// Relative velocity of particle 0 against 1, split along the x axis (the line of centres
// at first touch) and across it.
template <int D>
std::pair<double, Vec<D>> relative_velocity(md::Integrator<D>& m) {
  const Vec<D> vr = m.velocities()[0] - m.velocities()[1];
  Vec<D> across = vr;
  across[0] = 0.0;
  return {vr[0], across};
}

}  // namespace

TEMPLATE_TEST_CASE_SIG("MD: a normal bounce rebounds with the restitution set", "[md]", ((int D), D), 2, 3) {
  for (const double e : {0.5, 0.0}) {
    md::Options o;
    o.restitution = e;
    o.drag = 0.0;
    md::Integrator<D> m(pair_at_gap<D>(0.02, 0.0), o);
    const double v_in = 0.1;
    m.velocities()[0][0] = 0.5 * v_in;
    m.velocities()[1][0] = -0.5 * v_in;
    // Long enough for the bounce at e = 0.5, and fifty times 1 / omega_0 at e = 0.
    const long steps = static_cast<long>(40.0 / m.time_step());
    bool touched = false;
    for (long s = 0; s < steps; ++s) {
      m.step();
      touched = touched || m.measure().contacts > 0;
    }
    REQUIRE(touched);
    const double v_out = -relative_velocity<D>(m).first;  // positive when moving apart
    INFO("e = " << e << ": measured " << v_out / v_in);
    if (e > 0.0) {
      CHECK(m.measure().contacts == 0);
      CHECK(v_out / v_in == Approx(e).margin(0.01));
    } else {
      // Critically damped: the pair comes to rest, the overlap decaying, never rebounding.
      CHECK(std::abs(v_out) < 1e-3 * v_in);
    }
  }
}

TEMPLATE_TEST_CASE_SIG("MD: an oblique frictionless collision follows the spring-dashpot solution",
                       "[md]", ((int D), D), 2, 3) {
  md::Options o;
  o.restitution = 0.5;
  o.drag = 0.0;
  md::Integrator<D> m(pair_at_gap<D>(1e-3, 0.0), o);
  // Slow along the line of centres, so that the normal turns by little during the contact
  // (vt t_c / d, 1 %) and the solution for a fixed normal holds to about that.
  const double vn = 0.02, vt = 0.01;
  m.velocities()[0][0] = 0.5 * vn;
  m.velocities()[1][0] = -0.5 * vn;
  m.velocities()[0][1] = 0.5 * vt;
  m.velocities()[1][1] = -0.5 * vt;
  long first = -1, last = -1;
  Vec<D> n_last = Vec<D>::Zero();
  for (long s = 1; s <= static_cast<long>(400.0 / m.time_step()); ++s) {
    m.step();
    if (m.measure().contacts > 0) {
      if (first < 0) first = s;
      last = s;
      n_last = (m.positions()[0] - m.positions()[1]).normalized();
    }
  }
  REQUIRE(first > 0);
  REQUIRE(last < static_cast<long>(400.0 / m.time_step()));
  // Linear spring-dashpot between m_eff = 1/2: omega_d = sqrt(omega_0^2 - gamma^2 / 4),
  // contact duration pi / omega_d, restitution e along the normal, nothing across it.
  const double omega0 = std::sqrt(2.0), gamma = m.gamma_n();
  const double duration = std::numbers::pi / std::sqrt(omega0 * omega0 - 0.25 * gamma * gamma);
  CHECK((last - first + 1) * m.time_step() == Approx(duration).margin(2.0 * m.time_step()));
  const Vec<D> vr = m.velocities()[0] - m.velocities()[1];
  CHECK(vr.dot(n_last) / vn == Approx(0.5).margin(0.02));
  CHECK((vr - vr.dot(n_last) * n_last).norm() == Approx(vt).epsilon(0.02));
}

TEMPLATE_TEST_CASE_SIG("MD: a pressed pair pushed past its Coulomb limit slides at exactly mu f_n",
                       "[md]", ((int D), D), 2, 3) {
  const double mu = 0.3, load = 0.05;
  md::Options o;
  o.drag = 0.0;
  o.time_step = 1e-3;  // fine enough to follow the slide for the second it lasts
  md::Integrator<D> m(pair_at_gap<D>(-0.05, mu), o);
  // Pressed together along x, pushed apart along y by five times the limit: spinning alone
  // cannot take up the slip (that needs more than 3.5 mu f_n between two spheres).
  m.external_forces()[0] = Vec<D>::Zero();
  m.external_forces()[0][0] = load;
  m.external_forces()[0][1] = 5.0 * mu * load;
  m.external_forces()[1] = -m.external_forces()[0];
  int sliding_steps = 0;
  double worst_excess = 0.0, worst_gap = 0.0;
  for (int s = 0; s < 5000; ++s) {
    m.step();
    const auto contacts = m.contact_forces();
    if (contacts.empty()) break;
    const auto& c = contacts.front();
    const double limit = mu * std::abs(c.normal);
    worst_excess = std::max(worst_excess, c.tangential.norm() / limit - 1.0);
    if (s >= 1000) {  // past the loading of the spring (about 450 steps)
      ++sliding_steps;
      worst_gap = std::max(worst_gap, std::abs(c.tangential.norm() / limit - 1.0));
    }
  }
  INFO("sliding steps " << sliding_steps);
  REQUIRE(sliding_steps > 100);
  CHECK(worst_excess <= 1e-12);
  CHECK(worst_gap <= 1e-12);
}

// Particles on a square (cubic) lattice, 10 % apart: given random velocities, a gas of
// collisions without the deep overlaps of random positions.
template <int D>
Packing<D> lattice(int side) {
  Packing<D> p;
  p.box.side = 1.1 * side;
  for (int k = 0; k < (D == 2 ? side * side : side * side * side); ++k) {
    Vec<D> x;
    int rest = k;
    for (int d = 0; d < D; ++d, rest /= side) x[d] = 1.1 * (rest % side + 0.5);
    p.positions.push_back(x);
    p.diameters.push_back(1.0);
  }
  return p;
}

// Relative change of the total energy between the first and the last 1,000 steps of a
// lattice gas at random velocities, over the same time at any step.
template <int D>
double energy_drift(double time_step, double duration) {
  md::Options o;
  o.restitution = 1.0;
  o.drag = 0.0;
  o.time_step = time_step;
  md::Integrator<D> m(lattice<D>(D == 2 ? 8 : 4), o);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uniform(-0.5, 0.5);
  for (auto& v : m.velocities())
    for (int d = 0; d < D; ++d) v[d] = uniform(rng);
  m.step();
  const double e0 = m.total_energy();
  double early = 0.0, late = 0.0;
  long collisions = 0;
  const int window = 1000;
  const long steps = std::lround(duration / time_step);
  for (long s = 0; s < steps; ++s) {
    m.step();
    collisions += m.measure().contacts > 0;
    if (s < window) early += m.total_energy() / window;
    if (s >= steps - window) late += m.total_energy() / window;
  }
  REQUIRE(collisions > steps / 2);  // the energy went through contacts most of the time
  return std::abs(late - early) / e0;
}

TEMPLATE_TEST_CASE_SIG("MD: without dashpots and drag the energy is conserved to second order in "
                       "the time step",
                       "[md]", ((int D), D), 2, 3) {
  const double dt = md::Options{}.time_step > 0.0 ? md::Options{}.time_step
                                                    : md::stable_time_step_fraction *
                                                          md::stability_bound(D, 1.0, 1.0, false);
  const double duration = 1e5 * dt;
  const double coarse = energy_drift<D>(dt, duration), fine = energy_drift<D>(0.5 * dt, duration);
  INFO("drift over " << duration << " time units: " << coarse << " at dt = " << dt << ", " << fine
                     << " at dt / 2");
  CHECK(coarse <= 1e-2);
  CHECK(fine <= coarse / 2.5);  // of order dt^2 it falls four-fold, of order dt two-fold
}

TEMPLATE_TEST_CASE_SIG("MD: a jammed packing with sticking springs and no dashpots keeps its "
                       "energy",
                       "[md]", ((int D), D), 2, 3) {
  Packing<D> p = test::random_scene<D>(64, D == 2 ? 0.88 : 0.68, 4);
  {
    System<D> frictionless(p);
    Eigen::VectorXd x = System<D>::coordinates_of(p);
    REQUIRE(minimise::minimise(minimise::Method::Fire, frictionless, x, minimise::Options{}).converged());
    frictionless.store_positions(x, p);
  }
  p.mu = 1e6;  // never slides
  md::Options o;
  o.restitution = 1.0;
  o.drag = 0.0;
  md::Integrator<D> m(p, o);
  // Small random velocities, rattlers at rest: free in their cages they would leave them.
  std::vector<int> contacts_of(static_cast<std::size_t>(p.size()), 0);
  for (const auto& c : m.contact_forces()) {
    ++contacts_of[static_cast<std::size_t>(c.i)];
    ++contacts_of[static_cast<std::size_t>(c.j)];
  }
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> uniform(-1e-5, 1e-5);
  for (int i = 0; i < p.size(); ++i)
    if (contacts_of[static_cast<std::size_t>(i)] > D)
      for (int d = 0; d < D; ++d) m.velocities()[static_cast<std::size_t>(i)][d] = uniform(rng);
  m.step();
  const double e0 = m.total_energy();
  double worst = 0.0;
  for (int s = 0; s < 100'000; ++s) {
    m.step();
    worst = std::max(worst, std::abs(m.total_energy() - e0));
  }
  INFO("E0 " << e0 << ", largest change " << worst);
  CHECK(worst <= 1e-6 * e0);
}

TEST_CASE("MD: bad options name the value", "[md]") {
  Packing<3> p = pair_at_gap<3>(0.1, 0.5);
  const double bound = md::stability_bound(3, 1.0, 1.0, true);
  md::Options o;
  o.time_step = 1.01 * bound;
  CHECK_THROWS_AS(md::Integrator<3>(p, o), InputError);
  CHECK_THROWS_WITH(md::Integrator<3>(p, o), Catch::Contains("stability bound"));
  o = {};
  o.drag = -0.1;
  CHECK_THROWS_WITH(md::Integrator<3>(p, o), Catch::Contains("drag must be >= 0, got -0.1"));
  o = {};
  o.restitution = 1.5;
  CHECK_THROWS_WITH(md::Integrator<3>(p, o), Catch::Contains("restitution"));
  // The default step sits below the bound, with rotations and without.
  CHECK(md::Integrator<3>(p, md::Options{}).time_step() < bound);
  CHECK(md::stability_bound(3, 1.0, 1.0, false) > bound);
}

}  // namespace loosepack
