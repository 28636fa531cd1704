#pragma once
// Rigidity and isostaticity of a state (DESIGN.md section 5): constraints against degrees
// of freedom, checked against the rank of the rigidity matrix (SPQR) and the zero modes of
// the Hessian (CHOLMOD, Sylvester's law of inertia), rattlers and global translations
// removed.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "loosepack/core/packing.hpp"
#include "loosepack/rigidity/moduli.hpp"
#include "loosepack/rigidity/network.hpp"

namespace loosepack::rigidity {

enum class Verdict {
  Isostatic,    // rigid, constraints = degrees of freedom + 1 (the box)
  Hyperstatic,  // rigid, more constraints than that
  Hypostatic,   // floppy or unstable: floppy modes, Hessian modes at or below zero, or
                // fewer constraints than the isostatic count
};
const char* to_string(Verdict v);

struct RigidityOptions {
  double rank_tolerance = -1.0;  // SPQR's; < 0 takes its default 20 (m + n) eps max |column|
  double zero_eigenvalue = 1e-10;  // |lambda| below this times max(k_n, k_t) counts as zero
  int max_skipped_modes = 64;      // lowest eigenvalue only if at most this many zero modes
};

struct RigidityTimings {
  double network = 0.0;        // contacts from the positions, rattlers
  double assembly = 0.0;       // rigidity matrix and Hessian from triplets
  double rank = 0.0;           // SPQR
  double factorisation = 0.0;  // CHOLMOD, for the mode counts
  double eigenvalue = 0.0;     // shift-invert Lanczos
  double moduli = 0.0;         // elastic constants (rigidity/moduli.hpp)
  double total = 0.0;
};

struct RigidityReport {
  int dim = 0;
  int particles = 0;
  double mu = 0.0;
  bool frictional = false;
  int rattlers = 0;
  int backbone_particles = 0;  // N' = N - N_r
  int contacts = 0;            // all, rattlers included
  int backbone_contacts = 0;   // N_c' between non-rattlers
  int sliding_contacts = 0;    // N_m: fully mobilised contacts between non-rattlers
  std::int64_t dofs = 0;       // (D + R) N' - D: translations removed (R = 0 frictionless)
  std::int64_t constraints = 0;  // N_c' frictionless; D per sticking + 1 per sliding contact
  std::int64_t rank = 0;
  double rank_tolerance = 0.0;
  double rank_dropped_norm = 0.0;
  std::int64_t floppy_modes = 0;   // dofs - rank
  // Of those, the ones of single particles moving with all others held fixed (with friction
  // in 3D: one per sphere with two sticking contacts, rolling along the groove between them).
  std::int64_t local_floppy_modes = 0;
  std::int64_t self_stresses = 0;  // constraints - rank
  std::int64_t hessian_zero_modes = 0;
  std::int64_t hessian_negative_modes = 0;
  double zero_eigenvalue_tolerance = 0.0;
  std::optional<double> lowest_eigenvalue;  // smallest Hessian eigenvalue above the tolerance
  std::string lowest_eigenvalue_note;
  // Frictionless states with a rigid backbone (rigidity/moduli.hpp); empty otherwise.
  std::optional<double> bulk_modulus, bulk_modulus_affine, shear_modulus, shear_modulus_affine;
  // C_ijkl at row i D + j, column k D + l (D^2 x D^2), positions relaxed.
  std::vector<std::vector<double>> elastic_tensor;
  double hessian_asymmetry = 0.0;  // max |H - H^T| / max |H| (frictional only)
  double z = 0.0;                  // 2 N_c' / N'
  // Isostatic counts. The exact one for this packing: constraints = dofs + 1, i.e.
  // N_c = D (N' - 1) + 1 frictionless, and N_c = (dofs + 1 + (D - 1) N_m) / D frictional.
  // z_iso is DESIGN.md's large-N count: D + 1 frictionless, D + 1 + 2 (D - 1) n_m / D.
  double isostatic_contacts = 0.0;
  double z_iso = 0.0;
  double excess_contacts = 0.0;           // N_c' - isostatic_contacts
  std::int64_t excess_constraints = 0;    // constraints - (dofs + 1)
  double max_residual = 0.0;  // largest net force or torque / R over the mean normal force
  Verdict verdict = Verdict::Hypostatic;
  RigidityTimings seconds;
};

// Throws InputError for a state that cannot be analysed (no contacts, every particle a
// rattler) and RunError if a factorisation breaks down.
template <int D>
RigidityReport analyse_rigidity(const Packing<D>& packing, const RigidityOptions& options = {});

// The same on a given network (seconds.network is left 0).
template <int D>
RigidityReport analyse_network(const ContactNetwork<D>& network,
                               const RigidityOptions& options = {});

// The elastic constants are those of a minimum: analyse_rigidity reports them only for a
// frictionless state balanced to this max residual (of the mean normal force) whose
// backbone has no floppy, zero or negative mode.
inline constexpr double moduli_max_residual = 1e-6;

// The elastic constants of a state that qualifies for them as analyse_rigidity's report does,
// std::nullopt for any other (frictional, no contacts, no backbone, not balanced, not rigid).
// Rigid is checked on the Hessian alone (count_modes with options.zero_eigenvalue k_n: one
// Cholesky in the usual case): a floppy mode u is a Hessian mode at or below zero, its
// energy being -sum f_n / r |du|^2, so the rank of the rigidity matrix is not needed.
template <int D>
std::optional<ElasticConstants<D>> minimum_elastic_constants(const Packing<D>& packing,
                                                             const RigidityOptions& options = {});

nlohmann::json to_json(const RigidityReport& r);

// A short table for a terminal.
std::string format_report(const RigidityReport& r);

}  // namespace loosepack::rigidity
