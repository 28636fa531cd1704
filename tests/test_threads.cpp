// Threads change who computes what, never the result: the fixed blocks of every sum, the
// threaded force loop against the one-thread loop, and whole minimisations, bit for bit.
#include <cstring>
#include <random>
#include <vector>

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

// Sets the thread count for one scope.
class ThreadCount {
 public:
  explicit ThreadCount(int count) : saved_(parallel::threads()) { parallel::set_threads(count); }
  ~ThreadCount() { parallel::set_threads(saved_); }

 private:
  int saved_;
};


}  // namespace

TEST_CASE("fixed blocks cover every term once, one block up to 2^14 terms", "[threads]") {
  for (Eigen::Index n : {Eigen::Index{0}, Eigen::Index{1}, Eigen::Index{16384}, Eigen::Index{16385},
                         Eigen::Index{49152}, Eigen::Index{100003}, Eigen::Index{1} << 26}) {
    const parallel::Blocks b = parallel::blocks_of(n);
    CAPTURE(n, b.count, b.size);
    if (n <= 16384) {
      CHECK(b.count == 1);
      CHECK(b.end(0, n) == n);
      continue;
    }
    CHECK(b.count > 1);
    CHECK(b.count <= parallel::max_blocks);
    CHECK(b.size % 8 == 0);
    CHECK(b.begin(0) == 0);
    CHECK(b.end(b.count - 1, n) == n);
    CHECK(b.begin(b.count - 1) < n);  // no empty block
  }
}

TEST_CASE("dot products: Eigen's up to 2^14 terms, block sums above, the same for any thread count",
          "[threads]") {
  const Eigen::VectorXd small_a = random_vector(12000, 1), small_b = random_vector(12000, 2);
  CHECK(same_bits(parallel::dot(small_a, small_b), small_a.dot(small_b)));
  CHECK(same_bits(parallel::squared_norm(small_a), small_a.squaredNorm()));

  // The fused passes sum one block as Eigen's reductions over a segment: those are the
  // whole vector's to the bit.
  for (Eigen::Index m : {Eigen::Index{1}, Eigen::Index{7}, Eigen::Index{3072}, Eigen::Index{6145}, Eigen::Index{16384}}) {
    const Eigen::VectorXd u = random_vector(m, 5), w = random_vector(m, 6);
    CHECK(same_bits(u.segment(0, m).dot(w.segment(0, m)), u.dot(w)));
    CHECK(same_bits(u.segment(0, m).squaredNorm(), u.squaredNorm()));
  }

  const Eigen::Index n = 70001;
  const Eigen::VectorXd a = random_vector(n, 3), b = random_vector(n, 4);
  // The definition: each block in Eigen's order, the blocks in turn.
  const parallel::Blocks blocks = parallel::blocks_of(n);
  double expected = 0.0;
  for (Eigen::Index k = 0; k < blocks.count; ++k) {
    const Eigen::Index begin = blocks.begin(k), length = blocks.end(k, n) - begin;
    const double part = a.segment(begin, length).dot(b.segment(begin, length));
    expected = k == 0 ? part : expected + part;
  }
  for (int threads : {1, 2, 3, 7}) {
    ThreadCount scope(threads);
    CAPTURE(threads);
    CHECK(same_bits(parallel::dot(a, b), expected));
    CHECK(same_bits(parallel::squared_norm(a), parallel::dot(a, a)));
    CHECK(std::abs(parallel::dot(a, b) - a.dot(b)) <= 1e-12 * a.norm() * b.norm());
  }

  Eigen::VectorXd with_nan = a;
  with_nan[n - 5] = std::numeric_limits<double>::quiet_NaN();
  for (int threads : {1, 2}) {
    ThreadCount scope(threads);
    CHECK(parallel::all_finite(a));
    CHECK_FALSE(parallel::all_finite(with_nan));
  }
}

namespace {

// Forces, energy, pressure and contacts of several evaluations along a path that reselects
// and rebuilds the list, with a given thread count.
template <int D>
struct Evaluations {
  std::vector<Eigen::VectorXd> forces;
  std::vector<double> energies, pressures;
  std::vector<int> contacts;
};

template <int D>
Evaluations<D> evaluate_along_path(const Packing<D>& p, int threads) {
  ThreadCount scope(threads);
  System<D> system(p);
  Eigen::VectorXd x = System<D>::coordinates_of(p);
  const Eigen::VectorXd drift = 0.03 * random_vector(x.size(), 9);
  Evaluations<D> out;
  for (int step = 0; step < 12; ++step) {
    Eigen::VectorXd f;
    out.energies.push_back(system.evaluate(x, f));
    out.forces.push_back(f);
    out.pressures.push_back(system.totals().pressure);
    out.contacts.push_back(system.totals().contacts);
    x += drift;  // 0.03 a step: reselections every step, a rebuild within the path
  }
  return out;
}

template <int D>
void check_force_loop_threads(int n, double phi) {
  const Packing<D> p = test::random_scene<D>(n, phi, 5);
  const Evaluations<D> one = evaluate_along_path(p, 1);
  {
    // Enough candidates for several blocks, so that two threads take the threaded loop.
    System<D> system(p);
    Eigen::VectorXd f;
    system.evaluate(System<D>::coordinates_of(p), f);
    REQUIRE(parallel::blocks_of(static_cast<Eigen::Index>(system.neighbour_list().candidates().size())).count > 1);
  }
  for (int threads : {2, 3}) {
    CAPTURE(D, threads);
    const Evaluations<D> many = evaluate_along_path(p, threads);
    for (std::size_t k = 0; k < one.forces.size(); ++k) {
      CAPTURE(k);
      CHECK(same_bits(one.forces[k], many.forces[k]));
      CHECK(same_bits(one.energies[k], many.energies[k]));
      CHECK(same_bits(one.pressures[k], many.pressures[k]));
      CHECK(one.contacts[k] == many.contacts[k]);
    }
  }
  // And the loop is right: Newton's third law holds to round-off.
  CHECK(one.forces.back().reshaped(D, n).rowwise().sum().norm() <= 1e-9);
}

}  // namespace

TEST_CASE("the threaded force loop gives the one-thread loop's bits", "[threads]") {
  check_force_loop_threads<3>(6000, 0.66);
  check_force_loop_threads<2>(9000, 0.88);
}

TEST_CASE("FIRE, CG and lbfgs-lean run the same bits on any thread count", "[threads]") {
  const Packing<3> p = test::random_scene<3>(6000, 0.66, 2);
  minimise::Options o;
  o.max_force_evals = 400;
  for (auto method : {minimise::Method::Fire, minimise::Method::Cg, minimise::Method::LbfgsLean}) {
    std::vector<Eigen::VectorXd> ends;
    std::vector<minimise::Summary> summaries;
    for (int threads : {1, 2, 3}) {
      ThreadCount scope(threads);
      System<3> system(p);
      Eigen::VectorXd x = System<3>::coordinates_of(p);
      summaries.push_back(minimise::minimise(method, system, x, o));
      ends.push_back(x);
    }
    CAPTURE(std::string(minimise::to_string(method)));
    REQUIRE(summaries[0].force_evals > 100);
    for (std::size_t k = 1; k < ends.size(); ++k) {
      CHECK(same_bits(ends[0], ends[k]));
      CHECK(summaries[0].force_evals == summaries[k].force_evals);
      CHECK(summaries[0].iterations == summaries[k].iterations);
      CHECK(same_bits(summaries[0].energy, summaries[k].energy));
      CHECK(same_bits(summaries[0].max_force, summaries[k].max_force));
    }
  }
}
