// Mode counts and the lowest eigenvalue on diagonal matrices, whose spectra are exact.
#include <vector>

#include <fmt/format.h>

#include <catch2/catch.hpp>

#include "loosepack/rigidity/spectrum.hpp"
#include "loosepack/rigidity/suitesparse.hpp"

using namespace loosepack::rigidity;

namespace {

SparseMatrix diagonal(const std::vector<double>& values) {
  SparseMatrix h(static_cast<Eigen::Index>(values.size()), static_cast<Eigen::Index>(values.size()));
  std::vector<Triplet> t;
  for (std::size_t k = 0; k < values.size(); ++k)
    t.emplace_back(static_cast<std::int64_t>(k), static_cast<std::int64_t>(k), values[k]);
  h.setFromTriplets(t.begin(), t.end());
  return h;
}

// 300 eigenvalues: `negative` below zero, two zero modes, then 1, 1.001, 1.002, ...
std::vector<double> spectrum_with(const std::vector<double>& negative) {
  std::vector<double> values = negative;
  values.push_back(0.0);
  values.push_back(1e-13);
  for (int k = 0; values.size() < 300; ++k) values.push_back(1.0 + 0.001 * k);
  return values;
}

}  // namespace

TEST_CASE("the lowest eigenvalue above zero is found next to zero and negative modes", "[rigidity]") {
  SuiteSparse ss;
  const SparseMatrix h = diagonal(spectrum_with({-0.5, -0.2}));
  const Eigen::MatrixXd no_kernel(h.rows(), 0);
  const ModeCount modes = count_modes(ss, h, no_kernel, 1e-10);
  CHECK(modes.negative == 2);
  CHECK(modes.zero == 2);
  const LowestEigenvalue lowest = lowest_eigenvalue(ss, h, no_kernel, modes);
  REQUIRE(lowest.value.has_value());
  CHECK(*lowest.value == Approx(1.0).epsilon(1e-8));
  CHECK(lowest.note.empty());
}

TEST_CASE("Lanczos gives up after its budget of solves and says so", "[rigidity]") {
  // A negative mode just below -tol maps to 1 / (lambda + tol) = -1e12: the wanted end of
  // the shifted spectrum is then a relative sliver of it, and Lanczos converges slowly.
  SuiteSparse ss;
  const SparseMatrix h = diagonal(spectrum_with({-0.5, -1.000001e-10, -1.00001e-10}));
  const Eigen::MatrixXd no_kernel(h.rows(), 0);
  const ModeCount modes = count_modes(ss, h, no_kernel, 1e-10);
  REQUIRE(modes.negative == 3);
  const int budget = 100;
  const LowestEigenvalue cut = lowest_eigenvalue(ss, h, no_kernel, modes, 64, budget);
  CHECK(cut.operations == budget);
  CHECK_FALSE(cut.value.has_value());
  CHECK(cut.note == fmt::format("not computed: Lanczos did not converge within {} solves", budget));
  // With the default budget the same matrix converges: the budget is what stopped it.
  const LowestEigenvalue full = lowest_eigenvalue(ss, h, no_kernel, modes);
  CHECK(full.operations > budget);
  REQUIRE(full.value.has_value());
  CHECK(*full.value == Approx(1.0).epsilon(1e-8));
}
