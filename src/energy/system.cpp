#include "loosepack/energy/system.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "loosepack/core/errors.hpp"

namespace loosepack {

template <int D, class T>
System<D, T>::System(const Packing<D>& packing, double skin)
    : box_(packing.box), normal_{packing.kn}, particles_(packing.size()) {
  radii_.reserve(packing.diameters.size());
  for (double d : packing.diameters) radii_.push_back(0.5 * d);
  const double d_max = 2.0 * *std::max_element(radii_.begin(), radii_.end());
  // Minimum image sees one copy of each neighbour only while L > 2 (d_max + skin).
  if (box_.side <= 2.0 * d_max)
    throw InputError(fmt::format(
        "box side {:.6g} is not larger than twice the largest diameter {:.6g}: a particle "
        "would touch two images of another; use more particles",
        box_.side, d_max));
  skin_ = std::min(skin, 0.5 * box_.side - d_max - 1e-12 * box_.side);
}

template <int D, class T>
void System<D, T>::refresh_list(const Eigen::VectorXd& x) {
  if (list_needs_build_ || list_.needs_rebuild(x.data())) {
    list_.build(box_, x.data(), radii_, skin_);
    list_needs_build_ = false;
  }
}

// The one pair loop: calls visit(pair, n, distance, overlap) for every overlapping pair.
template <int D, class T>
template <class Visit>
void System<D, T>::for_each_contact(const Eigen::VectorXd& x, Visit&& visit) {
  refresh_list(x);
  const double* pos = x.data();
  for (const auto& pair : list_.pairs()) {
    Vec<D> r = pair.shift;
    for (int k = 0; k < D; ++k) r[k] += pos[D * pair.i + k] - pos[D * pair.j + k];
    const double reach = radii_[pair.i] + radii_[pair.j];
    const double r2 = r.squaredNorm();
    if (r2 >= reach * reach) continue;
    const double dist = std::sqrt(r2);
    // Coincident centres have no normal; any fixed direction keeps the force finite.
    const Vec<D> n = dist > 0.0 ? Vec<D>(r / dist) : Vec<D>::UnitX();
    visit(pair, n, dist, reach - dist);
  }
}

template <int D, class T>
double System<D, T>::evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& force) {
  force.setZero(size());
  double energy = 0.0, virial = 0.0, sum_fn = 0.0;
  int contacts = 0;
  double* f = force.data();
  for_each_contact(x, [&](const NeighbourPair<D>& pair, const Vec<D>& n, double dist, double overlap) {
    const double fn = normal_.force(overlap);
    for (int k = 0; k < D; ++k) {
      f[D * pair.i + k] += fn * n[k];
      f[D * pair.j + k] -= fn * n[k];
    }
    energy += normal_.energy(overlap);
    virial += fn * dist;
    sum_fn += fn;
    ++contacts;
  });
  totals_.energy = energy;
  totals_.pressure = virial / (D * box_.volume());
  totals_.contacts = contacts;
  totals_.mean_normal_force = contacts > 0 ? sum_fn / contacts : 0.0;
  return energy;
}

template <int D, class T>
double System<D, T>::max_block_norm(const Eigen::VectorXd& v) const {
  double largest = 0.0;
  const Eigen::Index blocks = v.size() / D;
  for (Eigen::Index b = 0; b < blocks; ++b)
    largest = std::max(largest, v.template segment<D>(D * b).squaredNorm());
  return std::sqrt(largest);
}

template <int D, class T>
std::vector<Contact<D>> System<D, T>::contacts(const Eigen::VectorXd& x) {
  std::vector<Contact<D>> out;
  for_each_contact(x, [&](const NeighbourPair<D>& pair, const Vec<D>& n, double dist, double overlap) {
    out.push_back({pair.i, pair.j, n, dist, overlap, normal_.force(overlap)});
  });
  return out;
}

template <int D, class T>
Eigen::VectorXd System<D, T>::coordinates_of(const Packing<D>& packing) {
  Eigen::VectorXd x(static_cast<Eigen::Index>(D) * packing.size());
  for (int i = 0; i < packing.size(); ++i) x.template segment<D>(D * i) = packing.positions[i];
  return x;
}

template <int D, class T>
void System<D, T>::store_positions(const Eigen::VectorXd& x, Packing<D>& packing) const {
  packing.positions.resize(static_cast<std::size_t>(particles_));
  for (int i = 0; i < particles_; ++i)
    packing.positions[i] = box_.wrap(x.template segment<D>(D * i));
}

template class System<2>;
template class System<3>;

}  // namespace loosepack
