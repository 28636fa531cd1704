// Jammed packings from the decompression protocol: rigid, at least isostatic, and losing
// exactly one degree of rigidity per contact deleted once the self-stresses are used up.
#include <algorithm>
#include <random>

#include <catch2/catch.hpp>

#include "loosepack/core/errors.hpp"
#include "loosepack/protocol/decompression.hpp"
#include "loosepack/rigidity/analyse.hpp"
#include "loosepack/rigidity/suitesparse.hpp"
#include "test_helpers.hpp"
#include "test_rigidity_helpers.hpp"

using namespace loosepack;
using namespace loosepack::rigidity;

namespace {

template <int D>
Packing<D> jammed_packing(int n, std::uint64_t seed) {
  DecompressionConfig config;
  config.dim = D;
  config.n = n;
  config.seed = seed;
  config.phi_init = default_phi_init(D);
  auto progress = prepare_decompression<D>(config);
  continue_decompression<D>(config, progress, {});
  return progress.jammed;
}

}  // namespace

TEMPLATE_TEST_CASE_SIG("a frictionless jammed packing is rigid and at least isostatic",
                       "[rigidity]", ((int D), D), 2, 3) {
  const Packing<D> p = jammed_packing<D>(D == 2 ? 64 : 128, 1);
  const ContactNetwork<D> net = frictionless_network(p);
  const RigidityReport rep = analyse_network(net);
  CHECK(rep.max_residual < 1e-6);  // a relaxed state
  CHECK(rep.floppy_modes == 0);
  CHECK(rep.backbone_contacts >= rep.isostatic_contacts);
  CHECK(rep.isostatic_contacts == D * (rep.backbone_particles - 1) + 1);
  CHECK(rep.hessian_zero_modes == 0);
  CHECK(rep.hessian_negative_modes == 0);
  CHECK(rep.verdict != Verdict::Hypostatic);

  // Against dense references: the SVD rank and the spectrum without translations.
  const auto dofs = DofMap<D>::reduced(test::rattlers_of(net), false);
  CHECK(test::dense_rank(compatibility_matrix(net, dofs)) == rep.rank);
  const Eigen::VectorXd spectrum = test::dense_spectrum(net);
  CHECK(test::count_below(spectrum, rep.zero_eigenvalue_tolerance) == 0);
  REQUIRE(rep.lowest_eigenvalue.has_value());
  CHECK(*rep.lowest_eigenvalue == Approx(spectrum[0]).epsilon(1e-8));
}

TEST_CASE("deleting contacts beyond the self-stresses adds one floppy mode each", "[rigidity]") {
  const Packing<2> p = jammed_packing<2>(64, 1);
  ContactNetwork<2> net = frictionless_network(p);
  const auto dofs = DofMap<2>::reduced(test::rattlers_of(net), false);
  // Only backbone contacts: those with a rattler carry no column anyway.
  std::erase_if(net.contacts, [&](const auto& c) { return !dofs.includes(c.i) || !dofs.includes(c.j); });
  SuiteSparse ss;
  auto floppy = [&](const ContactNetwork<2>& n) {
    const SparseMatrix c = compatibility_matrix(n, dofs);
    const auto rank = ss.qr_rank(c).rank;
    REQUIRE(rank == test::dense_rank(c));
    return dofs.size() - rank;
  };
  REQUIRE(floppy(net) == 0);
  const auto constraints = static_cast<std::int64_t>(net.contacts.size());
  const std::int64_t self_stresses = constraints - dofs.size();
  REQUIRE(self_stresses >= 1);  // the contact forces themselves are one

  // Greedy: delete contacts in a shuffled order, keeping each deletion that leaves the
  // packing rigid. Exactly self_stresses of them can go.
  std::mt19937 rng(7);
  std::shuffle(net.contacts.begin(), net.contacts.end(), rng);
  ContactNetwork<2> kept = net;
  kept.contacts.clear();
  std::size_t next = 0;
  std::int64_t deleted = 0;
  for (; next < net.contacts.size() && deleted < self_stresses; ++next) {
    ContactNetwork<2> trial = kept;
    trial.contacts.insert(trial.contacts.end(), net.contacts.begin() + static_cast<long>(next) + 1,
                          net.contacts.end());
    if (floppy(trial) == 0) {
      ++deleted;
    } else {
      kept.contacts.push_back(net.contacts[next]);
    }
  }
  kept.contacts.insert(kept.contacts.end(), net.contacts.begin() + static_cast<long>(next),
                       net.contacts.end());
  CHECK(deleted == self_stresses);
  REQUIRE(floppy(kept) == 0);
  REQUIRE(static_cast<std::int64_t>(kept.contacts.size()) == dofs.size());  // rigid, no stress

  // Now every row is independent: each further deletion frees exactly one mode.
  for (int k = 1; k <= 12; ++k) {
    kept.contacts.erase(kept.contacts.begin() + static_cast<long>(rng() % kept.contacts.size()));
    CHECK(floppy(kept) == k);
  }
}

TEST_CASE("states without a rigid backbone are refused as bad input", "[rigidity]") {
  SECTION("no contacts") {
    Packing<2> p;
    p.box.side = 10.0;
    p.diameters = {1.0, 1.0};
    p.positions = {Vec<2>(1.0, 1.0), Vec<2>(5.0, 5.0)};
    CHECK_THROWS_AS(analyse_rigidity(p), InputError);
    CHECK_THROWS_WITH(analyse_rigidity(p), Catch::Contains("no contacts"));
  }
  SECTION("contacts, but every particle a rattler") {
    const Packing<3> p = test::random_scene<3>(64, 0.2, 3);
    REQUIRE(!frictionless_network(p).contacts.empty());
    CHECK_THROWS_WITH(analyse_rigidity(p), Catch::Contains("every particle is a rattler"));
  }
}
