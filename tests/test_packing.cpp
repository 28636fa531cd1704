#include <catch2/catch.hpp>

#include "loosepack/core/packing.hpp"

using namespace loosepack;

TEMPLATE_TEST_CASE_SIG("random packings have the requested packing fraction and are reproducible",
                       "[packing]", ((int D), D), 2, 3) {
  const auto a = random_packing<D>(default_diameters<D>(100), 0.65, 42);
  const auto b = random_packing<D>(default_diameters<D>(100), 0.65, 42);
  const auto c = random_packing<D>(default_diameters<D>(100), 0.65, 43);
  CHECK(packing_fraction(a) == Approx(0.65).epsilon(1e-14));
  CHECK(a.positions == b.positions);
  CHECK(a.positions != c.positions);
  for (const auto& x : a.positions) CHECK(((x.array() >= 0).all() && (x.array() < a.box.side).all()));
}

TEMPLATE_TEST_CASE_SIG("affine scaling reaches the target packing fraction", "[packing]",
                       ((int D), D), 2, 3) {
  auto p = random_packing<D>(default_diameters<D>(64), 0.5, 1);
  const Vec<D> before = p.positions[3] / p.box.side;
  scale_to_packing_fraction(p, 0.61);
  CHECK(packing_fraction(p) == Approx(0.61).epsilon(1e-13));
  CHECK((p.positions[3] / p.box.side - before).norm() < 1e-14);
}

TEST_CASE("default diameters", "[packing]") {
  CHECK(default_diameters<3>(4) == std::vector<double>{1, 1, 1, 1});
  CHECK(default_diameters<2>(4) == std::vector<double>{1, 1, 1.4, 1.4});
}
