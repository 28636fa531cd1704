// The bulk modulus from the Hessian against an fcc crystal's analytic value and against
// finite isotropic strains of relaxed random packings (2D and 3D).
#include <algorithm>
#include <cmath>
#include <utility>

#include <catch2/catch.hpp>

#include "loosepack/core/errors.hpp"
#include "loosepack/energy/system.hpp"
#include "loosepack/minimise/minimise.hpp"
#include "loosepack/rigidity/moduli.hpp"
#include "test_helpers.hpp"
#include "test_rigidity_helpers.hpp"

using namespace loosepack;

namespace {

// Relaxed to the round-off by Newton (or 1e-12 of the mean normal force); returns its pressure and contact count.
template <int D>
std::pair<double, int> relax_to_round_off(Packing<D>& p) {
  System<D> system(p);
  Eigen::VectorXd x = System<D>::coordinates_of(p);
  minimise::Options o;
  o.tol = 1e-14;
  o.max_force_evals = 200000;
  minimise::minimise(minimise::Method::Newton, system, x, o);
  Eigen::VectorXd f;
  system.evaluate(x, f);
  CAPTURE(system.max_block_norm(f), system.force_scale(), system.force_floor());
  CHECK(system.max_block_norm(f) <= std::max(1e-12 * system.force_scale(), system.force_floor()));
  system.store_positions(x, p);
  return {system.totals().pressure, system.totals().contacts};
}

template <int D>
Packing<D> strained(const Packing<D>& p, double e) {
  Packing<D> q = p;
  q.box.side *= 1.0 + e;
  for (auto& x : q.positions) x *= 1.0 + e;
  return q;
}

}  // namespace

TEST_CASE("the bulk modulus of an fcc crystal is the analytic one, with no relaxation", "[rigidity]") {
  // 3 x 3 x 3 cubic cells of 4 sites, nearest neighbours a = 0.99 apart, diameters 1: every
  // particle overlaps its 12 neighbours by delta = 0.01.
  const double a = 0.99;
  const Packing<3> p = test::fcc_crystal(3, a * std::sqrt(2.0));
  const double delta = 1.0 - a;
  // E = 6 N k (1 - a)^2 / 2 and V = N a^3 / sqrt(2), so V d^2E/dV^2 = (2 sqrt 2 / 3)(k / a)(1 + 2 delta / a).
  const double analytic = 2.0 * std::sqrt(2.0) / 3.0 * p.kn / a * (1.0 + 2.0 * delta / a);
  const rigidity::BulkModulus b = rigidity::bulk_modulus(p);
  CHECK(b.bulk == Approx(analytic).epsilon(1e-12));
  CHECK(b.affine == Approx(analytic).epsilon(1e-12));  // inversion symmetry: Xi = 0
  CHECK(b.pressure == Approx(2.0 * std::sqrt(2.0) * p.kn * delta / (a * a)).epsilon(1e-12));
}

TEMPLATE_TEST_CASE_SIG("the bulk modulus is -V dp/dV of finite strains, positions relaxed",
                       "[rigidity]", ((int D), D), 2, 3) {
  Packing<D> p = test::random_scene<D>(D == 2 ? 256 : 200, D == 2 ? 0.88 : 0.70, 3);
  const auto [p0, contacts] = relax_to_round_off(p);
  const rigidity::BulkModulus b = rigidity::bulk_modulus(p);
  CHECK(b.pressure == Approx(p0).epsilon(1e-10));
  const double e = 1e-6;
  Packing<D> plus = strained(p, e), minus = strained(p, -e);
  const auto [p_plus, contacts_plus] = relax_to_round_off(plus);
  const auto [p_minus, contacts_minus] = relax_to_round_off(minus);
  REQUIRE(contacts_plus == contacts);  // no contact opens or closes: the linear response
  REQUIRE(contacts_minus == contacts);
  // V = V0 (1 + e)^D: B = -V dp/dV = -dp / (D de).
  const double finite = -(p_plus - p_minus) / (2.0 * D * e);
  CAPTURE(D, b.bulk, b.affine, finite);
  CHECK(b.bulk == Approx(finite).epsilon(1e-5));
  CHECK(b.affine > 1.05 * b.bulk);  // the relaxation softens a disordered packing
}

TEST_CASE("the bulk modulus refuses states it does not apply to", "[rigidity]") {
  Packing<3> loose = test::random_scene<3>(64, 0.3, 1);
  relax_to_round_off(loose);  // no contacts left
  CHECK_THROWS_AS(rigidity::bulk_modulus(loose), InputError);
  Packing<3> frictional = test::random_scene<3>(64, 0.7, 1);
  frictional.mu = 0.5;
  CHECK_THROWS_AS(rigidity::bulk_modulus(frictional), InputError);
}
