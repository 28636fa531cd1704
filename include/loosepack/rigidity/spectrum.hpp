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
};

// Eigenvalues of h y = lambda (I - u u^T) y, h symmetric (lower triangle read) in pinned
// coordinates with metric I - u u^T (DofMap::translations of the pinned map): these are the
// eigenvalues of the unpinned Hessian without its translations. One supernodal Cholesky of
// h - tol I settles the usual case (then h - tol (I - u u^T) is positive definite too);
// otherwise LDL^T factorisations at +tol and -tol, and the rank-D metric term is added by
// Haynsworth's inertia additivity through the D x D Schur complements -I -/+ tol u^T A^-1 u.
ModeCount count_modes(SuiteSparse& ss, const SparseMatrix& h, const Eigen::MatrixXd& u,
                      double tolerance);

struct LowestEigenvalue {
  std::optional<double> value;  // smallest eigenvalue >= tolerance
  std::string note;             // why there is no value, if there is none
  int operations = 0;           // solves with the factor
};

// The smallest eigenvalue at or above the tolerance of h on the complement of its exact null
// vectors `kernel` (orthonormal columns: the global translations), given the mode count of
// h with them removed. Pinning cannot serve here: a principal submatrix keeps the inertia
// but not the eigenvalues. Lanczos runs on P (h + tol I)^-1 P, P the projector away from
// the kernel, whose largest eigenvalues are 1 / (lambda + tol). Skipped (with a note) when
// more than max_skipped zero modes would have to be resolved first, and given up (with a
// note) after max_solves solves with the factor. Next to zero modes (which map to
// 1 / tol) the value is good to about eps lambda / tol, relative.
LowestEigenvalue lowest_eigenvalue(SuiteSparse& ss, const SparseMatrix& h,
                                   const Eigen::MatrixXd& kernel, const ModeCount& modes,
                                   int max_skipped = 64, int max_solves = 5000);

}  // namespace loosepack::rigidity
