// A system in its internal order (System::use_internal_order) sees the same coordinates
// under other indices: its forces are the input order's, permuted, bit for bit, and a
// minimisation that runs in it hands back its result in the input order.
#include <cstring>
#include <stdexcept>

#include <catch2/catch.hpp>

#include <Eigen/Core>

#include "loosepack/core/parallel.hpp"
#include "loosepack/energy/system.hpp"
#include "loosepack/minimise/minimise.hpp"
#include "test_helpers.hpp"

namespace {

using namespace loosepack;
using test::random_vector;
using test::same_bits;

// Evaluations along a path that reselects and rebuilds the list, in both orders.
template <int D, class T>
void check_same_forces(const Packing<D>& p, int threads) {
  const int saved = parallel::threads();
  parallel::set_threads(threads);
  System<D, T> input(p), internal(p);
  internal.use_internal_order(true);
  Eigen::VectorXd x = System<D, T>::coordinates_of(p) + 0.01 * random_vector(input.size(), 3);
  const Eigen::VectorXd drift = 0.03 * random_vector(x.size(), 4);
  for (int step = 0; step < 6; ++step) {
    CAPTURE(D, T::has_springs, threads, step);
    Eigen::VectorXd f, g;
    const double e = input.evaluate(x, f);
    const Eigen::VectorXd y = internal.to_internal_order(x);
    REQUIRE(same_bits(internal.to_input_order(y), x));
    const double e_internal = internal.evaluate(y, g);
    CHECK(std::memcmp(&e, &e_internal, sizeof e) == 0);
    CHECK(same_bits(internal.to_input_order(g), f));
    CHECK(input.totals().contacts == internal.totals().contacts);
    CHECK(input.max_block_norm(f) == internal.max_block_norm(g));
    x += drift;
  }
  parallel::set_threads(saved);
}

}  // namespace

TEST_CASE("in the internal order the forces are the input order's, permuted", "[forces]") {
  Packing<3> p3 = test::random_scene<3>(6000, 0.66, 7);
  Packing<2> p2 = test::random_scene<2>(9000, 0.88, 7);
  for (int threads : {1, 2}) {
    check_same_forces<3, NoTangential>(p3, threads);
    check_same_forces<2, NoTangential>(p2, threads);
  }
  // With springs: the rotations are permuted too, and the torques come back with them.
  p3.mu = 0.5;
  p2.mu = 0.5;
  check_same_forces<3, SpringTangential>(p3, 2);
  check_same_forces<2, SpringTangential>(p2, 2);
}

TEST_CASE("a large system is minimised in its internal order and handed back in the input order",
          "[minimise]") {
  const Packing<3> p = test::random_scene<3>(6000, 0.66, 8);
  System<3> system(p);
  REQUIRE(system.prefers_internal_order());
  REQUIRE_FALSE(System<3>(test::random_scene<3>(1024, 0.66, 8)).prefers_internal_order());
  minimise::Options o;
  o.tol = 1e-6;
  o.max_force_evals = 100000;
  for (auto method : {minimise::Method::Fire, minimise::Method::Cg, minimise::Method::LbfgsLean}) {
    CAPTURE(std::string(minimise::to_string(method)));
    Eigen::VectorXd x = System<3>::coordinates_of(p);
    const minimise::Summary s = minimise::minimise(method, system, x, o);
    REQUIRE(s.converged());
    CHECK_FALSE(system.in_internal_order());
    // The input-order system balances at the returned x as the minimiser reported.
    System<3> fresh(p);
    Eigen::VectorXd f;
    fresh.evaluate(x, f);
    CHECK(fresh.max_block_norm(f) == Approx(s.max_force).epsilon(1e-6));
    CHECK(fresh.max_block_norm(f) <= o.tol * fresh.force_scale());
  }
  // A minimisation cut short by an exception leaves the system in the input order.
  Eigen::VectorXd x = System<3>::coordinates_of(p);
  const minimise::Callback interrupt = [](const minimise::Progress& progress) -> bool {
    if (progress.iteration == 5) throw std::runtime_error("interrupted");
    return true;
  };
  CHECK_THROWS_AS(minimise::minimise(minimise::Method::Fire, system, x, o, interrupt), std::runtime_error);
  CHECK_FALSE(system.in_internal_order());
}
