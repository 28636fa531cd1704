#include "loosepack/rigidity/spectrum.hpp"

#include <algorithm>

#include <Eigen/Dense>
#include <Spectra/SymEigsShiftSolver.h>
#include <fmt/format.h>

#include "loosepack/core/errors.hpp"

namespace loosepack::rigidity {

namespace {

// (A - sigma I)^-1 x through a factor made at sigma, in the form Spectra calls.
class ShiftInvert {
 public:
  using Scalar = double;
  explicit ShiftInvert(const Factor& f) : factor_(f) {}
  Eigen::Index rows() const { return factor_.size(); }
  Eigen::Index cols() const { return factor_.size(); }
  void set_shift(const double& sigma) {
    if (sigma != factor_.shift()) throw RunError("rigidity: shift differs from the factor's");
  }
  void perform_op(const double* x, double* y) const { factor_.solve(x, y); }

 private:
  const Factor& factor_;
};

std::int64_t below(SuiteSparse& ss, const SparseMatrix& h, double sigma) {
  const Factor f = ss.factor(h, sigma, Factor::Kind::Ldlt);
  if (!f.ok())
    throw RunError(fmt::format("rigidity: LDL^T of H - {:.3g} I hit a zero pivot", sigma));
  return f.negative_pivots();
}

}  // namespace

ModeCount count_modes(SuiteSparse& ss, const SparseMatrix& h, double tolerance) {
  ModeCount m;
  m.tolerance = tolerance;
  if (h.rows() == 0) return m;
  m.factorisations = 1;
  Factor f = ss.factor(h, tolerance, Factor::Kind::Cholesky);
  if (f.ok()) {
    m.factor.emplace(std::move(f));
    return m;
  }
  const std::int64_t under_plus = below(ss, h, tolerance);
  m.negative = below(ss, h, -tolerance);
  m.zero = under_plus - m.negative;
  m.factorisations = 3;
  return m;
}

LowestEigenvalue lowest_eigenvalue(SuiteSparse& ss, const SparseMatrix& h, const ModeCount& modes,
                                   int max_skipped) {
  LowestEigenvalue out;
  const Eigen::Index n = h.rows();
  if (modes.negative + modes.zero >= n) {
    out.note = "every eigenvalue is below the zero tolerance";
    return out;
  }
  if (modes.zero > max_skipped) {
    out.note = fmt::format("not computed: {} zero modes to skip (limit {})", modes.zero, max_skipped);
    return out;
  }
  // Shift just below the zero modes: 1 / (lambda - sigma) is largest for them and next for
  // the wanted eigenvalue; negative modes map below zero and are not selected.
  const double sigma = modes.zero == 0 ? modes.tolerance : -modes.tolerance;
  const Eigen::Index nev = modes.zero + 1;
  const Eigen::Index ncv = std::min<Eigen::Index>(n, std::max<Eigen::Index>(2 * nev + 1, 20));
  if (ncv <= nev) {
    // Too small for Lanczos: a dense eigensolver is exact enough and cheap.
    const Eigen::MatrixXd dense = Eigen::MatrixXd(SparseMatrix(h.selfadjointView<Eigen::Lower>()));
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(dense, Eigen::EigenvaluesOnly);
    for (Eigen::Index k = 0; k < n; ++k)
      if (eig.eigenvalues()[k] >= modes.tolerance) {
        out.value = eig.eigenvalues()[k];
        break;
      }
    return out;
  }
  const Factor::Kind kind = modes.negative > 0 ? Factor::Kind::Ldlt : Factor::Kind::Cholesky;
  std::optional<Factor> own;
  if (!modes.factor) own.emplace(ss.factor(h, sigma, kind));
  const Factor& f = modes.factor ? *modes.factor : *own;
  if (!f.ok()) {
    out.note = "not computed: the shifted factorisation failed";
    return out;
  }
  ShiftInvert op(f);
  Spectra::SymEigsShiftSolver<ShiftInvert> eigs(op, nev, ncv, sigma);
  eigs.init();
  eigs.compute(Spectra::SortRule::LargestAlge, 1000, 1e-10);
  out.operations = static_cast<int>(eigs.num_operations());
  if (eigs.info() != Spectra::CompInfo::Successful) {
    out.note = "not computed: shift-invert Lanczos did not converge";
    return out;
  }
  const Eigen::VectorXd values = eigs.eigenvalues();
  for (Eigen::Index k = 0; k < values.size(); ++k)
    if (values[k] >= modes.tolerance && (!out.value || values[k] < *out.value)) out.value = values[k];
  if (!out.value) out.note = "not computed: Lanczos found only zero modes";
  return out;
}

}  // namespace loosepack::rigidity
