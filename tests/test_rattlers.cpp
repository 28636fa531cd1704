#include <catch2/catch.hpp>

#include "loosepack/analysis/rattlers.hpp"

using namespace loosepack;

TEST_CASE("rattler removal is iterative", "[rattlers]") {
  // A triangle 0-1-2 fully connected to 3 and 4 (each of 0..4 sees 4 others), plus 5
  // held by three contacts and 6 hanging off 5 alone.
  std::vector<std::pair<int, int>> contacts;
  for (int i = 0; i < 5; ++i)
    for (int j = i + 1; j < 5; ++j) contacts.emplace_back(i, j);
  contacts.insert(contacts.end(), {{0, 5}, {1, 5}, {5, 6}});
  SECTION("frictionless 3D needs four: 6 goes, then 5 has two and goes too") {
    const auto c = find_rattlers(7, contacts, rattler_min_contacts(3, false));
    CHECK(c.rattlers == 2);
    CHECK(c.rattler[5]);
    CHECK(c.rattler[6]);
    CHECK(c.backbone_contacts == 10);
    CHECK(c.z == Approx(4.0));
  }
  SECTION("frictional needs two: only 6 goes") {
    const auto c = find_rattlers(7, contacts, rattler_min_contacts(3, true));
    CHECK(c.rattlers == 1);
    CHECK_FALSE(c.rattler[5]);
    CHECK(c.backbone_contacts == 12);
  }
  SECTION("a chain collapses completely") {
    const auto c = find_rattlers(4, {{0, 1}, {1, 2}, {2, 3}}, 2);
    CHECK(c.rattlers == 4);
    CHECK(c.z == 0.0);
  }
}
