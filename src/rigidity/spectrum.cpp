#include "loosepack/rigidity/spectrum.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>
#include <Spectra/SymEigsSolver.h>
#include <fmt/format.h>

#include "loosepack/core/errors.hpp"

namespace loosepack::rigidity {

namespace {

// Thrown out of Spectra when the solves run out.
struct SolvesExhausted {};

// x -> P (A - sigma I)^-1 P x, through a factor made at sigma, in the form Spectra calls;
// at most max_solves of them.
class ProjectedInverse {
 public:
  using Scalar = double;
  ProjectedInverse(const Factor& f, const Eigen::MatrixXd& kernel, int max_solves)
      : factor_(f), kernel_(kernel), work_(f.size()), max_solves_(max_solves) {}
  Eigen::Index rows() const { return factor_.size(); }
  Eigen::Index cols() const { return factor_.size(); }
  int solves() const { return solves_; }
  void perform_op(const double* x, double* y) const {
    if (solves_ == max_solves_) throw SolvesExhausted{};
    ++solves_;
    Eigen::Map<const Eigen::VectorXd> in(x, rows());
    Eigen::Map<Eigen::VectorXd> out(y, rows());
    work_ = in - kernel_ * (kernel_.transpose() * in);
    factor_.solve(work_.data(), y);
    out -= kernel_ * (kernel_.transpose() * out);
  }

 private:
  const Factor& factor_;
  const Eigen::MatrixXd& kernel_;
  mutable Eigen::VectorXd work_;
  int max_solves_;
  mutable int solves_ = 0;
};

// Eigenvalues below sigma of h y = lambda (I - u u^T) y: the inertia of
// B = A + sigma u u^T, A = h - sigma I. For sigma > 0, In([A, U; U^T, -I]) = In(A) + In(S)
// with S = -I - U^T A^-1 U, and = In(-I) + In(B), U = sqrt(sigma) u; for sigma < 0,
// B = A - U U^T, U = sqrt(-sigma) u, and In([A, U; U^T, I]) = In(A) + In(I - U^T A^-1 U)
// = In(I) + In(B).
std::int64_t below(SuiteSparse& ss, const SparseMatrix& h, const Eigen::MatrixXd& u, double sigma) {
  const Factor f = ss.factor(h, sigma, Factor::Kind::Ldlt);
  if (!f.ok())
    throw RunError(fmt::format("rigidity: LDL^T of H - {:.3g} I hit a zero pivot", sigma));
  const Eigen::Index d = u.cols();
  if (d == 0) return f.negative_pivots();
  Eigen::MatrixXd ainv_u(u.rows(), d);
  for (Eigen::Index k = 0; k < d; ++k) f.solve(u.col(k).data(), ainv_u.col(k).data());
  const double sign = sigma > 0.0 ? -1.0 : 1.0;
  const Eigen::MatrixXd schur =
      sign * Eigen::MatrixXd::Identity(d, d) - std::abs(sigma) * u.transpose() * ainv_u;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(schur, Eigen::EigenvaluesOnly);
  const std::int64_t schur_negative = (eig.eigenvalues().array() < 0.0).count();
  return f.negative_pivots() + schur_negative - (sigma > 0.0 ? d : 0);
}

}  // namespace

ModeCount count_modes(SuiteSparse& ss, const SparseMatrix& h, const Eigen::MatrixXd& u,
                      double tolerance) {
  ModeCount m;
  m.tolerance = tolerance;
  if (h.rows() == 0) return m;
  m.factorisations = 1;
  if (ss.factor(h, tolerance, Factor::Kind::Cholesky).ok()) return m;
  const std::int64_t under_plus = below(ss, h, u, tolerance);
  m.negative = below(ss, h, u, -tolerance);
  m.zero = under_plus - m.negative;
  m.factorisations = 3;
  return m;
}

LowestEigenvalue lowest_eigenvalue(SuiteSparse& ss, const SparseMatrix& h,
                                   const Eigen::MatrixXd& kernel, const ModeCount& modes,
                                   int max_skipped, int max_solves) {
  LowestEigenvalue out;
  const Eigen::Index n = h.rows() - kernel.cols();
  if (modes.negative + modes.zero >= n) {
    out.note = "every eigenvalue is below the zero tolerance";
    return out;
  }
  if (modes.zero > max_skipped) {
    out.note = fmt::format("not computed: {} zero modes to skip (limit {})", modes.zero, max_skipped);
    return out;
  }
  const double tol = modes.tolerance;
  const Eigen::Index nev = modes.zero + 1;
  const Eigen::Index ncv = std::min<Eigen::Index>(n, std::max<Eigen::Index>(2 * nev + 1, 20));
  if (ncv <= nev) {
    // Too small for Lanczos: a dense eigensolver of P h P (the kernel maps to 0).
    const Eigen::MatrixXd dense = Eigen::MatrixXd(SparseMatrix(h.selfadjointView<Eigen::Lower>()));
    const Eigen::MatrixXd p =
        Eigen::MatrixXd::Identity(h.rows(), h.rows()) - kernel * kernel.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(p * dense * p, Eigen::EigenvaluesOnly);
    for (Eigen::Index k = 0; k < eig.eigenvalues().size(); ++k)
      if (eig.eigenvalues()[k] >= tol) {
        out.value = eig.eigenvalues()[k];
        break;
      }
    return out;
  }
  // h + tol I is positive definite unless h has modes below -tol.
  const Factor f = ss.factor(h, -tol, modes.negative > 0 ? Factor::Kind::Ldlt : Factor::Kind::Cholesky);
  if (!f.ok()) {
    out.note = "not computed: the factorisation of H + tol I failed";
    return out;
  }
  // Negative modes just below -tol map to large negative 1 / (lambda + tol), next to which
  // the wanted end of the spectrum converges slowly (minutes at N = 1024): hence the budget.
  ProjectedInverse op(f, kernel, max_solves);
  Spectra::SymEigsSolver<ProjectedInverse> eigs(op, nev, ncv);
  bool exhausted = false;
  try {
    eigs.init();
    eigs.compute(Spectra::SortRule::LargestAlge, 1000, 1e-10);
  } catch (const SolvesExhausted&) {
    exhausted = true;
  }
  out.operations = op.solves();
  if (exhausted) {
    out.note = fmt::format("not computed: Lanczos did not converge within {} solves", max_solves);
    return out;
  }
  if (eigs.info() != Spectra::CompInfo::Successful) {
    out.note = "not computed: Lanczos did not converge";
    return out;
  }
  const Eigen::VectorXd nu = eigs.eigenvalues();
  for (Eigen::Index k = 0; k < nu.size(); ++k) {
    if (!(nu[k] > 0.0)) continue;
    const double lambda = 1.0 / nu[k] - tol;
    if (lambda >= tol && (!out.value || lambda < *out.value)) out.value = lambda;
  }
  if (!out.value) out.note = "not computed: Lanczos found only zero modes";
  return out;
}

}  // namespace loosepack::rigidity
