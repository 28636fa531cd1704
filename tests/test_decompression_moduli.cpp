// decompress --moduli: the elastic constants of every accepted state of a frictionless
// decompression, as analyse reports them for that state; one per trace row, kept through a
// checkpoint; G/B falls towards the jamming point.
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "loosepack/io/packing_output.hpp"
#include "loosepack/io/state_json.hpp"
#include "loosepack/protocol/checkpoint.hpp"
#include "loosepack/protocol/decompression.hpp"
#include "loosepack/rigidity/analyse.hpp"
#include "loosepack/rigidity/moduli.hpp"

namespace loosepack {
namespace {

DecompressionConfig moduli_config() {
  DecompressionConfig c;
  c.dim = 2;
  c.n = 128;
  c.seed = 1;
  c.phi_init = default_phi_init(2);
  c.resolution = 1e-5;
  c.moduli = true;
  return c;
}

// The lines of a CSV text with the last column (seconds) cut off.
std::vector<std::string> timeless_lines(const std::string& csv) {
  std::vector<std::string> lines;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);) lines.push_back(line.substr(0, line.rfind(',')));
  return lines;
}

// The first k cells of a CSV line.
std::string first_cells(const std::string& line, int k) {
  std::size_t at = 0;
  for (int i = 0; i < k && at != std::string::npos; ++i) at = line.find(',', at + 1);
  return line.substr(0, at);
}

struct StopHere {};

}  // namespace

TEST_CASE("a frictionless decompression with moduli gives every accepted state the elastic "
          "constants analyse reports for it",
          "[moduli][protocol]") {
  const DecompressionConfig config = moduli_config();
  auto progress = prepare_decompression<2>(config);
  int checked = 0;
  const auto check_last = [&](const DecompressionProgress<2>& p) {
    REQUIRE(p.moduli.size() == p.trace.size());
    const StateModuli& m = p.moduli.back();
    const auto report = rigidity::analyse_rigidity(p.jammed);
    INFO("step " << p.trace.back().step << ", phi " << p.trace.back().measures.phi);
    // Where analyse has moduli the row has them, and the other way round.
    REQUIRE(m.bulk.has_value() == report.bulk_modulus.has_value());
    if (!m.bulk) return;
    const auto e = rigidity::elastic_constants(p.jammed);
    CHECK(*m.bulk == e.bulk());
    CHECK(*m.shear == e.shear());
    CHECK(*m.bulk_affine == e.bulk_affine());
    CHECK(*m.shear_affine == e.shear_affine());
    CHECK(*m.bulk == *report.bulk_modulus);
    CHECK(*m.shear == *report.shear_modulus);
    CHECK(*m.bulk > 0.0);
    // Relaxation only lowers the moduli.
    CHECK(*m.bulk <= *m.bulk_affine * (1.0 + 1e-12));
    CHECK(*m.shear <= *m.shear_affine * (1.0 + 1e-12));
    CHECK(m.seconds >= 0.0);
    ++checked;
  };
  check_last(progress);
  DecompressionHooks<2> hooks;
  hooks.after_step = [&](const DecompressionProgress<2>& p, const TrialReport& trial) {
    if (trial.outcome == TrialOutcome::Accepted) check_last(p);
  };
  continue_decompression<2>(config, progress, hooks);
  REQUIRE(progress.moduli.size() == progress.trace.size());
  REQUIRE(progress.trace.size() >= 10);
  // Every accepted state of a converged frictionless run is a balanced rigid minimum.
  CHECK(checked == static_cast<int>(progress.trace.size()));

  // G/B falls towards the jamming point, about as z - z_c. At this size single states scatter
  // widely, some with G < 0 (a fixed box leaves states unstable to shear): compare means, far
  // from z_c and near it.
  const double z_c = decompression_result(config, progress).fit.z_c;
  double far = 0.0, near = 0.0;
  int far_count = 0, near_count = 0;
  for (std::size_t k = 0; k < progress.trace.size(); ++k) {
    const double dz = progress.trace[k].measures.z - z_c;
    const double ratio = *progress.moduli[k].shear / *progress.moduli[k].bulk;
    if (dz > 0.2) {
      far += ratio;
      ++far_count;
    } else if (dz < 0.05) {
      near += ratio;
      ++near_count;
    }
  }
  REQUIRE(far_count >= 3);
  REQUIRE(near_count >= 3);
  INFO("mean G/B " << far / far_count << " at z - z_c > 0.2, " << near / near_count << " below 0.05");
  CHECK(far / far_count > 0.03);
  CHECK(far / far_count > 3.0 * std::abs(near / near_count));

  // moduli.csv: a row per trace row, with the trace's step, phi, pressure and z.
  const auto trace_lines = timeless_lines(trace_csv(progress.trace));
  const auto moduli_lines = timeless_lines(moduli_csv(progress.trace, progress.moduli));
  REQUIRE(moduli_lines.size() == trace_lines.size());
  CHECK(moduli_lines[0] ==
        "step,phi,pressure,z,bulk_modulus,shear_modulus,bulk_modulus_affine,shear_modulus_affine");
  for (std::size_t k = 1; k < trace_lines.size(); ++k) {
    // trace.csv: step,phi,pressure,energy_per_particle,z,...
    const std::string t = trace_lines[k];
    const std::string z = first_cells(t, 5).substr(first_cells(t, 4).size() + 1);
    CHECK(first_cells(moduli_lines[k], 4) == first_cells(t, 3) + "," + z);
  }
}

TEST_CASE("a decompression with moduli stopped at a checkpoint and resumed gives the moduli of "
          "an uninterrupted one",
          "[moduli][protocol]") {
  const DecompressionConfig config = moduli_config();
  auto whole = prepare_decompression<2>(config);
  continue_decompression<2>(config, whole, {});
  REQUIRE(whole.trace.size() >= 8);

  // The checkpoint as the CLI writes it after the fifth accepted step, then a stop.
  nlohmann::json saved;
  auto killed = prepare_decompression<2>(config);
  DecompressionHooks<2> hooks;
  hooks.after_step = [&](const DecompressionProgress<2>& p, const TrialReport&) {
    saved = checkpoint_json(config, p);
    if (p.trace.size() == 6) throw StopHere{};
  };
  CHECK_THROWS_AS(continue_decompression<2>(config, killed, hooks), StopHere);
  const std::string text = saved.dump();
  auto resumed = progress_from_checkpoint<2>(nlohmann::json::parse(text), "checkpoint");
  REQUIRE(resumed.moduli.size() == 6);
  const auto resumed_config = config_from_json(nlohmann::json::parse(text).at("config"));
  CHECK(resumed_config.moduli);
  continue_decompression<2>(resumed_config, resumed, {});
  CHECK(timeless_lines(moduli_csv(resumed.trace, resumed.moduli)) ==
        timeless_lines(moduli_csv(whole.trace, whole.moduli)));
  CHECK(timeless_lines(trace_csv(resumed.trace)) == timeless_lines(trace_csv(whole.trace)));
  // The moduli of a checkpoint are read back bit for bit, seconds included.
  const auto reread = progress_from_checkpoint<2>(
      nlohmann::json::parse(checkpoint_json(config, resumed).dump()), "checkpoint");
  REQUIRE(reread.moduli.size() == whole.moduli.size());
  for (std::size_t k = 0; k < whole.moduli.size(); ++k) {
    CHECK(reread.moduli[k].bulk == whole.moduli[k].bulk);
    CHECK(reread.moduli[k].shear_affine == whole.moduli[k].shear_affine);
    CHECK(reread.moduli[k].seconds == resumed.moduli[k].seconds);
  }

  // A relaxation leaves positions outside the box; the checkpoint wraps them. The moduli
  // are those of the wrapped state, so the same bits before and after a resume.
  Packing<2> unwrapped = whole.jammed;
  for (std::size_t i = 0; i < unwrapped.positions.size(); i += 3) unwrapped.positions[i][0] += unwrapped.box.side;
  for (std::size_t i = 1; i < unwrapped.positions.size(); i += 5) unwrapped.positions[i][1] -= unwrapped.box.side;
  const Packing<2> held = state_from_json<2>(packing_state_json(unwrapped), "state");
  const StateModuli a = state_moduli(unwrapped), b = state_moduli(held);
  REQUIRE(a.bulk);
  CHECK(*a.bulk == *b.bulk);
  CHECK(*a.shear == *b.shear);
  CHECK(*a.bulk_affine == *b.bulk_affine);
  CHECK(*a.shear_affine == *b.shear_affine);

  SECTION("a config without moduli (an older run) reads as none, and a checkpoint's moduli "
          "must match its config") {
    nlohmann::json old = nlohmann::json::parse(text);
    old["config"].erase("moduli");
    CHECK_FALSE(config_from_json(old["config"]).moduli);
    CHECK_THROWS_WITH(progress_from_checkpoint<2>(old, "old"),
                      Catch::Contains("progress.moduli is given, and the config computes no moduli"));
    old["progress"].erase("moduli");
    CHECK(progress_from_checkpoint<2>(old, "old").moduli.empty());
    nlohmann::json missing = nlohmann::json::parse(text);
    missing["progress"].erase("moduli");
    CHECK_THROWS_WITH(progress_from_checkpoint<2>(missing, "missing"),
                      Catch::Contains("progress.moduli is missing"));
    nlohmann::json short_list = nlohmann::json::parse(text);
    short_list["progress"]["moduli"].erase(0);
    CHECK_THROWS_WITH(progress_from_checkpoint<2>(short_list, "short"),
                      Catch::Contains("one per trace row"));
    nlohmann::json half = nlohmann::json::parse(text);
    half["progress"]["moduli"][0]["shear_modulus"] = nullptr;
    CHECK_THROWS_WITH(progress_from_checkpoint<2>(half, "half"), Catch::Contains("all numbers or all null"));
  }
}

TEST_CASE("moduli are refused with friction", "[moduli][protocol]") {
  DecompressionConfig c = moduli_config();
  std::string why;
  CHECK(c.is_valid(&why));
  c.mu = 0.5;
  CHECK_FALSE(c.is_valid(&why));
  CHECK_THAT(why, Catch::Contains("--moduli needs a frictionless run (mu = 0)") && Catch::Contains("0.5"));
  c.mu = 0.0;
  c.spring_model_at_zero_mu = true;
  CHECK_FALSE(c.is_valid(&why));
}

}  // namespace loosepack
