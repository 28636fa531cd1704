#include <catch2/catch.hpp>

#include "loosepack/energy/reference.hpp"
#include "loosepack/energy/system.hpp"
#include "test_helpers.hpp"

using namespace loosepack;

TEMPLATE_TEST_CASE_SIG("forces are minus the finite-difference gradient of the energy", "[forces]",
                       ((int D), D), 2, 3) {
  const auto p = test::random_scene<D>(64, 0.9, 7);
  System<D> system(p);
  const Eigen::VectorXd x = System<D>::coordinates_of(p);
  Eigen::VectorXd f, scratch;
  system.evaluate(x, f);
  REQUIRE(system.totals().contacts > 20);
  const double h = 1e-6;
  double worst = 0.0;
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    Eigen::VectorXd xp = x, xm = x;
    xp[k] += h;
    xm[k] -= h;
    const double numeric = -(system.evaluate(xp, scratch) - system.evaluate(xm, scratch)) / (2 * h);
    worst = std::max(worst, std::abs(numeric - f[k]));
  }
  // Central differences of a piecewise quadratic: error from round-off, ~ eps E / h.
  CHECK(worst < 1e-7);
}

TEMPLATE_TEST_CASE_SIG("pressure is -dE/dV under an affine scaling", "[forces]", ((int D), D), 2, 3) {
  const auto p = test::random_scene<D>(128, 0.85, 11);
  Eigen::VectorXd f;
  const auto energy_at = [&](double s) {
    Packing<D> q = p;
    q.box.side *= s;
    for (auto& x : q.positions) x *= s;
    System<D> sys(q);
    return std::pair{sys.evaluate(System<D>::coordinates_of(q), f), q.box.volume()};
  };
  System<D> system(p);
  system.evaluate(System<D>::coordinates_of(p), f);
  const double h = 1e-6;
  const auto [e_plus, v_plus] = energy_at(1 + h);
  const auto [e_minus, v_minus] = energy_at(1 - h);
  const double numeric = -(e_plus - e_minus) / (v_plus - v_minus);
  REQUIRE(system.totals().pressure > 1e-3);
  CHECK(numeric == Approx(system.totals().pressure).epsilon(1e-6));
}

TEMPLATE_TEST_CASE_SIG("forces match the O(N^2) reference and sum to zero", "[forces]",
                       ((int D), D), 2, 3) {
  const auto p = test::random_scene<D>(300, 0.8, 3);
  System<D> system(p);
  const Eigen::VectorXd x = System<D>::coordinates_of(p);
  Eigen::VectorXd f, f_ref;
  const double e = system.evaluate(x, f);
  const double e_ref = reference::energy_and_forces(p, x, f_ref);
  CHECK(e == Approx(e_ref).epsilon(1e-12));
  CHECK((f - f_ref).cwiseAbs().maxCoeff() < 1e-12);
  Vec<D> total = Vec<D>::Zero();
  for (int i = 0; i < p.size(); ++i) total += f.template segment<D>(D * i);
  CHECK(total.norm() < 1e-11);
}

TEMPLATE_TEST_CASE_SIG("huge overlaps and coincident centres give finite forces", "[forces]",
                       ((int D), D), 2, 3) {
  auto p = test::random_scene<D>(50, 0.95, 5);
  p.positions[1] = p.positions[0];  // coincident centres
  System<D> system(p);
  Eigen::VectorXd f;
  const double e = system.evaluate(System<D>::coordinates_of(p), f);
  CHECK(std::isfinite(e));
  CHECK(f.allFinite());
}
