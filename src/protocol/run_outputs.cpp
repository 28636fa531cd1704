#include "loosepack/protocol/run_outputs.hpp"

#include <new>

#include <fmt/format.h>

#include "loosepack/analysis/contact_statistics.hpp"
#include "loosepack/analysis/force_distributions.hpp"
#include "loosepack/analysis/rattlers.hpp"
#include "loosepack/build_info.hpp"
#include "loosepack/core/errors.hpp"
#include "loosepack/core/memory_limit.hpp"
#include "loosepack/io/atomic_file.hpp"
#include "loosepack/io/packing_output.hpp"
#include "loosepack/protocol/checkpoint.hpp"
#include "loosepack/rigidity/analyse.hpp"

namespace loosepack {

nlohmann::json decompression_summary_json(const DecompressionConfig& c, const DecompressionResult& r) {
  const auto& m = r.last_jammed;
  const int backbone = c.n - m.rattlers;
  // DESIGN.md section 5: frictionless D (N' - 1) + 1; frictional z_iso N' / 2 with
  // z_iso = D + 1 + 2 (D - 1) n_m / D and n_m the mobilised contacts per non-rattler.
  const double isostatic =
      c.mu > 0.0 ? 0.5 * (c.dim + 1) * backbone + (c.dim - 1.0) * m.sliding_contacts / c.dim
                 : static_cast<double>(c.dim * (backbone - 1) + 1);
  return {
      {"loosepack", {{"version", LOOSEPACK_VERSION}, {"commit", LOOSEPACK_COMMIT}}},
      {"dim", c.dim},
      {"n", c.n},
      {"mu", c.mu},
      {"seed", c.seed},
      {"phi_init", c.phi_init},
      {"size_distribution", c.size_distribution},
      {"prep", c.prep},
      {"prep_relaxation", c.prep == "quench" ? nlohmann::json(c.prep_relaxation) : nlohmann::json()},
      {"history", c.history},
      {"minimiser", minimise::to_string(c.method)},
      {"friction_minimiser", c.mu > 0.0 ? nlohmann::json(minimise::to_string(c.friction_method)) : nlohmann::json()},
      {"friction_solver", c.mu > 0.0 ? nlohmann::json(c.friction_solver) : nlohmann::json()},
      {"phi_c", r.fit.phi_c},
      {"phi_c_err", r.fit.phi_c_err},
      {"z_c", r.fit.z_c},
      {"z_c_err", r.fit.z_c_err},
      {"fit",
       {{"points", r.fit.points},
        {"pressure_max", r.fit.window_pressure_max},
        {"phi_min", r.fit.window_phi_min},
        {"phi_max", r.fit.window_phi_max},
        {"pressure_slope", r.fit.pressure_slope},
        {"z_slope", r.fit.z_slope},
        {"model", "p = a (phi - phi_c); z = z_c + b p^(1/2)"}}},
      {"steps", r.steps},
      {"trials", r.trials},
      {"unjammed_trials", r.unjammed_trials},
      {"unconverged_trials", r.unconverged_trials},
      {"force_evaluations", r.force_evals},
      {"wall_seconds", r.wall_seconds},
      {"converged", r.converged},
      // Frictional runs near their collapse often end the second way: the fit is still valid.
      {"ending", r.bracketed ? "bracketed: a trial below the resolution unjammed"
                             : "unresolved: the trials below the resolution did not balance "
                               "within their budget (stalled or budget exhausted)"},
      {"resolution", c.resolution},
      // The unjamming lies between these two; phi_c above is the extrapolation p -> 0.
      {"unjamming_bracket",
       {{"phi_jammed", m.phi}, {"pressure_jammed", m.pressure}, {"phi_unjammed", r.phi_unjammed}}},
      {"rattler_rule", rattler_rule_description(c.dim, c.mu > 0.0)},
      {"last_jammed",
       {{"phi", m.phi},
        {"pressure", m.pressure},
        {"energy_per_particle", m.energy_per_particle},
        {"z", m.z},
        {"contacts", m.contacts},
        {"backbone_contacts", m.backbone_contacts},
        {"rattlers", m.rattlers},
        {"sliding_fraction", m.sliding_fraction},
        {"sliding_threshold_zeta", sliding_zeta},
        {"mean_zeta", m.mean_zeta},
        {"mobilised_contacts", m.sliding_contacts},
        {"max_residual", m.max_residual},
        {"isostatic_contacts", isostatic},
        {"excess_contacts", m.backbone_contacts - isostatic}}},
  };
}

template <int D>
nlohmann::json rigidity_summary(const Packing<D>& p) {
  const double need = rigidity_bytes(D, p.size(), p.frictional());
  if (const auto free = available_memory_bytes(); free && need > *free)
    return {{"error", fmt::format("skipped: the analysis needs about {}, {} is available; run "
                                  "loosepack analyse on jammed.json on a larger machine",
                                  format_bytes(need), format_bytes(*free))}};
  try {
    return rigidity::to_json(rigidity::analyse_rigidity(p));
  } catch (const InputError& e) {
    return {{"error", e.what()}};
  } catch (const RunError& e) {  // a factorisation that broke down: the run is kept all the same
    return {{"error", e.what()}};
  } catch (const std::bad_alloc&) {
    return {{"error", "skipped: out of memory in the analysis"}};
  }
}

template <int D>
nlohmann::json final_summary(const DecompressionConfig& config, const DecompressionProgress<D>& progress) {
  nlohmann::json summary = decompression_summary_json(config, decompression_result(config, progress));
  // The rigidity of the last jammed state (DESIGN.md section 5), as `loosepack analyse`.
  summary["rigidity"] = rigidity_summary(progress.jammed);
  return summary;
}

template <int D>
void write_checkpoint(const std::filesystem::path& dir, const DecompressionConfig& config,
                      const DecompressionProgress<D>& progress, const std::optional<std::string>& dump) {
  nlohmann::json checkpoint = checkpoint_json(config, progress);
  if (dump) checkpoint["dump"] = *dump;
  write_file_atomically(dir / "checkpoint.json", checkpoint.dump());
}

template <int D>
void write_accepted_states(const std::filesystem::path& dir, const DecompressionProgress<D>& progress) {
  write_file_atomically(dir / "trace.csv", trace_csv(progress.trace));
  if (!progress.moduli.empty()) write_file_atomically(dir / "moduli.csv", moduli_csv(progress.trace, progress.moduli));
  write_packing_state(dir / "jammed.json", progress.jammed);
}

template <int D>
void write_final_outputs(const std::filesystem::path& dir, const DecompressionProgress<D>& progress,
                         const nlohmann::json& summary) {
  for (const auto& [name, csv] : force_distribution_csvs(progress.jammed))
    write_file_atomically(dir / name, csv);
  write_file_atomically(dir / "summary.json", summary.dump(2) + "\n");
}

#define LOOSEPACK_INSTANTIATE_RUN_OUTPUTS(D)                                                                   \
  template nlohmann::json rigidity_summary<D>(const Packing<D>&);                                  \
  template nlohmann::json final_summary<D>(const DecompressionConfig&, const DecompressionProgress<D>&); \
  template void write_checkpoint<D>(const std::filesystem::path&, const DecompressionConfig&,      \
                                    const DecompressionProgress<D>&, const std::optional<std::string>&); \
  template void write_accepted_states<D>(const std::filesystem::path&, const DecompressionProgress<D>&); \
  template void write_final_outputs<D>(const std::filesystem::path&, const DecompressionProgress<D>&, \
                                       const nlohmann::json&);
LOOSEPACK_INSTANTIATE_RUN_OUTPUTS(2)
LOOSEPACK_INSTANTIATE_RUN_OUTPUTS(3)
#undef LOOSEPACK_INSTANTIATE_RUN_OUTPUTS

}  // namespace loosepack
