// Athermal quasistatic shear: the initial slope of the stress-strain curve against the
// Hessian's C_xyxy, the box shear carried past 1/2, a run killed and resumed against an
// uninterrupted one, frictional springs across the sheared faces and the Coulomb cone,
// and the refusals.
#include <cmath>

#include <catch2/catch.hpp>

#include "loosepack/core/errors.hpp"
#include "loosepack/energy/reference.hpp"
#include "loosepack/energy/system.hpp"
#include "loosepack/protocol/relax_state.hpp"
#include "loosepack/protocol/shear.hpp"
#include "loosepack/rigidity/moduli.hpp"
#include "test_helpers.hpp"

using namespace loosepack;

namespace {

ShearConfig newton_config(double step, double max) {
  ShearConfig c;
  c.strain_step = step;
  c.max_strain = max;
  c.relax.minimiser = "newton";
  c.relax.options.tol = 1e-14;
  c.relax.options.max_force_evals = 200000;
  return c;
}

bool same_rows(const ShearRow& a, const ShearRow& b) {
  return a.step == b.step && a.strain == b.strain && a.shear_stress == b.shear_stress &&
         a.normal_stress_difference == b.normal_stress_difference && a.measures.pressure == b.measures.pressure &&
         a.measures.energy_per_particle == b.measures.energy_per_particle && a.measures.contacts == b.measures.contacts &&
         a.measures.max_residual == b.measures.max_residual && a.converged == b.converged && a.event == b.event &&
         a.stress_drop == b.stress_drop && a.force_evals == b.force_evals;
}

}  // namespace

TEMPLATE_TEST_CASE_SIG("the initial slope of the stress-strain curve is the Hessian's C_xyxy",
                       "[shear]", ((int D), D), 2, 3) {
  ShearProgress<D> progress;
  progress.state = test::random_scene<D>(D == 2 ? 256 : 200, D == 2 ? 0.88 : 0.70, 3);
  const double step = 1e-7;
  run_shear(newton_config(step, 2 * step), progress);
  REQUIRE(progress.finished);
  REQUIRE(progress.trace.size() == 3);
  for (const auto& row : progress.trace) {
    CHECK(row.converged);
    CHECK(row.measures.contacts == progress.trace[0].measures.contacts);  // no contact changes
  }
  // C_xyxy of the relaxed start (step 0): relax it once more the same way.
  Packing<D> start = test::random_scene<D>(D == 2 ? 256 : 200, D == 2 ? 0.88 : 0.70, 3);
  relax_state(start, newton_config(step, step).relax);
  const double modulus = rigidity::elastic_constants(start)(0, 1, 0, 1);
  const auto& t = progress.trace;
  const double first = (t[1].shear_stress - t[0].shear_stress) / step;
  const double second = (t[2].shear_stress - t[1].shear_stress) / step;
  CAPTURE(D, modulus, first, second);
  CHECK(first == Approx(modulus).epsilon(1e-4));
  CHECK(second == Approx(modulus).epsilon(1e-4));
  CHECK(modulus > 0.0);
}

TEMPLATE_TEST_CASE_SIG("simple shear carries the box past 1/2 on the same lattice",
                       "[shear][lees_edwards]", ((int D), D), 2, 3) {
  Packing<D> p = test::random_scene<D>(600, D == 2 ? 0.86 : 0.66, 9);
  p.box.shear = 0.49;
  for (auto& x : p.positions) x = p.box.wrap(x);
  // The affine step by hand, the box left at 0.51 (outside the range the System takes; the
  // all-pairs reference's row-by-row minimum image holds for contacts at any shear).
  Packing<D> by_hand = p;
  by_hand.box.shear = 0.51;
  for (auto& x : by_hand.positions) x[0] += 0.02 * x[1];
  Packing<D> stepped = p;
  apply_simple_shear(stepped, 0.02);
  CHECK(stepped.box.shear == Approx(-0.49).epsilon(1e-15));
  System<D> system(stepped);
  Eigen::VectorXd f, f_ref;
  std::vector<std::pair<int, int>> expected;
  const double e = system.evaluate(System<D>::coordinates_of(stepped), f);
  const double e_ref = reference::energy_and_forces(by_hand, System<D>::coordinates_of(by_hand), f_ref, &expected);
  CHECK(system.totals().contacts == static_cast<int>(expected.size()));
  CHECK(e == Approx(e_ref).epsilon(1e-12));
  CHECK((f - f_ref).cwiseAbs().maxCoeff() <= 1e-12 * f_ref.cwiseAbs().maxCoeff());

  // Relaxed steps across the flip stay balanced.
  ShearProgress<D> progress;
  progress.state = p;
  ShearConfig c;
  c.strain_step = 0.01;
  c.max_strain = 0.04;
  run_shear(c, progress);
  for (const auto& row : progress.trace) {
    CHECK(row.converged);
    CHECK(row.measures.max_residual <= c.relax.options.tol);
  }
  CHECK(progress.state.box.shear == Approx(-0.47).epsilon(1e-12));
}

TEST_CASE("a shear run killed and resumed from its checkpoint equals an uninterrupted one", "[shear]") {
  ShearConfig c;
  c.strain_step = 2e-3;
  c.max_strain = 0.021;  // ten steps and a short last one
  REQUIRE(c.steps() == 11);
  const Packing<2> start = test::random_scene<2>(128, 0.86, 4);
  ShearProgress<2> whole;
  whole.state = start;
  run_shear(c, whole);
  REQUIRE(whole.finished);
  REQUIRE(whole.trace.size() == 12);
  CHECK(whole.trace.back().strain == 0.021);

  ShearProgress<2> killed;
  killed.state = start;
  run_shear<2>(c, killed, [](const ShearProgress<2>& p) { return p.trace.size() < 5; });
  REQUIRE(killed.trace.size() == 5);
  REQUIRE_FALSE(killed.finished);
  const std::string saved = shear_checkpoint_json(c, killed).dump();
  const auto checkpoint = nlohmann::json::parse(saved);
  const ShearConfig config = shear_config_from_json(checkpoint.at("config"), "checkpoint");
  ShearProgress<2> resumed = shear_progress_from_checkpoint<2>(checkpoint, "checkpoint");
  run_shear(config, resumed);
  REQUIRE(resumed.finished);
  REQUIRE(resumed.trace.size() == whole.trace.size());
  for (std::size_t k = 0; k < whole.trace.size(); ++k) {
    CAPTURE(k);
    CHECK(same_rows(resumed.trace[k], whole.trace[k]));
  }
  CHECK(resumed.state.box.shear == whole.state.box.shear);
  CHECK(resumed.state.positions == whole.state.positions);
  CHECK(resumed.force_evals == whole.force_evals);
}

TEST_CASE("shear refuses bad settings and frictional states, naming the value", "[shear]") {
  const auto refused = [](auto edit, const std::string& message) {
    ShearConfig c;
    edit(c);
    std::string why;
    CHECK_FALSE(c.is_valid(&why));
    CHECK_THAT(why, Catch::Contains(message));
  };
  refused([](ShearConfig& c) { c.strain_step = 0.0; }, "--strain-step must be a finite number > 0, got 0");
  refused([](ShearConfig& c) { c.strain_step = -1e-3; }, "got -0.001");
  refused([](ShearConfig& c) { c.strain_step = std::nan(""); }, "--strain-step must be a finite number > 0, got nan");
  refused([](ShearConfig& c) { c.max_strain = 0.0; }, "--max-strain must be a finite number > 0, got 0");
  refused([](ShearConfig& c) { c.max_strain = INFINITY; }, "got inf");
  refused([](ShearConfig& c) { c.event_drop = -1.0; }, "--event-drop must be a finite number >= 0, got -1");
  refused([](ShearConfig& c) { c.relax.minimiser = "simplex"; }, "simplex");
}

TEST_CASE("a frictional contact across the sheared faces takes up the same spring as inside the box",
          "[shear][friction]") {
  // Two pairs with the same separation r = x_i - x_j = (-0.5, -0.8): one inside the box,
  // one through the images across the y faces.
  Packing<2> p;
  p.box.side = 10.0;
  p.mu = 0.5;
  p.diameters = {1.0, 1.0, 1.0, 1.0};
  p.positions = {{3.0, 5.0}, {3.5, 5.8}, {7.0, 9.6}, {7.5, 0.4}};
  const double dgamma = 1e-3;
  apply_simple_shear(p, dgamma);
  REQUIRE(p.springs.size() == 2);
  // Sticking: the spring is the affine displacement u = dgamma r_y e_x in the tangent
  // plane of the sheared contact, r + u.
  const Vec<2> r(-0.5, -0.8), u(dgamma * r[1], 0.0);
  const Vec<2> n = (r + u).normalized();
  const Vec<2> expected = u - u.dot(n) * n;
  for (const auto& s : p.springs) {
    CAPTURE(s.i, s.j, s.spring.transpose(), expected.transpose());
    CHECK((s.spring - expected).norm() <= 1e-12 * expected.norm());
  }
  CHECK(p.box.shear == dgamma);
}

TEST_CASE("frictional shear keeps every state balanced within the Coulomb cone", "[shear][friction]") {
  ShearProgress<2> progress;
  progress.state = test::random_scene<2>(128, 0.86, 2);
  progress.state.mu = 0.5;
  ShearConfig c;
  c.strain_step = 2e-3;
  c.max_strain = 0.016;
  run_shear<2>(c, progress, [&](const ShearProgress<2>& p) {
    const ShearRow& row = p.trace.back();
    CAPTURE(row.step);
    CHECK(row.converged);
    CHECK(row.measures.max_residual <= c.relax.options.tol);
    System<2, SpringTangential> system(p.state);
    for (const auto& contact : system.contacts(System<2, SpringTangential>::coordinates_of(p.state)))
      CHECK(contact.tangential_force.norm() <= (1.0 + 1e-9) * p.state.mu * contact.normal_force);
    return true;
  });
  REQUIRE(progress.finished);
  CHECK(progress.trace.back().measures.sliding_fraction >= 0.0);
  CHECK(std::abs(progress.state.box.shear - 0.016) < 1e-15);
}

TEST_CASE("a frictional shear run killed and resumed equals an uninterrupted one", "[shear][friction]") {
  ShearConfig c;
  c.strain_step = 2e-3;
  c.max_strain = 0.012;
  Packing<2> start = test::random_scene<2>(128, 0.86, 6);
  start.mu = 1.0;
  ShearProgress<2> whole;
  whole.state = start;
  run_shear(c, whole);
  ShearProgress<2> killed;
  killed.state = start;
  run_shear<2>(c, killed, [](const ShearProgress<2>& p) { return p.trace.size() < 4; });
  const auto checkpoint = nlohmann::json::parse(shear_checkpoint_json(c, killed).dump());
  ShearProgress<2> resumed = shear_progress_from_checkpoint<2>(checkpoint, "checkpoint");
  run_shear(shear_config_from_json(checkpoint.at("config"), "checkpoint"), resumed);
  REQUIRE(resumed.trace.size() == whole.trace.size());
  for (std::size_t k = 0; k < whole.trace.size(); ++k) {
    CAPTURE(k);
    CHECK(same_rows(resumed.trace[k], whole.trace[k]));
  }
  CHECK(resumed.state.positions == whole.state.positions);
  REQUIRE(resumed.state.springs.size() == whole.state.springs.size());
  for (std::size_t k = 0; k < whole.state.springs.size(); ++k)
    CHECK(resumed.state.springs[k].spring == whole.state.springs[k].spring);
}
