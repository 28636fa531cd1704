#include "loosepack/energy/energy_anchor.hpp"

#include <cmath>

namespace loosepack {

namespace {

// Separation of a pair at x, in the same arithmetic as the force loop.
template <int D>
Vec<D> separation(const Vec<D>& shift, const double* x, int i, int j) {
  Vec<D> r = shift;
  for (int k = 0; k < D; ++k) r[k] += x[D * i + k] - x[D * j + k];
  return r;
}

bool before(int i, int j, int a, int b) { return i != a ? i < a : j < b; }

}  // namespace

template <int D>
void EnergyAnchor<D>::reset(const std::vector<NeighbourPair<D>>& pairs,
                            const std::vector<double>& radii, double kn,
                            const Eigen::VectorXd& x_ref) {
  x_ref_ = x_ref;
  kn_ = kn;
  contacts_.clear();
  for (const auto& p : pairs) {
    const double reach = radii[p.i] + radii[p.j];
    if (separation<D>(p.shift, x_ref.data(), p.i, p.j).squaredNorm() < reach * reach)
      contacts_.push_back({p.i, p.j, p.shift});
  }
}

template <int D>
double EnergyAnchor<D>::change(const std::vector<NeighbourPair<D>>& pairs,
                               const std::vector<double>& radii, const Eigen::VectorXd& x) const {
  const double* now = x.data();
  const double* ref = x_ref_.data();
  double sum = 0.0;
  auto c = contacts_.begin();
  const auto reference_energy = [&](const ReferenceContact& rc) {
    const double reach = radii[rc.i] + radii[rc.j];
    const double overlap = reach - separation<D>(rc.shift, ref, rc.i, rc.j).norm();
    return 0.5 * kn_ * overlap * overlap;
  };
  for (const auto& p : pairs) {
    // Reference contacts that are no longer neighbours have opened: their energy is lost.
    while (c != contacts_.end() && before(c->i, c->j, p.i, p.j)) sum -= reference_energy(*c++);
    const bool in_reference = c != contacts_.end() && c->i == p.i && c->j == p.j;
    const double reach = radii[p.i] + radii[p.j];
    const Vec<D> r = separation<D>(p.shift, now, p.i, p.j);
    const double r2 = r.squaredNorm();
    const bool in_contact = r2 < reach * reach;
    if (in_reference && in_contact && c->shift == p.shift) {
      Vec<D> dr;  // r_ref - r, from the displacements
      for (int k = 0; k < D; ++k)
        dr[k] = (ref[D * p.i + k] - now[D * p.i + k]) - (ref[D * p.j + k] - now[D * p.j + k]);
      const Vec<D> r_ref = separation<D>(c->shift, ref, p.i, p.j);
      const double dist = std::sqrt(r2), dist_ref = r_ref.norm();
      const double d_overlap = dr.dot(r_ref + r) / (dist_ref + dist);  // delta - delta_ref
      sum += 0.5 * kn_ * d_overlap * ((reach - dist) + (reach - dist_ref));
    } else {
      if (in_contact) sum += 0.5 * kn_ * std::pow(reach - std::sqrt(r2), 2);
      if (in_reference) sum -= reference_energy(*c);
    }
    if (in_reference) ++c;
  }
  while (c != contacts_.end()) sum -= reference_energy(*c++);
  return sum;
}

template class EnergyAnchor<2>;
template class EnergyAnchor<3>;

}  // namespace loosepack
