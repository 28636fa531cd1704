#include "loosepack/rigidity/analyse.hpp"

#include <algorithm>
#include <chrono>
#include <utility>

#include <fmt/format.h>

#include "loosepack/analysis/rattlers.hpp"
#include "loosepack/core/errors.hpp"
#include "loosepack/rigidity/compatibility.hpp"
#include "loosepack/rigidity/contact_kinematics.hpp"
#include "loosepack/rigidity/dof_map.hpp"
#include "loosepack/rigidity/hessian.hpp"
#include "loosepack/rigidity/moduli.hpp"
#include "loosepack/rigidity/spectrum.hpp"
#include "loosepack/rigidity/suitesparse.hpp"

namespace loosepack::rigidity {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Largest net force or torque / R on any particle, relative to the mean normal force.
template <int D>
double max_residual(const ContactNetwork<D>& net) {
  constexpr int R = rotation_dofs<D>;
  std::vector<Vec<D>> force(static_cast<std::size_t>(net.particles), Vec<D>::Zero());
  using Torque = Eigen::Matrix<double, R, 1>;
  std::vector<Torque> torque(static_cast<std::size_t>(net.particles), Torque::Zero());
  double sum_fn = 0.0;
  for (const auto& c : net.contacts) {
    const Vec<D> f = c.normal_force * c.normal + c.tangential_force;
    force[c.i] += f;
    force[c.j] -= f;
    const Torque g = rotation_lever<D>(c.normal).transpose() * c.tangential_force;
    torque[c.i] += g;
    torque[c.j] += g;
    sum_fn += c.normal_force;
  }
  double largest = 0.0;
  for (std::size_t i = 0; i < force.size(); ++i)
    largest = std::max({largest, force[i].norm(), torque[i].norm()});
  return sum_fn > 0.0 ? largest * static_cast<double>(net.contacts.size()) / sum_fn : 0.0;
}

Verdict verdict_of(const RigidityReport& r) {
  if (r.floppy_modes > 0 || r.hessian_zero_modes > 0 || r.hessian_negative_modes > 0 ||
      r.excess_constraints < 0)
    return Verdict::Hypostatic;
  return r.excess_constraints == 0 ? Verdict::Isostatic : Verdict::Hyperstatic;
}

}  // namespace

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::Isostatic: return "isostatic";
    case Verdict::Hyperstatic: return "hyperstatic";
    case Verdict::Hypostatic: return "hypostatic";
  }
  return "?";
}

template <int D>
RigidityReport analyse_network(const ContactNetwork<D>& net, const RigidityOptions& options) {
  const auto t0 = Clock::now();
  RigidityReport r;
  r.dim = D;
  r.particles = net.particles;
  r.mu = net.mu;
  r.frictional = net.frictional;
  r.contacts = static_cast<int>(net.contacts.size());
  if (net.contacts.empty())
    throw InputError("the state has no contacts (no two particles overlap): there is nothing "
                     "rigid to analyse");
  const Coordination coordination = coordination_of(net);
  r.rattlers = coordination.rattlers;
  r.backbone_particles = net.particles - coordination.rattlers;
  r.backbone_contacts = coordination.backbone_contacts;
  r.z = coordination.z;
  if (r.backbone_particles == 0)
    throw InputError(fmt::format("every particle is a rattler ({}; {} contacts): no rigid "
                                 "backbone to analyse",
                                 rattler_rule_description(D, net.frictional), r.contacts));
  for (const auto& c : net.contacts)
    if (c.sliding && !coordination.rattler[c.i] && !coordination.rattler[c.j]) ++r.sliding_contacts;
  r.max_residual = max_residual(net);

  auto t = Clock::now();
  const DofMap<D> dofs = DofMap<D>::reduced(coordination.rattler, net.frictional);
  const SparseMatrix c = compatibility_matrix(net, dofs);
  SparseMatrix h = stiffness_matrix(net, dofs);
  if (net.frictional) {
    r.hessian_asymmetry = relative_asymmetry(h);
    h = symmetric_part(h);
  }
  r.seconds.assembly = since(t);
  r.dofs = dofs.size();
  r.constraints = c.rows();

  SuiteSparse ss;
  t = Clock::now();
  const QrRank qr = ss.qr_rank(c, options.rank_tolerance);
  r.seconds.rank = since(t);
  r.rank = qr.rank;
  r.rank_tolerance = qr.tolerance;
  r.rank_dropped_norm = qr.dropped_norm;
  r.floppy_modes = r.dofs - r.rank;
  r.self_stresses = r.constraints - r.rank;

  t = Clock::now();
  const double stiffness = net.frictional ? std::max(net.kn, net.kt) : net.kn;
  const ModeCount modes = count_modes(ss, h, dofs.translations(), options.zero_eigenvalue * stiffness);
  r.seconds.factorisation = since(t);
  r.hessian_zero_modes = modes.zero;
  r.hessian_negative_modes = modes.negative;
  r.zero_eigenvalue_tolerance = modes.tolerance;
  // The eigenvalues need the translations projected out rather than a particle pinned, and
  // single-particle modes every coordinate of each particle.
  const DofMap<D> free_dofs = DofMap<D>::reduced(coordination.rattler, net.frictional, false);
  r.local_floppy_modes =
      local_floppy_modes(compatibility_matrix(net, free_dofs), free_dofs, net.particles);
  t = Clock::now();
  SparseMatrix h_free = stiffness_matrix(net, free_dofs);
  if (net.frictional) h_free = symmetric_part(h_free);
  const LowestEigenvalue lowest = lowest_eigenvalue(ss, h_free, free_dofs.translations(), modes,
                                                    options.max_skipped_modes);
  r.seconds.eigenvalue = since(t);
  r.lowest_eigenvalue = lowest.value;
  r.lowest_eigenvalue_note = lowest.note;

  // constraints = dofs + 1 at the isostatic point (the +1 is the box, DESIGN.md section 5).
  r.excess_constraints = r.constraints - (r.dofs + 1);
  r.isostatic_contacts = static_cast<double>(r.dofs + 1 + (net.frictional ? (D - 1) * r.sliding_contacts : 0)) /
                         (net.frictional ? D : 1);
  r.excess_contacts = r.backbone_contacts - r.isostatic_contacts;
  const double n_m = static_cast<double>(r.sliding_contacts) / r.backbone_particles;
  r.z_iso = net.frictional ? D + 1 + 2.0 * (D - 1) * n_m / D : 2.0 * D;
  r.verdict = verdict_of(r);
  r.seconds.total = since(t0);
  return r;
}

template <int D>
RigidityReport analyse_rigidity(const Packing<D>& packing, const RigidityOptions& options) {
  const auto t0 = Clock::now();
  const ContactNetwork<D> net = contact_network(packing);
  const double network_seconds = since(t0);
  RigidityReport r = analyse_network(net, options);
  r.seconds.network = network_seconds;
  r.seconds.total += network_seconds;
  // The moduli are the response of a minimum: of a balanced state with a rigid backbone.
  if (!net.frictional && r.max_residual <= moduli_max_residual && r.floppy_modes == 0 &&
      r.hessian_zero_modes == 0 && r.hessian_negative_modes == 0) {
    const auto t = Clock::now();
    const ElasticConstants<D> e = elastic_constants(net, packing.box.volume());
    r.bulk_modulus = e.bulk();
    r.bulk_modulus_affine = e.bulk_affine();
    r.shear_modulus = e.shear();
    r.shear_modulus_affine = e.shear_affine();
    r.elastic_tensor.assign(D * D, std::vector<double>(D * D));
    for (int row = 0; row < D * D; ++row)
      for (int col = 0; col < D * D; ++col)
        r.elastic_tensor[static_cast<std::size_t>(row)][static_cast<std::size_t>(col)] = e.relaxed(row, col);
    r.seconds.moduli = since(t);
    r.seconds.total += r.seconds.moduli;
  }
  return r;
}

template <int D>
std::optional<ElasticConstants<D>> minimum_elastic_constants(const Packing<D>& packing,
                                                             const RigidityOptions& options) {
  if (packing.frictional()) return std::nullopt;
  const ContactNetwork<D> net = frictionless_network(packing);
  if (net.contacts.empty() || max_residual(net) > moduli_max_residual) return std::nullopt;
  const Coordination coordination = coordination_of(net);
  if (coordination.rattlers == net.particles) return std::nullopt;
  const DofMap<D> dofs = DofMap<D>::reduced(coordination.rattler, false);
  SuiteSparse ss;
  try {
    const ModeCount modes =
        count_modes(ss, stiffness_matrix(net, dofs), dofs.translations(), options.zero_eigenvalue * net.kn);
    if (modes.zero > 0 || modes.negative > 0) return std::nullopt;
    return elastic_constants(net, packing.box.volume());
  } catch (const RunError&) {  // an LDL^T pivot exactly zero: a mode at the tolerance
    return std::nullopt;
  } catch (const InputError&) {  // the Cholesky at zero failed after all
    return std::nullopt;
  }
}

nlohmann::json to_json(const RigidityReport& r) {
  nlohmann::json j = {
      {"dim", r.dim},
      {"n", r.particles},
      {"mu", r.mu},
      {"frictional", r.frictional},
      {"rattlers", r.rattlers},
      {"backbone_particles", r.backbone_particles},
      {"contacts", r.contacts},
      {"backbone_contacts", r.backbone_contacts},
      {"sliding_contacts", r.sliding_contacts},
      {"dofs", r.dofs},
      {"constraints", r.constraints},
      {"rank", r.rank},
      {"rank_tolerance", r.rank_tolerance},
      {"rank_dropped_norm", r.rank_dropped_norm},
      {"floppy_modes", r.floppy_modes},
      {"local_floppy_modes", r.local_floppy_modes},
      {"self_stresses", r.self_stresses},
      {"hessian_zero_modes", r.hessian_zero_modes},
      {"hessian_negative_modes", r.hessian_negative_modes},
      {"zero_eigenvalue_tolerance", r.zero_eigenvalue_tolerance},
      {"lowest_eigenvalue", r.lowest_eigenvalue ? nlohmann::json(*r.lowest_eigenvalue) : nlohmann::json()},
      {"hessian_asymmetry", r.hessian_asymmetry},
      {"bulk_modulus", r.bulk_modulus ? nlohmann::json(*r.bulk_modulus) : nlohmann::json()},
      {"bulk_modulus_affine", r.bulk_modulus_affine ? nlohmann::json(*r.bulk_modulus_affine) : nlohmann::json()},
      {"shear_modulus", r.shear_modulus ? nlohmann::json(*r.shear_modulus) : nlohmann::json()},
      {"shear_modulus_affine", r.shear_modulus_affine ? nlohmann::json(*r.shear_modulus_affine) : nlohmann::json()},
      {"elastic_tensor", r.elastic_tensor.empty() ? nlohmann::json() : nlohmann::json(r.elastic_tensor)},
      {"z", r.z},
      {"z_iso", r.z_iso},
      {"isostatic_contacts", r.isostatic_contacts},
      {"excess_contacts", r.excess_contacts},
      {"excess_constraints", r.excess_constraints},
      {"max_residual", r.max_residual},
      {"verdict", to_string(r.verdict)},
      {"seconds",
       {{"network", r.seconds.network},
        {"assembly", r.seconds.assembly},
        {"rank", r.seconds.rank},
        {"factorisation", r.seconds.factorisation},
        {"eigenvalue", r.seconds.eigenvalue},
        {"moduli", r.seconds.moduli},
        {"total", r.seconds.total}}},
  };
  if (!r.lowest_eigenvalue_note.empty()) j["lowest_eigenvalue_note"] = r.lowest_eigenvalue_note;
  return j;
}

std::string format_report(const RigidityReport& r) {
  std::string out;
  auto line = [&out](const std::string& name, const std::string& value) {
    out += fmt::format("  {:<28} {}\n", name, value);
  };
  out += fmt::format("rigidity of a {}D {} packing, N = {}\n", r.dim,
                     r.frictional ? fmt::format("frictional (mu = {})", r.mu) : "frictionless",
                     r.particles);
  line("rattlers", fmt::format("{} (N' = {})", r.rattlers, r.backbone_particles));
  line("contacts (backbone / all)", fmt::format("{} / {}", r.backbone_contacts, r.contacts));
  if (r.frictional) line("sliding contacts", fmt::format("{}", r.sliding_contacts));
  line("z", fmt::format("{:.4f} (z_iso {:.4f})", r.z, r.z_iso));
  line("degrees of freedom", fmt::format("{} (translations removed)", r.dofs));
  line("constraints", fmt::format("{}", r.constraints));
  line("rank (SPQR)", fmt::format("{} (tolerance {:.3g})", r.rank, r.rank_tolerance));
  line("floppy modes", fmt::format("{} ({} of single particles, the others held fixed)",
                                    r.floppy_modes, r.local_floppy_modes));
  line("self-stresses", fmt::format("{}", r.self_stresses));
  line("Hessian zero / negative", fmt::format("{} / {} (|lambda| < {:.3g})", r.hessian_zero_modes,
                                              r.hessian_negative_modes, r.zero_eigenvalue_tolerance));
  line("lowest eigenvalue", r.lowest_eigenvalue ? fmt::format("{:.6g}", *r.lowest_eigenvalue)
                                                : r.lowest_eigenvalue_note);
  line("isostatic contacts", fmt::format("{:.6g} (excess {:.6g}; constraints {:+d})",
                                         r.isostatic_contacts, r.excess_contacts,
                                         static_cast<long long>(r.excess_constraints)));
  line("bulk modulus B", r.bulk_modulus ? fmt::format("{:.6g} (affine {:.6g})", *r.bulk_modulus,
                                                      *r.bulk_modulus_affine)
                                        : "- (frictionless, balanced to 1e-6, rigid backbone only)");
  if (r.shear_modulus)
    line("shear modulus G", fmt::format("{:.6g} (affine {:.6g}; G/B {:.4g})", *r.shear_modulus,
                                        *r.shear_modulus_affine, *r.shear_modulus / *r.bulk_modulus));
  line("max residual", fmt::format("{:.3g} (of the mean normal force)", r.max_residual));
  line("verdict", to_string(r.verdict));
  line("seconds", fmt::format("{:.3f} (assembly {:.3f}, rank {:.3f}, factorisation {:.3f}, "
                              "eigenvalue {:.3f}, moduli {:.3f})", r.seconds.total, r.seconds.assembly,
                              r.seconds.rank, r.seconds.factorisation, r.seconds.eigenvalue,
                              r.seconds.moduli));
  return out;
}

template RigidityReport analyse_network<2>(const ContactNetwork<2>&, const RigidityOptions&);
template RigidityReport analyse_network<3>(const ContactNetwork<3>&, const RigidityOptions&);
template RigidityReport analyse_rigidity<2>(const Packing<2>&, const RigidityOptions&);
template RigidityReport analyse_rigidity<3>(const Packing<3>&, const RigidityOptions&);
template std::optional<ElasticConstants<2>> minimum_elastic_constants<2>(const Packing<2>&, const RigidityOptions&);
template std::optional<ElasticConstants<3>> minimum_elastic_constants<3>(const Packing<3>&, const RigidityOptions&);

}  // namespace loosepack::rigidity
