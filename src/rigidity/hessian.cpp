#include "loosepack/rigidity/hessian.hpp"

#include <algorithm>
#include <cmath>

#include "loosepack/rigidity/contact_kinematics.hpp"

namespace loosepack::rigidity {

namespace {

// Adds a dense block at (row, col) of the dof numbering; absent coordinates (-1) are skipped.
template <class Block>
void add_block(std::vector<Triplet>& t, std::int64_t row, std::int64_t col, const Block& b) {
  if (row < 0 || col < 0) return;
  for (Eigen::Index r = 0; r < b.rows(); ++r)
    for (Eigen::Index c = 0; c < b.cols(); ++c)
      if (b(r, c) != 0.0) t.emplace_back(row + r, col + c, b(r, c));
}

// d T(xi_0; n) / dn for the transport T = |xi_0| P xi_0 / |P xi_0| (DESIGN.md section 2).
template <int D>
Eigen::Matrix<double, D, D> transport_derivative(const Vec<D>& xi0, const Vec<D>& n) {
  using Mat = Eigen::Matrix<double, D, D>;
  const Vec<D> w = xi0 - n * n.dot(xi0);
  const double wn = w.norm();
  if (wn == 0.0) return Mat::Zero();  // no spring, or one along n: T is 0 around here
  const Vec<D> w_hat = w / wn;
  const Mat dw_dn = -n.dot(xi0) * Mat::Identity() - n * xi0.transpose();
  return (xi0.norm() / wn) * (Mat::Identity() - w_hat * w_hat.transpose()) * dw_dn;
}

template <int D>
Vec<D> transported(const Vec<D>& xi0, const Vec<D>& n) {
  const Vec<D> w = xi0 - n * n.dot(xi0);
  const double wn = w.norm();
  return wn == 0.0 ? Vec<D>::Zero() : Vec<D>(xi0.norm() / wn * w);
}

}  // namespace

template <int D>
SparseMatrix stiffness_matrix(const ContactNetwork<D>& network, const DofMap<D>& dofs) {
  using Mat = Eigen::Matrix<double, D, D>;
  constexpr int R = rotation_dofs<D>;
  std::vector<Triplet> t;
  t.reserve(network.contacts.size() * (network.frictional ? 16 * (D + R) * (D + R) : 4 * D * D));
  const double kn = network.kn, kt = network.kt;
  for (const auto& c : network.contacts) {
    if (!dofs.includes(c.i) || !dofs.includes(c.j)) continue;
    const Vec<D>& n = c.normal;
    const Mat p = Mat::Identity() - n * n.transpose();
    const std::int64_t xi = dofs.position(c.i), xj = dofs.position(c.j);
    Mat k = kn * n * n.transpose() - (c.normal_force / c.distance) * p;
    const bool sticking = network.frictional && !c.sliding && dofs.has_rotations();
    if (!sticking) {
      add_block(t, xi, xi, k);
      add_block(t, xj, xj, k);
      add_block(t, xi, xj, Mat(-k));
      add_block(t, xj, xi, Mat(-k));
      continue;
    }
    // At the reference the trial spring is s = T(xi_0), so f_t = -k_t s and
    // ds = (P + S_n)(dx_i - dx_j) + B (dq_i + dq_j), S_n = dT/dn P / r.
    const LeverMatrix<D> b = rotation_lever<D>(n);
    const Vec<D> s = transported<D>(c.spring, n);
    const Vec<D> ft = -kt * s;
    const Mat m = kt * (p + transport_derivative<D>(c.spring, n) * p / c.distance);
    // -d(B^T f_t)/dx_i: the lever turns with n, and f_t changes with ds.
    const Eigen::Matrix<double, R, D> nq =
        lever_derivative<D>(ft) * p / c.distance - b.transpose() * m;
    const Eigen::Matrix<double, R, R> qq = kt * b.transpose() * b;
    const std::int64_t qi = dofs.rotation(c.i), qj = dofs.rotation(c.j);
    k += m;
    add_block(t, xi, xi, k);
    add_block(t, xj, xj, k);
    add_block(t, xi, xj, Mat(-k));
    add_block(t, xj, xi, Mat(-k));
    for (std::int64_t q : {qi, qj}) {
      add_block(t, xi, q, LeverMatrix<D>(kt * b));
      add_block(t, xj, q, LeverMatrix<D>(-kt * b));
      add_block(t, q, xi, Eigen::Matrix<double, R, D>(-nq));
      add_block(t, q, xj, nq);
      add_block(t, q, qi, qq);
      add_block(t, q, qj, qq);
    }
  }
  SparseMatrix h(dofs.size(), dofs.size());
  h.setFromTriplets(t.begin(), t.end());
  h.makeCompressed();
  return h;
}

SparseMatrix symmetric_part(const SparseMatrix& h) {
  SparseMatrix ht = h.transpose();
  SparseMatrix s = 0.5 * (h + ht);
  s.makeCompressed();
  return s;
}

double relative_asymmetry(const SparseMatrix& h) {
  SparseMatrix ht = h.transpose();
  const SparseMatrix d = h - ht;
  double dmax = 0.0, hmax = 0.0;
  for (Eigen::Index k = 0; k < d.nonZeros(); ++k) dmax = std::max(dmax, std::abs(d.valuePtr()[k]));
  for (Eigen::Index k = 0; k < h.nonZeros(); ++k) hmax = std::max(hmax, std::abs(h.valuePtr()[k]));
  return hmax > 0.0 ? dmax / hmax : 0.0;
}

template SparseMatrix stiffness_matrix<2>(const ContactNetwork<2>&, const DofMap<2>&);
template SparseMatrix stiffness_matrix<3>(const ContactNetwork<3>&, const DofMap<3>&);

}  // namespace loosepack::rigidity
