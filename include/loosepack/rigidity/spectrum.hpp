#pragma once
// Zero and negative modes of a symmetric matrix by Sylvester's law of inertia (the signs
// of the pivots of an LDL^T factorisation of H - sigma I count the eigenvalues below
// sigma), and its lowest eigenvalue above zero by shift-invert Lanczos (Spectra) on a
// CHOLMOD factor.
#include <cstdint>
#include <optional>
#include <string>

#include "loosepack/rigidity/sparse.hpp"
#include "loosepack/rigidity/suitesparse.hpp"

namespace loosepack::rigidity {

struct ModeCount {
  std::int64_t negative = 0;  // eigenvalues below -tolerance
  std::int64_t zero = 0;      // eigenvalues in [-tolerance, tolerance)
  double tolerance = 0.0;
  int factorisations = 0;
  // The Cholesky factor of h - tolerance I when there is no mode below the tolerance,
  // kept for lowest_eigenvalue.
  std::optional<Factor> factor;
};

// h symmetric (lower triangle read). One supernodal Cholesky of h - tol I settles the usual
// case (no eigenvalue below tol); otherwise two LDL^T factorisations, at +tol and -tol.
ModeCount count_modes(SuiteSparse& ss, const SparseMatrix& h, double tolerance);

struct LowestEigenvalue {
  std::optional<double> value;  // smallest eigenvalue >= tolerance
  std::string note;             // why there is no value, if there is none
  int operations = 0;           // solves with the factor
};

// The smallest eigenvalue of h at or above the tolerance, given the modes below it.
// Skipped (with a note) when more than max_skipped zero modes would have to be resolved.
LowestEigenvalue lowest_eigenvalue(SuiteSparse& ss, const SparseMatrix& h, const ModeCount& modes,
                                   int max_skipped = 64);

}  // namespace loosepack::rigidity
