// Frictional decompressions: every accepted state balances forces and torques and obeys
// Coulomb; mu = 0 through the spring model matches the frictionless model; history and
// preparation variants; checkpoints carry the springs.
#include <algorithm>
#include <cmath>
#include <string>

#include <catch2/catch.hpp>

#include "loosepack/analysis/rattlers.hpp"
#include "loosepack/energy/system.hpp"
#include "loosepack/protocol/checkpoint.hpp"
#include "loosepack/protocol/decompression.hpp"
#include "test_helpers.hpp"

namespace loosepack {
namespace {

template <int D>
DecompressionConfig small_config(double mu, std::uint64_t seed) {
  DecompressionConfig c;
  c.dim = D;
  c.n = 64;
  c.mu = mu;
  c.seed = seed;
  c.phi_init = default_phi_init(D);
  // Frictional relaxations in 3D are slow to converge (soft modes of particles held by two
  // or three contacts): a coarser resolution keeps the fast suite fast.
  c.resolution = D == 2 ? 1e-5 : 1e-4;
  return c;
}

// The preparation's last relaxation, as the compression callback reports it.
template <int D>
std::pair<DecompressionProgress<D>, minimise::Summary> prepare_and_report(const DecompressionConfig& c) {
  minimise::Summary last;
  auto progress = prepare_decompression<D>(
      c, [&](const PackingMeasures&, const minimise::Summary& s, long) { last = s; });
  return {std::move(progress), last};
}

}  // namespace

TEMPLATE_TEST_CASE_SIG("every accepted frictional state balances forces and torques and obeys "
                       "Coulomb",
                       "[friction][protocol]", ((int D), D), 2, 3) {
  for (const char* prep : {"frictionless", "frictional"}) {
    auto config = small_config<D>(0.5, 3);
    config.prep = prep;
    INFO("prep " << prep);
    auto progress = prepare_decompression<D>(config);
    int accepted = 0;
    DecompressionHooks<D> hooks;
    hooks.after_step = [&](const DecompressionProgress<D>& p, const TrialReport& trial) {
      if (trial.outcome != TrialOutcome::Accepted) return;
      ++accepted;
      test::check_frictional_state(p.jammed, config.minimiser);
    };
    test::check_frictional_state(progress.jammed, config.minimiser);
    continue_decompression<D>(config, progress, hooks);
    CHECK(accepted >= 3);
    const auto result = decompression_result(config, progress);
    CHECK(result.fit.ok);
    // The springs of the last state are those of its contacts.
    CHECK_FALSE(progress.jammed.springs.empty());
  }
}

TEMPLATE_TEST_CASE_SIG("the quench's end state balances to the stopping rule before the "
                       "decompression starts",
                       "[friction][protocol][md]", ((int D), D), 2, 3) {
  for (const char* relaxation : {"md", "minimiser"}) {
    auto config = small_config<D>(0.5, 2);
    config.prep = "quench";
    config.prep_relaxation = relaxation;
    INFO("relaxation " << relaxation);
    long md_steps = 0;
    bool md_converged = false;
    auto progress = prepare_decompression<D>(config, {}, [&](const md::Progress& p, const md::Summary* end) {
      md_steps = p.step;
      if (end) md_converged = end->converged;
    });
    if (std::string(relaxation) == "md") {
      CHECK(md_steps > 0);
      CHECK(md_converged);
    } else {
      CHECK(md_steps == 0);
    }
    // Balanced under the Coulomb law, every spring within its cone, at phi_init.
    test::check_frictional_state(progress.jammed, config.minimiser);
    CHECK_FALSE(progress.jammed.springs.empty());
    CHECK(progress.trace.front().measures.phi == Approx(config.phi_init).epsilon(1e-12));
    CHECK(progress.trace.front().measures.pressure > 0.0);
  }
}

TEMPLATE_TEST_CASE_SIG("a decompression relaxed in outer passes of CG or lbfgs-lean on the "
                       "incremental potential accepts only states balanced under the Coulomb law",
                       "[friction][protocol][potential]", ((int D), D), 2, 3) {
  auto config = small_config<D>(0.5, 3);
  config.friction_solver = "passes";
  config.friction_method = GENERATE(minimise::Method::Cg, minimise::Method::LbfgsLean);
  INFO(minimise::to_string(config.friction_method));
  std::string why;
  REQUIRE(config.is_valid(&why));
  auto progress = prepare_decompression<D>(config);
  int accepted = 0;
  long passes = 0;
  DecompressionHooks<D> hooks;
  hooks.after_step = [&](const DecompressionProgress<D>& p, const TrialReport& trial) {
    passes += trial.summary.outer_passes;
    if (trial.outcome != TrialOutcome::Accepted) return;
    ++accepted;
    test::check_frictional_state(p.jammed, config.minimiser);
  };
  continue_decompression<D>(config, progress, hooks);
  CHECK(accepted >= 3);
  CHECK(passes > accepted);  // a pass ends on a commit, and another starts balanced or not
  const auto result = decompression_result(config, progress);
  CHECK(result.bracketed);
  CHECK(result.fit.ok);
}

TEST_CASE("CG, L-BFGS and Newton with friction need the passes solver", "[friction][protocol]") {
  auto config = small_config<3>(0.5, 3);
  std::string why;
  for (auto m : {minimise::Method::Cg, minimise::Method::Lbfgs, minimise::Method::LbfgsLean, minimise::Method::Newton}) {
    config.friction_method = m;
    config.friction_solver = "coulomb";
    CHECK_FALSE(config.is_valid(&why));
    CHECK(why.find("incremental potential") != std::string::npos);
    config.friction_solver = "passes";
    CHECK(config.is_valid(&why));
  }
  config.friction_solver = "other";
  CHECK_FALSE(config.is_valid(&why));
}

TEST_CASE("with a commit interval, relaxations commit their springs in rounds and every "
          "accepted state still balances and obeys Coulomb", "[friction][protocol]") {
  auto config = small_config<2>(0.5, 3);
  test::use_coulomb_fire(config);
  config.prep = "frictional";
  config.commit_interval = 300;  // short, so that most relaxations commit
  auto [progress, prep_last] = prepare_and_report<2>(config);
  // The preparation's last relaxation is relaxed in rounds too.
  INFO("preparation: " << prep_last.brief_report());
  REQUIRE(prep_last.force_evals > config.commit_interval);
  CHECK(prep_last.spring_commits >= 1);
  CHECK(prep_last.spring_commits <= prep_last.force_evals / config.commit_interval);
  long commits = 0, most = 0;
  DecompressionHooks<2> hooks;
  hooks.after_step = [&](const DecompressionProgress<2>& p, const TrialReport& trial) {
    if (trial.outcome == TrialOutcome::Finished) return;
    commits += trial.summary.spring_commits;
    // Rounds of commit_interval evaluations: one commit after each but the last.
    CHECK(trial.summary.spring_commits <= trial.summary.force_evals / config.commit_interval);
    CHECK(trial.summary.force_evals <= config.minimiser.max_force_evals);
    most = std::max(most, trial.summary.spring_commits);
    if (trial.outcome == TrialOutcome::Accepted) test::check_frictional_state(p.jammed, config.minimiser);
  };
  test::check_frictional_state(progress.jammed, config.minimiser);
  continue_decompression<2>(config, progress, hooks);
  CHECK(commits > 0);
  CHECK(most > 1);
  // Without friction there are no springs to commit: the same run, bit for bit.
  auto frictionless = small_config<2>(0.0, 3);
  auto with_interval = frictionless;
  with_interval.commit_interval = 300;
  auto a = prepare_decompression<2>(frictionless);
  auto b = prepare_decompression<2>(with_interval);
  continue_decompression<2>(frictionless, a, {});
  continue_decompression<2>(with_interval, b, {});
  CHECK(a.jammed.positions == b.jammed.positions);
  CHECK(a.force_evals == b.force_evals);
}

TEMPLATE_TEST_CASE_SIG("mu = 0 through the spring model gives the frictionless jamming point",
                       "[friction][protocol]", ((int D), D), 2, 3) {
  auto frictionless = small_config<D>(0.0, 2);
  auto spring = frictionless;
  spring.spring_model_at_zero_mu = true;
  auto a = prepare_decompression<D>(frictionless);
  auto b = prepare_decompression<D>(spring);
  continue_decompression<D>(frictionless, a, {});
  continue_decompression<D>(spring, b, {});
  const auto ra = decompression_result(frictionless, a);
  const auto rb = decompression_result(spring, b);
  REQUIRE(ra.fit.ok);
  REQUIRE(rb.fit.ok);
  CHECK(std::abs(ra.fit.phi_c - rb.fit.phi_c) <= 1e-4);
  CHECK(rb.last_jammed.sliding_fraction == 0.0);
}

TEST_CASE("history variants reset the springs at their interval", "[friction][protocol]") {
  CHECK(history_reset_interval("static") == 0);
  CHECK(history_reset_interval("none") == 1);
  CHECK(history_reset_interval("reset=7") == 7);
  std::string why;
  for (const char* bad : {"reset=0", "reset=", "reset=x", "reset=-2", "forever"}) {
    DecompressionConfig c;
    c.history = bad;
    CHECK_FALSE(c.is_valid(&why));
    CHECK(why.find("history") != std::string::npos);
  }
  DecompressionConfig c;
  c.mu = -0.1;
  CHECK_FALSE(c.is_valid(&why));
  CHECK(why.find("mu") != std::string::npos);

  // The same start decompressed with history kept, reset every 2 steps and none: the
  // springs carried into each step differ, and so do the states reached.
  std::vector<double> last_phi;
  for (const char* history : {"static", "reset=2", "none"}) {
    auto config = small_config<2>(1.0, 5);
    config.history = history;
    auto progress = prepare_decompression<2>(config);
    continue_decompression<2>(config, progress, {});
    REQUIRE(progress.trace.size() >= 3);
    last_phi.push_back(progress.trace.back().measures.phi);
  }
  CHECK(last_phi[0] != last_phi[2]);
}

TEST_CASE("a frictional checkpoint restores the springs bit for bit", "[friction][protocol]") {
  auto config = small_config<2>(0.3, 4);
  auto progress = prepare_decompression<2>(config);
  int steps = 0;
  DecompressionHooks<2> hooks;
  hooks.after_step = [&](const DecompressionProgress<2>& p, const TrialReport& trial) {
    if (trial.outcome != TrialOutcome::Accepted || ++steps != 3) return;
    const auto restored = progress_from_checkpoint<2>(checkpoint_json(config, p), "test");
    REQUIRE(restored.jammed.springs.size() == p.jammed.springs.size());
    for (std::size_t k = 0; k < p.jammed.springs.size(); ++k) {
      CHECK(restored.jammed.springs[k].i == p.jammed.springs[k].i);
      CHECK(restored.jammed.springs[k].j == p.jammed.springs[k].j);
      CHECK((restored.jammed.springs[k].spring - p.jammed.springs[k].spring).norm() == 0.0);
    }
    CHECK(restored.jammed.positions == p.jammed.positions);
  };
  continue_decompression<2>(config, progress, hooks);
  CHECK(steps >= 3);
}

TEST_CASE("a step grows at most twofold over the one accepted and a failed one is retried at half",
          "[friction][protocol]") {
  int after_accepted = 0, after_failed = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    auto config = small_config<2>(1.0, seed);
    test::use_coulomb_fire(config);
    // A short stall window makes trials fail far from the collapse too, where the step
    // proposed from the pressure is large.
    config.minimiser.stall_window = 1000;
    config.max_step = 2e-2;
    auto progress = prepare_decompression<2>(config);
    // (step of the trial, outcome), the step measured from the state it started from.
    std::vector<std::pair<double, TrialOutcome>> trials;
    DecompressionHooks<2> hooks;
    hooks.after_step = [&](const DecompressionProgress<2>& p, const TrialReport& trial) {
      if (trial.outcome == TrialOutcome::Finished) return;
      const auto& trace = p.trace;
      const double start = trial.outcome == TrialOutcome::Accepted
                               ? trace[trace.size() - 2].measures.phi
                               : trace.back().measures.phi;
      trials.emplace_back(start - trial.phi, trial.outcome);
    };
    continue_decompression<2>(config, progress, hooks);
    for (std::size_t m = 1; m < trials.size(); ++m) {
      INFO("seed " << seed << " trial " << m);
      const auto [previous, outcome] = trials[m - 1];
      if (outcome == TrialOutcome::Accepted) {
        CHECK(trials[m].first <= 2.0 * previous * (1.0 + 1e-9));
        ++after_accepted;
      } else {
        CHECK(trials[m].first == Approx(0.5 * previous).epsilon(1e-9));
        ++after_failed;
      }
    }
  }
  CHECK(after_failed > 0);
  CHECK(after_accepted > 0);
}

TEST_CASE("the frictional preparation relaxes its last state with several trial budgets",
          "[friction][protocol]") {
  // The evaluations the relaxation at phi_init needs, measured with an ample budget; the
  // intermediate relaxations keep their own budget (prep_max_evals) throughout.
  // (2D, mu = 0.01, seed 1: about 3e4 evaluations at phi_init against 2e2 for the start.)
  auto config = small_config<2>(0.01, 1);
  test::use_coulomb_fire(config);
  config.prep = "frictional";
  long needed = 0, start = -1;  // evaluations of the last step and of the relaxed start
  const CompressionCallback last_step = [&](const PackingMeasures&, const minimise::Summary& s, long total) {
    if (start < 0) start = total - s.force_evals;
    needed = s.force_evals;
  };
  config.minimiser.max_force_evals = 10'000'000;
  const auto ample = prepare_decompression<2>(config, last_step);
  // The start (loose, relaxed without friction) takes a trial's budget as well: it must not
  // be cut by the smaller budgets below.
  REQUIRE(needed / prep_final_budget_factor > start);
  // A trial budget of half that is enough for the preparation: same state, same count.
  config.minimiser.max_force_evals = needed / 2;
  long with_half = 0;
  const auto halved = prepare_decompression<2>(
      config, [&](const PackingMeasures&, const minimise::Summary& s, long) { with_half = s.force_evals; });
  CHECK(with_half == needed);
  CHECK(halved.jammed.positions == ample.jammed.positions);
  // Below a prep_final_budget_factor-th of it the preparation fails with a clear message,
  // handing over the state it reached: every particle, and springs on its contacts.
  config.minimiser.max_force_evals = needed / prep_final_budget_factor - 1;
  bool thrown = false;
  try {
    (void)prepare_decompression<2>(config);
  } catch (const PreparationUnconverged<2>& e) {
    thrown = true;
    CHECK_THAT(e.what(), Catch::Contains("the preparation at phi = ") && Catch::Contains("did not converge"));
    CHECK(e.state.size() == config.n);
    CHECK_FALSE(e.state.springs.empty());
    CHECK(e.state.positions != ample.jammed.positions);
  }
  CHECK(thrown);
}

}  // namespace loosepack

namespace loosepack {

TEST_CASE("where FIRE stalls in the last relaxation of the frictional preparation, damped dynamics "
          "converges it", "[friction][protocol]") {
  auto config = small_config<2>(0.01, 1);
  test::use_coulomb_fire(config);
  config.prep = "frictional";
  // FIRE stalls at its second uphill step in a row: an early stall, forced.
  config.minimiser.fire_n_negative_max = 1;
  const auto [progress, last] = prepare_and_report<2>(config);
  INFO(last.brief_report());
  CHECK(last.stalled_method == minimise::Method::Fire);
  CHECK(last.stalled_evals > 0);
  CHECK(last.method == minimise::Method::Damped);
  REQUIRE(last.converged());
  CHECK(last.force_evals > last.stalled_evals);
  CHECK(last.force_evals <= prep_final_budget_factor * config.minimiser.max_force_evals);
  CHECK(progress.trace.front().force_evals == last.force_evals);
  test::check_frictional_state(progress.jammed, config.minimiser);
}

TEST_CASE("a preparation whose last relaxation converges with FIRE does not use damped dynamics",
          "[friction][protocol]") {
  auto config = small_config<2>(0.01, 1);
  test::use_coulomb_fire(config);
  config.prep = "frictional";
  int at_phi_init = 0;
  const auto progress = prepare_decompression<2>(config, [&](const PackingMeasures& m, const minimise::Summary& s, long) {
    if (std::abs(m.phi - config.phi_init) < 1e-12) ++at_phi_init;
    CHECK(s.stalled_evals == 0);
    CHECK(s.method == minimise::Method::Fire);
  });
  CHECK(at_phi_init == 1);  // relaxed once: no springs committed at phi_init
  CHECK(std::abs(progress.trace.front().measures.phi - config.phi_init) < 1e-12);
}

TEST_CASE("where damped dynamics stalls too, the preparation commits its springs and relaxes again",
          "[friction][protocol]") {
  auto config = small_config<2>(0.01, 1);
  test::use_coulomb_fire(config);
  config.prep = "frictional";
  // Both methods stall early, forced: FIRE at its second uphill step in a row, either
  // after 20 iterations without a new best residual.
  config.minimiser.fire_n_negative_max = 1;
  config.minimiser.stall_window = 20;
  REQUIRE(config.commit_interval == 0);  // so that every commit follows a stall
  int at_phi_init = 0;
  minimise::Summary last;
  long total = 0;
  const auto progress = prepare_decompression<2>(config, [&](const PackingMeasures& m, const minimise::Summary& s, long evals) {
    if (std::abs(m.phi - config.phi_init) < 1e-12) ++at_phi_init;
    last = s;
    total = evals;
  });
  INFO(last.brief_report());
  CHECK(at_phi_init == 1);  // the commits are rounds of one relaxation
  CHECK(last.spring_commits >= 1);
  REQUIRE(last.converged());
  CHECK(last.force_evals <= prep_final_budget_factor * config.minimiser.max_force_evals);
  CHECK(progress.trace.front().force_evals == last.force_evals);
  CHECK(progress.force_evals == total);
  test::check_frictional_state(progress.jammed, config.minimiser);
}

TEST_CASE("2D N = 1024, mu = 0.01, seed 1: the preparation balances with the stall remedies",
          "[friction][protocol][validation]") {
  // The defaults of `loosepack decompress --dim 2 --mu 0.01 --prep frictional`. With an
  // absolute floor of 1e-14 FIRE stalled here (208,334 evaluations, residual 5.5e-6) and
  // damped dynamics finished it; with the round-off floor of the forces (6.7e-14 at this
  // box) the dilute start of the compression balances sooner, the path differs, and FIRE
  // converges after one commit. The remedies themselves are forced in the test above.
  auto config = test::frictional_config(2, 1024, 0.01, 1);
  test::use_coulomb_fire(config);
  config.prep = "frictional";
  config.commit_interval = 0;  // the stall remedies alone
  const auto [progress, last] = prepare_and_report<2>(config);
  INFO(last.brief_report());
  REQUIRE(last.converged());
  test::check_frictional_state(progress.jammed, config.minimiser);
}

}  // namespace loosepack

namespace loosepack {

TEST_CASE("2D N = 1024, mu = 0.001, seed 1: the frictional preparation on the Coulomb law "
          "converges, committing its springs where FIRE and damped dynamics stall",
          "[friction][protocol][validation]") {
  // The defaults of `loosepack decompress --dim 2 --mu 0.001 --prep frictional`, with FIRE
  // on the Coulomb law. With the round-off floor at 8 eps k_n L this preparation stalled in
  // FIRE and damped dynamics and needed a commit (a chain of six particles held the residual
  // at 1.2e-5, FIRE alone too over 4e6 evaluations); at 16 eps k_n L its compression
  // follows another path and FIRE balances it without one. The commit itself is forced in
  // "where damped dynamics stalls too, the preparation commits its springs and relaxes
  // again"; here the preparation must converge and balance, whichever remedy it takes.
  auto config = test::frictional_config(2, 1024, 0.001, 1);
  test::use_coulomb_fire(config);
  config.prep = "frictional";
  config.commit_interval = 0;  // so that every commit follows a stall of both methods
  const auto [progress, last] = prepare_and_report<2>(config);
  INFO(last.brief_report() << ", " << last.spring_commits << " spring commits");
  REQUIRE(last.converged());
  test::check_frictional_state(progress.jammed, config.minimiser);
}

}  // namespace loosepack

namespace loosepack {

TEST_CASE("commit_interval is saved with the config; configs written before it read as 0",
          "[friction][protocol][io]") {
  DecompressionConfig config;
  config.commit_interval = 50'000;
  auto j = config_to_json(config);
  CHECK(config_from_json(j).commit_interval == 50'000);
  j.erase("commit_interval");
  CHECK(config_from_json(j).commit_interval == 0);
  j["commit_interval"] = -1;
  CHECK_THROWS_WITH(config_from_json(j), Catch::Contains("commit interval must be >= 0, got -1"));
}

TEST_CASE("the frictional solver is saved with the config; configs written before it read as "
          "their method on the Coulomb law", "[friction][protocol][io]") {
  DecompressionConfig config;
  config.mu = 0.5;
  config.friction_method = minimise::Method::Newton;
  auto j = config_to_json(config);
  CHECK(config_from_json(j).friction_method == minimise::Method::Newton);
  CHECK(config_from_json(j).friction_solver == "passes");
  // Written before either existed: one method for every relaxation, on the Coulomb law.
  j.erase("friction_method");
  j.erase("friction_solver");
  j["method"] = "fire";
  const auto old = config_from_json(j);
  CHECK(old.friction_method == minimise::Method::Fire);
  CHECK(old.friction_solver == "coulomb");
  // Written with friction_solver but before friction_method: one method, in passes.
  j["method"] = "cg";
  j["friction_solver"] = "passes";
  CHECK(config_from_json(j).friction_method == minimise::Method::Cg);
  j["method"] = "fire";
  j["friction_solver"] = "coulomb";
  j["friction_method"] = "cg";
  CHECK_THROWS_WITH(config_from_json(j), Catch::Contains("needs an energy"));
}

TEST_CASE("the quench's settings are saved with the config; configs written before them read "
          "as the defaults", "[friction][protocol][io][md]") {
  DecompressionConfig config;
  config.mu = 1.0;
  config.prep = "quench";
  config.prep_relaxation = "minimiser";
  config.md.drag = 2e-3;
  config.md.restitution = 0.3;
  auto j = config_to_json(config);
  const auto back = config_from_json(j);
  CHECK(back.prep == "quench");
  CHECK(back.prep_relaxation == "minimiser");
  CHECK(back.md.drag == 2e-3);
  CHECK(back.md.restitution == 0.3);
  j.erase("prep_relaxation");
  j.erase("md");
  j["prep"] = "frictional";
  const auto old = config_from_json(j);
  CHECK(old.prep_relaxation == DecompressionConfig{}.prep_relaxation);
  CHECK(old.md.drag == md::Options{}.drag);
  j = config_to_json(config);
  j["md"]["time_step"] = 10.0;
  j["prep_relaxation"] = "md";
  CHECK_THROWS_WITH(config_from_json(j), Catch::Contains("stability bound"));
}

}  // namespace loosepack
