#include "loosepack/rigidity/compatibility.hpp"

#include <algorithm>
#include <vector>

#include <Eigen/QR>

#include "loosepack/rigidity/contact_kinematics.hpp"

namespace loosepack::rigidity {

namespace {

template <class Row>
void add_row(std::vector<Triplet>& t, std::int64_t row, std::int64_t col, const Row& v) {
  if (col < 0) return;
  for (Eigen::Index k = 0; k < v.size(); ++k)
    if (v[k] != 0.0) t.emplace_back(row, col + k, v[k]);
}

}  // namespace

template <int D>
SparseMatrix compatibility_matrix(const ContactNetwork<D>& network, const DofMap<D>& dofs) {
  constexpr int R = rotation_dofs<D>;
  std::vector<Triplet> t;
  std::int64_t rows = 0;
  for (const auto& c : network.contacts) {
    if (!dofs.includes(c.i) || !dofs.includes(c.j)) continue;
    const std::int64_t xi = dofs.position(c.i), xj = dofs.position(c.j);
    add_row(t, rows, xi, c.normal);
    add_row(t, rows, xj, Vec<D>(-c.normal));
    ++rows;
    if (constraints_of(network, c) == 1) continue;
    const LeverMatrix<D> b = rotation_lever<D>(c.normal);
    const Eigen::Matrix<double, D, D - 1> basis = tangent_basis<D>(c.normal);
    for (int a = 0; a < D - 1; ++a, ++rows) {
      const Vec<D> ta = basis.col(a);
      const Eigen::Matrix<double, R, 1> lever = b.transpose() * ta;
      add_row(t, rows, xi, ta);
      add_row(t, rows, xj, Vec<D>(-ta));
      add_row(t, rows, dofs.rotation(c.i), lever);
      add_row(t, rows, dofs.rotation(c.j), lever);
    }
  }
  SparseMatrix cm(rows, dofs.size());
  cm.setFromTriplets(t.begin(), t.end());
  cm.makeCompressed();
  return cm;
}

template SparseMatrix compatibility_matrix<2>(const ContactNetwork<2>&, const DofMap<2>&);
template SparseMatrix compatibility_matrix<3>(const ContactNetwork<3>&, const DofMap<3>&);

template <int D>
std::int64_t local_floppy_modes(const SparseMatrix& c, const DofMap<D>& dofs, int particles) {
  constexpr int R = rotation_dofs<D>;
  std::int64_t modes = 0;
  std::vector<std::int64_t> columns, rows;
  for (int i = 0; i < particles; ++i) {
    if (!dofs.includes(i)) continue;
    columns.clear();
    for (int k = 0; k < D && dofs.position(i) >= 0; ++k) columns.push_back(dofs.position(i) + k);
    for (int k = 0; k < R && dofs.has_rotations(); ++k) columns.push_back(dofs.rotation(i) + k);
    rows.clear();
    for (const std::int64_t col : columns)
      for (SparseMatrix::InnerIterator it(c, col); it; ++it) rows.push_back(it.row());
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
    Eigen::MatrixXd block = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(rows.size()),
                                                  static_cast<Eigen::Index>(columns.size()));
    for (std::size_t k = 0; k < columns.size(); ++k)
      for (SparseMatrix::InnerIterator it(c, columns[k]); it; ++it) {
        const auto r = std::lower_bound(rows.begin(), rows.end(), it.row()) - rows.begin();
        block(r, static_cast<Eigen::Index>(k)) = it.value();
      }
    // The entries are components of unit vectors: a relative threshold separates the rank.
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(block);
    qr.setThreshold(1e-10);
    modes += static_cast<std::int64_t>(columns.size()) - (rows.empty() ? 0 : qr.rank());
  }
  return modes;
}

template std::int64_t local_floppy_modes<2>(const SparseMatrix&, const DofMap<2>&, int);
template std::int64_t local_floppy_modes<3>(const SparseMatrix&, const DofMap<3>&, int);

}  // namespace loosepack::rigidity
