#pragma once
// SuiteSparse behind one RAII class: it owns the cholmod_common of the long-index interface
// (SPQR needs 64-bit indices) and hands out factors that free themselves. Matrices are
// passed as views of Eigen storage, never copied.
#include <cstdint>
#include <memory>

#include <Eigen/Core>

#include "loosepack/rigidity/sparse.hpp"

struct cholmod_common_struct;
struct cholmod_factor_struct;

namespace loosepack::rigidity {

class SuiteSparse;

// Rank of a matrix from SPQR's rank-revealing QR (Heath's method: a column whose remaining
// norm is at most tol is dropped).
struct QrRank {
  std::int64_t rank = 0;
  double tolerance = 0.0;     // the tolerance SPQR used
  double dropped_norm = 0.0;  // Frobenius norm of what was dropped
};

// A sparse Cholesky factor of A - shift I (A symmetric, lower triangle read).
class Factor {
 public:
  enum class Kind {
    Cholesky,  // supernodal LL^T: fails (positive_definite() false) if A - shift I is not
               // positive definite
    Ldlt,      // simplicial LDL^T without pivoting: any non-singular matrix; D gives the inertia
  };

  Factor(Factor&&) noexcept;
  Factor& operator=(Factor&&) noexcept;
  Factor(const Factor&) = delete;
  Factor& operator=(const Factor&) = delete;
  ~Factor();

  Kind kind() const { return kind_; }
  double shift() const { return shift_; }
  // Cholesky: every pivot positive. Ldlt: every pivot non-zero.
  bool ok() const { return ok_; }
  // Ldlt only: pivots of D below zero, which by Sylvester's law of inertia is the number of
  // eigenvalues of A below shift.
  std::int64_t negative_pivots() const { return negative_pivots_; }
  // x = (A - shift I)^-1 b; requires ok().
  void solve(const double* b, double* x) const;
  std::int64_t size() const { return size_; }

 private:
  friend class SuiteSparse;
  Factor(SuiteSparse& owner, cholmod_factor_struct* factor, Kind kind, double shift,
         std::int64_t size);
  SuiteSparse* owner_ = nullptr;
  cholmod_factor_struct* factor_ = nullptr;
  Kind kind_ = Kind::Cholesky;
  double shift_ = 0.0;
  bool ok_ = false;
  std::int64_t negative_pivots_ = 0;
  std::int64_t size_ = 0;
};

class SuiteSparse {
 public:
  SuiteSparse();
  ~SuiteSparse();
  SuiteSparse(const SuiteSparse&) = delete;
  SuiteSparse& operator=(const SuiteSparse&) = delete;

  // Rank of a (any shape). tol < 0 takes SPQR's default, 20 (m + n) eps max_j |a_j|.
  QrRank qr_rank(const SparseMatrix& a, double tol = -1.0);

  // Factor of a - shift I; a must be square and symmetric (only its lower triangle is read).
  Factor factor(const SparseMatrix& a, double shift, Factor::Kind kind);

  cholmod_common_struct* common() { return common_.get(); }

 private:
  std::unique_ptr<cholmod_common_struct> common_;
};

}  // namespace loosepack::rigidity
