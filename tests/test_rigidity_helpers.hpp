#pragma once
// Dense references for the rigidity tests: ranks by SVD and eigenvalues of the Hessian with
// the translations projected out, for matrices small enough to decompose densely.
#include <Eigen/Dense>

#include "loosepack/analysis/rattlers.hpp"
#include "loosepack/core/packing.hpp"
#include "loosepack/rigidity/compatibility.hpp"
#include "loosepack/rigidity/hessian.hpp"

namespace loosepack::test {

inline Eigen::Index dense_rank(const rigidity::SparseMatrix& a, double relative_tol = 1e-9) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd{Eigen::MatrixXd(a)};
  const auto& s = svd.singularValues();
  if (s.size() == 0) return 0;
  return (s.array() > relative_tol * s[0]).count();
}

template <int D>
std::vector<bool> rattlers_of(const rigidity::ContactNetwork<D>& net) {
  return rigidity::coordination_of(net).rattler;
}

// Eigenvalues of the Hessian of the non-rattlers on the complement of the translations,
// ascending (the D translations removed from the list).
template <int D>
Eigen::VectorXd dense_spectrum(const rigidity::ContactNetwork<D>& net) {
  const auto dofs = rigidity::DofMap<D>::reduced(rattlers_of(net), net.frictional, false);
  Eigen::MatrixXd h = Eigen::MatrixXd(rigidity::stiffness_matrix(net, dofs));
  h = 0.5 * (h + h.transpose()).eval();
  const Eigen::MatrixXd t = dofs.translations();
  // Translations moved just above the spectrum (bounded by the largest row sum), then
  // dropped from the top; a larger shift would cost absolute accuracy at the bottom.
  const double top = 2.0 * h.cwiseAbs().rowwise().sum().maxCoeff() + 1.0;
  const Eigen::MatrixXd shifted = h + top * t * t.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(shifted, Eigen::EigenvaluesOnly);
  return eig.eigenvalues().head(h.rows() - D);
}

inline long count_below(const Eigen::VectorXd& v, double x) { return (v.array() < x).count(); }

// Face-centred cubic, cells^3 cubic cells of side a: nearest neighbours at a / sqrt(2).
inline Packing<3> fcc_crystal(int cells, double a) {
  Packing<3> p;
  p.box.side = cells * a;
  const Vec<3> basis[4] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j)
      for (int k = 0; k < cells; ++k)
        for (const auto& b : basis) {
          p.positions.push_back(a * (Vec<3>(i + 0.25, j + 0.25, k + 0.25) + b));
          p.diameters.push_back(1.0);
        }
  return p;
}

}  // namespace loosepack::test
