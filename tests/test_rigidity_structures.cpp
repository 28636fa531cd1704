// Small structures whose rigidity is known in closed form.
#include <cmath>

#include <catch2/catch.hpp>

#include "loosepack/core/errors.hpp"
#include "loosepack/rigidity/analyse.hpp"
#include "loosepack/rigidity/suitesparse.hpp"
#include "test_rigidity_helpers.hpp"

using namespace loosepack;
using namespace loosepack::rigidity;

namespace {

const double pi = std::acos(-1.0);

Packing<2> square_lattice(int side, double spacing) {
  Packing<2> p;
  p.box.side = side * spacing;
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j) {
      p.positions.push_back(Vec<2>((i + 0.5) * spacing, (j + 0.5) * spacing));
      p.diameters.push_back(1.0);
    }
  return p;
}

// A triangular lattice squeezed into a square box: 7 columns of spacing a, 8 rows of
// spacing 7a/8, odd rows shifted by a/2. Every disc touches its six neighbours when
// a < 1 / sqrt(1/4 + 49/64) and is balanced by inversion symmetry.
Packing<2> hexagonal_crystal(double a) {
  Packing<2> p;
  p.box.side = 7 * a;
  for (int row = 0; row < 8; ++row)
    for (int col = 0; col < 7; ++col) {
      p.positions.push_back(Vec<2>((col + 0.25 + 0.5 * (row % 2)) * a, (row + 0.5) * 7 * a / 8));
      p.diameters.push_back(1.0);
    }
  return p;
}

}  // namespace

TEST_CASE("a triangle of three pressed discs has one floppy mode: its rotation", "[rigidity]") {
  const double side = 0.9, fn = 1.0 - side;  // overlap 0.1, k_n = 1
  Packing<2> p;
  p.box.side = 10.0;
  p.diameters = {1.0, 1.0, 1.0};
  const Vec<2> centre(5.0, 5.0);
  for (int k = 0; k < 3; ++k) {
    const double angle = 2.0 * pi * k / 3.0;
    p.positions.push_back(centre + side / std::sqrt(3.0) * Vec<2>(std::cos(angle), std::sin(angle)));
  }
  const ContactNetwork<2> net = frictionless_network(p);
  REQUIRE(net.contacts.size() == 3);
  for (const auto& c : net.contacts) REQUIRE(c.normal_force == Approx(fn));

  SECTION("rigidity matrix: 3 independent constraints on 6 - 2 coordinates") {
    const auto dofs = DofMap<2>::reduced({false, false, false}, false);
    const SparseMatrix c = compatibility_matrix(net, dofs);
    REQUIRE(c.rows() == 3);
    REQUIRE(c.cols() == 4);
    SuiteSparse ss;
    CHECK(ss.qr_rank(c).rank == 3);  // floppy: 4 - 3 = 1; self-stresses: 3 - 3 = 0
  }
  SECTION("the prestress makes the rotation an eigenvector with eigenvalue -3 f_n / r") {
    const Eigen::MatrixXd h = Eigen::MatrixXd(stiffness_matrix(net, DofMap<2>::full(3, false)));
    Eigen::VectorXd v(6);
    for (int k = 0; k < 3; ++k) {
      const Vec<2> arm = p.positions[k] - centre;
      v.segment<2>(2 * k) = Vec<2>(-arm[1], arm[0]);
    }
    const Eigen::VectorXd hv = h * v;
    CHECK((hv + 3.0 * fn / side * v).norm() < 1e-12 * v.norm());
  }
  SECTION("the analysis refuses it: every disc is a rattler without friction") {
    CHECK_THROWS_AS(analyse_network(net), InputError);
    CHECK_THROWS_WITH(analyse_network(net), Catch::Contains("rattler"));
  }
}

TEST_CASE("a compressed square lattice has 2L - 2 floppy row-sliding modes, unstable",
          "[rigidity]") {
  const int side = 6;
  const double overlap = 1e-3, r = 1.0 - overlap;
  const ContactNetwork<2> net = frictionless_network(square_lattice(side, r));
  const RigidityReport rep = analyse_network(net);
  const int n = side * side;
  CHECK(rep.rattlers == 0);
  CHECK(rep.backbone_contacts == 2 * n);
  CHECK(rep.dofs == 2 * n - 2);
  CHECK(rep.rank == 2 * n - 2 * side);  // each ring of L contacts carries one self-stress
  CHECK(rep.floppy_modes == 2 * side - 2);
  CHECK(rep.self_stresses == 2 * side);
  // Rows sliding rigidly past each other against the prestress: -(f/r)(2 - 2 cos(2 pi m/L)),
  // m = 1..L-1, in x and in y.
  CHECK(rep.hessian_negative_modes == 2 * side - 2);
  CHECK(rep.hessian_zero_modes == 0);
  CHECK(rep.verdict == Verdict::Hypostatic);
  // Lowest positive: a longitudinal wave along the rows, k_n (2 - 2 cos(2 pi / L)), with
  // neighbouring rows in antiphase across, which costs -4 f/r.
  REQUIRE(rep.lowest_eigenvalue.has_value());
  CHECK(*rep.lowest_eigenvalue == Approx(2.0 - 2.0 * std::cos(2 * pi / side) - 4.0 * overlap / r).epsilon(1e-9));

  const Eigen::VectorXd spectrum = test::dense_spectrum(net);
  for (int m = 1; m < side; ++m) {
    const double expected = -(overlap / r) * (2.0 - 2.0 * std::cos(2 * pi * m / side));
    CHECK(test::count_below(spectrum, expected + 1e-9) - test::count_below(spectrum, expected - 1e-9) >= 2);
  }
}

TEST_CASE("a barely touching square lattice: the same modes are zero modes", "[rigidity]") {
  const int side = 6;
  // Prestress 1e-13 is below the zero tolerance (1e-10): the sliding modes count as zero.
  const ContactNetwork<2> net = frictionless_network(square_lattice(side, 1.0 - 1e-13));
  const RigidityReport rep = analyse_network(net);
  CHECK(rep.floppy_modes == 2 * side - 2);
  CHECK(rep.hessian_zero_modes == 2 * side - 2);
  CHECK(rep.hessian_negative_modes == 0);
  REQUIRE(rep.lowest_eigenvalue.has_value());
  // Next to zero modes the shift-invert value is good to about eps lambda / tol (2e-6).
  CHECK(*rep.lowest_eigenvalue == Approx(2.0 - 2.0 * std::cos(2 * pi / side)).epsilon(1e-6));
}

TEST_CASE("a compressed hexagonal crystal is rigid and hyperstatic", "[rigidity]") {
  const ContactNetwork<2> net = frictionless_network(hexagonal_crystal(0.98));
  const RigidityReport rep = analyse_network(net);
  const int n = 56;
  CHECK(rep.rattlers == 0);
  CHECK(rep.backbone_contacts == 3 * n);
  CHECK(rep.dofs == 2 * n - 2);
  CHECK(rep.rank == 2 * n - 2);
  CHECK(rep.floppy_modes == 0);
  CHECK(rep.self_stresses == 3 * n - (2 * n - 2));
  CHECK(rep.excess_constraints == 3 * n - (2 * n - 1));
  CHECK(rep.hessian_zero_modes == 0);
  CHECK(rep.hessian_negative_modes == 0);
  CHECK(rep.max_residual < 1e-12);
  CHECK(rep.verdict == Verdict::Hyperstatic);
  const Eigen::VectorXd spectrum = test::dense_spectrum(net);
  REQUIRE(rep.lowest_eigenvalue.has_value());
  CHECK(*rep.lowest_eigenvalue == Approx(spectrum[0]).epsilon(1e-8));
}

TEST_CASE("a compressed fcc crystal is rigid", "[rigidity]") {
  // Nearest neighbours at 0.99: overlap 0.01 with all twelve.
  const ContactNetwork<3> net = frictionless_network(test::fcc_crystal(3, 0.99 * std::sqrt(2.0)));
  const RigidityReport rep = analyse_network(net);
  const int n = 108;
  CHECK(rep.backbone_contacts == 6 * n);
  CHECK(rep.rank == 3 * n - 3);
  CHECK(rep.floppy_modes == 0);
  CHECK(rep.hessian_zero_modes == 0);
  CHECK(rep.hessian_negative_modes == 0);
  CHECK(rep.verdict == Verdict::Hyperstatic);
  const Eigen::VectorXd spectrum = test::dense_spectrum(net);
  REQUIRE(rep.lowest_eigenvalue.has_value());
  CHECK(*rep.lowest_eigenvalue == Approx(spectrum[0]).epsilon(1e-8));
}
