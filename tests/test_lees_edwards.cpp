// The sheared (Lees-Edwards) box: its images, and the neighbour list and forces in it
// against the all-pairs reference with an explicit minimum image.
#include <random>

#include <catch2/catch.hpp>

#include "loosepack/energy/reference.hpp"
#include "loosepack/energy/system.hpp"
#include "test_helpers.hpp"

using namespace loosepack;

namespace {

template <int D>
Packing<D> sheared_scene(int n, double phi, double shear, std::uint64_t seed) {
  Packing<D> p = test::random_scene<D>(n, phi, seed);
  p.box.shear = shear;
  for (auto& x : p.positions) x = p.box.wrap(x);
  return p;
}

// The shortest of the images r + a, a a lattice vector with whole counts in [-3, 3].
template <int D>
Vec<D> brute_minimum_image(const Box<D>& box, const Vec<D>& r) {
  Vec<D> best = r;
  double k[D];
  const int span = D == 3 ? 343 : 49;
  for (int code = 0; code < span; ++code) {
    for (int d = 0, rest = code; d < D; ++d, rest /= 7) k[d] = rest % 7 - 3;
    const Vec<D> image = r + box.lattice(k);
    if (image.squaredNorm() < best.squaredNorm()) best = image;
  }
  return best;
}

}  // namespace

TEMPLATE_TEST_CASE_SIG("sheared box: wrap moves by lattice vectors into the box and the minimum "
                       "image is the shortest image",
                       "[lees_edwards]", ((int D), D), 2, 3) {
  const double shear = GENERATE(-0.5, -0.21, 0.0, 0.37, 0.5);
  Box<D> box;
  box.side = 7.0;
  box.shear = shear;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> far(-30.0, 30.0), near(-0.49, 0.49);
  for (int trial = 0; trial < 2000; ++trial) {
    Vec<D> x;
    for (int d = 0; d < D; ++d) x[d] = far(rng);
    const Vec<D> w = box.wrap(x);
    // Inside: y, z in [0, L), x - shear y in [0, L).
    for (int d = 1; d < D; ++d) REQUIRE((w[d] >= 0.0 && w[d] < box.side));
    const double u = w[0] - shear * w[1];
    REQUIRE(u >= -1e-12 * box.side);
    REQUIRE(u < box.side * (1.0 + 1e-12));
    // The move is a lattice vector: whole counts, y's first.
    Vec<D> moved = x - w;
    const double ky = moved[1] / box.side;
    moved[0] -= std::nearbyint(ky) * shear * box.side;
    for (int d = 0; d < D; ++d) {
      const double k = moved[d] / box.side;
      REQUIRE(std::abs(k - std::nearbyint(k)) < 1e-12 * 30.0);
    }
    // The minimum image of a short separation, seen through any image, is itself.
    Vec<D> r;
    for (int d = 0; d < D; ++d) r[d] = near(rng) * box.width();
    if (r.norm() >= 0.5 * box.width()) continue;
    double k[D];
    for (int d = 0; d < D; ++d) k[d] = static_cast<double>(static_cast<int>(far(rng) / 15.0));
    const Vec<D> seen = box.minimum_image(r + box.lattice(k));
    REQUIRE((seen - r).norm() < 1e-12 * box.side);
    REQUIRE((seen - brute_minimum_image(box, seen)).norm() < 1e-12 * box.side);
  }
}

TEMPLATE_TEST_CASE_SIG("sheared box: the neighbour list finds the contacts and forces of the "
                       "all-pairs reference",
                       "[lees_edwards][neighbour]", ((int D), D), 2, 3) {
  // n = 20: fewer than three cells per side (the all-pairs path); 400 and 1200 the cells.
  const int n = GENERATE(20, 400, 1200);
  const double phi = GENERATE(0.5, 0.9);
  const double shear = GENERATE(-0.5, -0.13, 0.29, 0.5);
  const auto p = sheared_scene<D>(n, phi, shear, static_cast<std::uint64_t>(n) + 3);
  System<D> system(p);
  Eigen::VectorXd x = System<D>::coordinates_of(p);
  const auto check = [&] {
    Eigen::VectorXd f, f_ref;
    std::vector<std::pair<int, int>> listed, expected;
    const double e = system.evaluate(x, f);
    for (const auto& c : system.contacts(x)) listed.emplace_back(c.i, c.j);
    const double e_ref = reference::energy_and_forces(p, x, f_ref, &expected);
    REQUIRE(listed == expected);
    REQUIRE(e == Approx(e_ref).epsilon(1e-12).margin(1e-14));
    REQUIRE((f - f_ref).cwiseAbs().maxCoeff() <= 1e-12 * (1.0 + f_ref.cwiseAbs().maxCoeff()));
  };
  check();
  // Random walks of many skins, crossing the leaning faces: the list rebuilds as needed.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> step(0.0, 0.1);
  for (int sweep = 0; sweep < 8; ++sweep) {
    for (Eigen::Index k = 0; k < x.size(); ++k) x[k] += step(rng);
    check();
  }
  // Every particle moved by its own lattice vector: nothing changes.
  std::uniform_int_distribution<int> count(-2, 2);
  for (int i = 0; i < n; ++i) {
    double k[D];
    for (int d = 0; d < D; ++d) k[d] = count(rng);
    x.template segment<D>(D * i) += p.box.lattice(k);
  }
  check();
  CHECK(system.neighbour_list().builds() > 1);
}

TEMPLATE_TEST_CASE_SIG("sheared box: shear 1/2 and -1/2 are the same lattice",
                       "[lees_edwards]", ((int D), D), 2, 3) {
  auto plus = sheared_scene<D>(800, 0.85, 0.5, 21);
  auto minus = plus;
  minus.box.shear = -0.5;
  System<D> a(plus), b(minus);
  const Eigen::VectorXd x = System<D>::coordinates_of(plus);
  Eigen::VectorXd fa, fb;
  const double ea = a.evaluate(x, fa), eb = b.evaluate(x, fb);
  CHECK(a.contacts(x).size() == b.contacts(x).size());
  CHECK(ea == Approx(eb).epsilon(1e-12));
  CHECK((fa - fb).cwiseAbs().maxCoeff() <= 1e-12 * fa.cwiseAbs().maxCoeff());
}

TEST_CASE("sheared box: a shear outside [-1/2, 1/2] is refused", "[lees_edwards]") {
  auto p = sheared_scene<2>(100, 0.8, 0.3, 1);
  p.box.shear = 0.6;
  CHECK_THROWS_WITH(System<2>(p), Catch::Contains("shear 0.6"));
  p.box.shear = std::nan("");
  CHECK_THROWS_WITH(System<2>(p), Catch::Contains("shear nan"));
}
