#include "loosepack/rigidity/compatibility.hpp"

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

}  // namespace loosepack::rigidity
