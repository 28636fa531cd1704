#include <random>

#include <catch2/catch.hpp>

#include "loosepack/energy/reference.hpp"
#include "loosepack/energy/system.hpp"
#include "test_helpers.hpp"

using namespace loosepack;

namespace {

template <int D>
std::vector<std::pair<int, int>> list_contacts(System<D>& system, const Eigen::VectorXd& x) {
  std::vector<std::pair<int, int>> out;
  for (const auto& c : system.contacts(x)) out.emplace_back(c.i, c.j);
  return out;
}

template <int D>
std::vector<std::pair<int, int>> reference_contacts(const Packing<D>& p, const Eigen::VectorXd& x) {
  std::vector<std::pair<int, int>> out;
  Eigen::VectorXd f;
  reference::energy_and_forces(p, x, f, &out);
  return out;
}

}  // namespace

TEMPLATE_TEST_CASE_SIG("neighbour list finds exactly the contacts of the O(N^2) reference",
                       "[neighbour]", ((int D), D), 2, 3) {
  // n = 20 gives fewer than three cells per side (the all-pairs path); 40 to 2000 the cells.
  const int n = GENERATE(20, 40, 400, 2000);
  const double phi = GENERATE(0.5, 0.9);
  const auto p = test::random_scene<D>(n, phi, static_cast<std::uint64_t>(n));
  System<D> system(p);
  Eigen::VectorXd x = System<D>::coordinates_of(p);
  CHECK(list_contacts(system, x) == reference_contacts(p, x));

  // Random walks of many skins, some crossing the box: the list must rebuild as needed.
  std::mt19937_64 rng(99);
  std::normal_distribution<double> step(0.0, 0.1);
  for (int sweep = 0; sweep < 30; ++sweep) {
    for (Eigen::Index k = 0; k < x.size(); ++k) x[k] += step(rng);
    REQUIRE(list_contacts(system, x) == reference_contacts(p, x));
  }
  x.array() += 1.7 * p.box.side;  // far outside the box, unwrapped
  CHECK(list_contacts(system, x) == reference_contacts(p, x));
  CHECK(system.neighbour_list().builds() > 1);
}

TEMPLATE_TEST_CASE_SIG("neighbour list keeps its contacts across small moves without a rebuild",
                       "[neighbour]", ((int D), D), 2, 3) {
  const auto p = test::random_scene<D>(500, 0.8, 4);
  System<D> system(p);
  Eigen::VectorXd x = System<D>::coordinates_of(p);
  system.contacts(x);
  const long builds = system.neighbour_list().builds();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> kick(-0.05, 0.05);  // |move| < skin / 2
  for (Eigen::Index k = 0; k < x.size(); ++k) x[k] += kick(rng) / std::sqrt(double(D));
  CHECK(list_contacts(system, x) == reference_contacts(p, x));
  CHECK(system.neighbour_list().builds() == builds);
}
