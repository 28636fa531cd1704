// The elastic constants from the Hessian against an fcc crystal's analytic tensor and
// against finite strains of relaxed random packings (2D and 3D): simple shears in every
// plane through the sheared (Lees-Edwards) box, and an isotropic strain.
#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include <catch2/catch.hpp>

#include "loosepack/analysis/stress.hpp"
#include "loosepack/core/errors.hpp"
#include "loosepack/energy/system.hpp"
#include "loosepack/minimise/minimise.hpp"
#include "loosepack/rigidity/moduli.hpp"
#include "test_helpers.hpp"
#include "test_rigidity_helpers.hpp"

using namespace loosepack;

namespace {

// Relaxed to the round-off by Newton (or 1e-12 of the mean normal force); returns its
// contact stress and contact count.
template <int D>
std::pair<Stress<D>, int> relax_to_round_off(Packing<D>& p) {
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
  const auto contacts = system.contacts(x);
  return {contact_stress(contacts, p.box.volume()), static_cast<int>(contacts.size())};
}

template <int D>
Packing<D> dilated(const Packing<D>& p, double e) {
  Packing<D> q = p;
  q.box.side *= 1.0 + e;
  for (auto& x : q.positions) x *= 1.0 + e;
  return q;
}

// Simple shear x -> x + gamma y of the box and the positions.
template <int D>
Packing<D> sheared(const Packing<D>& p, double gamma) {
  Packing<D> q = p;
  q.box.shear += gamma;
  for (auto& x : q.positions) x[0] += gamma * x[1];
  return q;
}

// Axis a of p becomes axis to[a].
template <int D>
Packing<D> relabelled(const Packing<D>& p, const std::array<int, D>& to) {
  Packing<D> q = p;
  for (std::size_t i = 0; i < p.positions.size(); ++i)
    for (int a = 0; a < D; ++a) q.positions[i][to[a]] = p.positions[i][a];
  return q;
}

// Relabels axes so that k is x and l is y.
template <int D>
std::array<int, D> axes_for(int k, int l) {
  std::array<int, D> to{};
  to[k] = 0;
  to[l] = 1;
  if constexpr (D == 3) to[3 - k - l] = 2;
  return to;
}

}  // namespace

TEST_CASE("the elastic constants of an fcc crystal are the analytic ones, with no relaxation", "[rigidity]") {
  // 3 x 3 x 3 cubic cells of side c of 4 sites, nearest neighbours r = 0.99 apart, diameters
  // 1: every particle overlaps its 12 neighbours by delta = 0.01 with force f = k delta.
  const double r = 0.99, c = r * std::sqrt(2.0);
  const Packing<3> p = test::fcc_crystal(3, c);
  const double f = p.kn * (1.0 - r);
  // Over a particle's 6 bonds n = (1, +-1, 0) / sqrt 2 and its permutations, sum n_x^4 = 1,
  // sum n_x^2 n_y^2 = 1/2, sum n_x^2 = 2, in the volume c^3 / 4. With K = k r^2 + f r and
  // s = f r (moduli.hpp): C11 = (K - 2 s), C12 = (K / 2 + 2 s), C44 = C_xyyx = (K / 2 - 2 s),
  // each times 4 / c^3, and p = 8 s / c^3.
  const double K = p.kn * r * r + f * r, s = f * r, per = 4.0 / (c * c * c);
  const double c11 = per * (K - 2 * s), c12 = per * (K / 2 + 2 * s), c44 = per * (K / 2 - 2 * s);
  const rigidity::ElasticConstants<3> e = rigidity::elastic_constants(p);
  CHECK(e.pressure == Approx(8.0 * s / (c * c * c)).epsilon(1e-12));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) {
          double expected = 0.0;
          if (i == j && k == l) expected = i == k ? c11 : c12;
          else if (i != j && ((i == k && j == l) || (i == l && j == k))) expected = c44;
          CAPTURE(i, j, k, l);
          CHECK(e(i, j, k, l) == Approx(expected).margin(1e-12 * c11));
          // Inversion symmetry: nothing to relax.
          CHECK(e.affine(i * 3 + j, k * 3 + l) == Approx(e(i, j, k, l)).margin(1e-12 * c11));
        }
  CHECK(e.bulk() == Approx((c11 + 2 * c12) / 3).epsilon(1e-12));
  CHECK(e.shear() == Approx((c11 - c12 + 3 * c44) / 5).epsilon(1e-12));
  // The bulk modulus as V d^2E/dV^2 of E = 6 N k delta^2 / 2, V = N r^3 / sqrt 2.
  CHECK(e.bulk() == Approx(2.0 * std::sqrt(2.0) / 3.0 * p.kn / r * (1.0 + 2.0 * (1.0 - r) / r)).epsilon(1e-12));
}

TEMPLATE_TEST_CASE_SIG("the elastic constants are the stress response to finite strains, positions relaxed",
                       "[rigidity]", ((int D), D), 2, 3) {
  Packing<D> p = test::random_scene<D>(D == 2 ? 256 : 200, D == 2 ? 0.88 : 0.70, 3);
  const auto [sigma0, contacts] = relax_to_round_off(p);
  const rigidity::ElasticConstants<D> e = rigidity::elastic_constants(p);
  CHECK((e.stress - sigma0).cwiseAbs().maxCoeff() <= 1e-10 * sigma0.cwiseAbs().maxCoeff());
  const double scale = e.relaxed.cwiseAbs().maxCoeff();
  const double strain = 1e-6;
  // The column C_ij,kl of one strain: (sigma(+strain) - sigma(-strain)) / (2 strain).
  const auto check_column = [&](const Stress<D>& plus, const Stress<D>& minus, auto expected) {
    const Stress<D> finite = (plus - minus) / (2.0 * strain);
    for (int i = 0; i < D; ++i)
      for (int j = 0; j < D; ++j) {
        CAPTURE(i, j, finite(i, j), expected(i, j));
        CHECK(std::abs(finite(i, j) - expected(i, j)) <= 1e-5 * scale);
      }
  };
  // Simple shear along k with gradient along l, in every plane: relabel the axes, shear the
  // box in x along y, relabel back.
  for (int k = 0; k < D; ++k)
    for (int l = 0; l < D; ++l) {
      if (k == l) continue;
      const auto to = axes_for<D>(k, l);
      Stress<D> response[2];
      for (int side = 0; side < 2; ++side) {
        Packing<D> q = sheared(relabelled<D>(p, to), side == 0 ? strain : -strain);
        const auto [sigma, n] = relax_to_round_off(q);
        REQUIRE(n == contacts);  // no contact opens or closes: the linear response
        for (int i = 0; i < D; ++i)
          for (int j = 0; j < D; ++j) response[side](i, j) = sigma(to[i], to[j]);
      }
      CAPTURE(k, l);
      check_column(response[0], response[1], [&](int i, int j) { return e(i, j, k, l); });
    }
  // Isotropic strain: the column sum_k C_ij,kk, and B = -V dp/dV.
  Packing<D> plus = dilated(p, strain), minus = dilated(p, -strain);
  const auto [sigma_plus, n_plus] = relax_to_round_off(plus);
  const auto [sigma_minus, n_minus] = relax_to_round_off(minus);
  REQUIRE(n_plus == contacts);
  REQUIRE(n_minus == contacts);
  check_column(sigma_plus, sigma_minus, [&](int i, int j) {
    double sum = 0.0;
    for (int k = 0; k < D; ++k) sum += e(i, j, k, k);
    return sum;
  });
  // V = V0 (1 + e)^D and p = -tr(sigma) / D: B = -V dp/dV = tr(d sigma / de) / D^2.
  const double finite_bulk = (sigma_plus - sigma_minus).trace() / (2.0 * strain * D * D);
  CAPTURE(D, e.bulk(), e.bulk_affine(), finite_bulk, e.shear(), e.shear_affine());
  CHECK(e.bulk() == Approx(finite_bulk).epsilon(1e-5));
  // The relaxation softens a disordered packing, shear far more than compression.
  CHECK(e.bulk_affine() > 1.05 * e.bulk());
  CHECK(e.shear_affine() > 1.5 * e.shear());
  CHECK(e.shear() > 0.0);
}

TEST_CASE("the elastic constants refuse states they do not apply to", "[rigidity]") {
  Packing<3> loose = test::random_scene<3>(64, 0.3, 1);
  relax_to_round_off(loose);  // no contacts left
  CHECK_THROWS_WITH(rigidity::elastic_constants(loose), Catch::Contains("no contacts"));
  Packing<3> frictional = test::random_scene<3>(64, 0.7, 1);
  frictional.mu = 0.5;
  CHECK_THROWS_WITH(rigidity::elastic_constants(frictional), Catch::Contains("frictionless"));
}
