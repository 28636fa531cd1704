#include "loosepack/rigidity/suitesparse.hpp"

#include <type_traits>

#include <SuiteSparseQR.hpp>
#include <cholmod.h>
#include <fmt/format.h>

#include "loosepack/core/errors.hpp"

namespace loosepack::rigidity {

static_assert(std::is_same_v<SuiteSparse_long, std::int64_t>,
              "the Eigen views assume SuiteSparse_long is std::int64_t");

namespace {

// A cholmod_sparse view of Eigen's compressed storage (no copy). stype 0: unsymmetric,
// -1: symmetric with the lower triangle used.
cholmod_sparse view(const SparseMatrix& a, int stype) {
  if (!a.isCompressed()) throw RunError("rigidity: sparse matrix is not compressed");
  cholmod_sparse s{};
  s.nrow = static_cast<std::size_t>(a.rows());
  s.ncol = static_cast<std::size_t>(a.cols());
  s.nzmax = static_cast<std::size_t>(a.nonZeros());
  s.p = const_cast<std::int64_t*>(a.outerIndexPtr());
  s.i = const_cast<std::int64_t*>(a.innerIndexPtr());
  s.x = const_cast<double*>(a.valuePtr());
  s.stype = stype;
  s.itype = CHOLMOD_LONG;
  s.xtype = CHOLMOD_REAL;
  s.dtype = CHOLMOD_DOUBLE;
  s.sorted = 1;
  s.packed = 1;
  return s;
}

[[noreturn]] void fail(const cholmod_common& cc, const char* what) {
  throw RunError(fmt::format("rigidity: {} failed (SuiteSparse status {})", what, cc.status));
}

}  // namespace

SuiteSparse::SuiteSparse() : common_(std::make_unique<cholmod_common>()) {
  cholmod_l_start(common_.get());
  common_->print = 0;  // errors come back as statuses, turned into exceptions here
}

SuiteSparse::~SuiteSparse() { cholmod_l_finish(common_.get()); }

QrRank SuiteSparse::qr_rank(const SparseMatrix& a, double tol) {
  cholmod_sparse s = view(a, 0);
  cholmod_sparse* r = nullptr;
  SuiteSparse_long* e = nullptr;
  cholmod_common* cc = common_.get();
  // Q is not formed: only R and the column permutation, which are freed at once. METIS
  // ordering: on a 3D jammed packing of 16k spheres it is 3x faster than the default (COLAMD).
  const SuiteSparse_long rank = SuiteSparseQR<double>(
      SPQR_ORDERING_METIS, tol < 0.0 ? SPQR_DEFAULT_TOL : tol, 0, &s, &r, &e, cc);
  cholmod_l_free_sparse(&r, cc);
  if (e) cholmod_l_free(static_cast<std::size_t>(a.cols()), sizeof(SuiteSparse_long), e, cc);
  if (rank < 0) fail(*cc, "SPQR rank-revealing QR");
  return {rank, cc->SPQR_tol_used, cc->SPQR_norm_E_fro};
}

Factor SuiteSparse::factor(const SparseMatrix& a, double shift, Factor::Kind kind) {
  if (a.rows() != a.cols()) throw RunError("rigidity: factor of a non-square matrix");
  cholmod_common* cc = common_.get();
  cc->supernodal = kind == Factor::Kind::Cholesky ? CHOLMOD_SUPERNODAL : CHOLMOD_SIMPLICIAL;
  cc->final_ll = kind == Factor::Kind::Cholesky ? 1 : 0;
  cc->quick_return_if_not_posdef = 1;
  cholmod_sparse s = view(a, -1);
  cholmod_factor* l = cholmod_l_analyze(&s, cc);
  if (!l) fail(*cc, "CHOLMOD analysis");
  Factor f(*this, l, kind, shift, a.rows());
  double beta[2] = {-shift, 0.0};  // CHOLMOD factorises A + beta I
  const int done = cholmod_l_factorize_p(&s, beta, nullptr, 0, l, cc);
  if (!done || (cc->status != CHOLMOD_OK && cc->status != CHOLMOD_NOT_POSDEF))
    fail(*cc, "CHOLMOD factorisation");
  f.ok_ = cc->status == CHOLMOD_OK && l->minor == l->n;
  if (kind == Factor::Kind::Ldlt && f.ok_) {
    // Simplicial LDL^T keeps D on the diagonal of L: the first entry of each column.
    const auto* p = static_cast<const SuiteSparse_long*>(l->p);
    const auto* x = static_cast<const double*>(l->x);
    for (std::size_t j = 0; j < l->n; ++j)
      if (x[p[j]] < 0.0) ++f.negative_pivots_;
  }
  return f;
}

Factor::Factor(SuiteSparse& owner, cholmod_factor_struct* factor, Kind kind, double shift,
               std::int64_t size)
    : owner_(&owner), factor_(factor), kind_(kind), shift_(shift), size_(size) {}

Factor::Factor(Factor&& o) noexcept
    : owner_(o.owner_), factor_(o.factor_), kind_(o.kind_), shift_(o.shift_), ok_(o.ok_),
      negative_pivots_(o.negative_pivots_), size_(o.size_) {
  o.factor_ = nullptr;
}

Factor& Factor::operator=(Factor&& o) noexcept {
  if (this != &o) {
    if (factor_) cholmod_l_free_factor(&factor_, owner_->common());
    owner_ = o.owner_;
    factor_ = o.factor_;
    kind_ = o.kind_;
    shift_ = o.shift_;
    ok_ = o.ok_;
    negative_pivots_ = o.negative_pivots_;
    size_ = o.size_;
    o.factor_ = nullptr;
  }
  return *this;
}

Factor::~Factor() {
  if (factor_) cholmod_l_free_factor(&factor_, owner_->common());
}

void Factor::solve(const double* b, double* x) const {
  if (!ok_) throw RunError("rigidity: solve with a failed factorisation");
  cholmod_common* cc = owner_->common();
  cholmod_dense rhs{};
  rhs.nrow = static_cast<std::size_t>(size_);
  rhs.ncol = 1;
  rhs.nzmax = rhs.nrow;
  rhs.d = rhs.nrow;
  rhs.x = const_cast<double*>(b);
  rhs.xtype = CHOLMOD_REAL;
  rhs.dtype = CHOLMOD_DOUBLE;
  cholmod_dense* out = cholmod_l_solve(CHOLMOD_A, factor_, &rhs, cc);
  if (!out) fail(*cc, "CHOLMOD solve");
  const auto* y = static_cast<const double*>(out->x);
  for (std::int64_t k = 0; k < size_; ++k) x[k] = y[k];
  cholmod_l_free_dense(&out, cc);
}

}  // namespace loosepack::rigidity
