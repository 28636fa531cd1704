#pragma once
// Precise energy changes E(x) - E(x_ref) of harmonic contacts. Each contact's change is
// formed from the displacements, k_n (delta - delta_ref)(delta + delta_ref) / 2 with
// delta - delta_ref = (r_ref - r).(r_ref + r) / (|r_ref| + |r|), so it keeps full relative
// precision where the difference of two rounded totals would be round-off noise (energy
// changes near a minimum are ~1e-16 of the energy itself).
#include <vector>

#include <Eigen/Core>

#include "loosepack/neighbor/verlet_list.hpp"

namespace loosepack {

template <int D>
class EnergyAnchor {
 public:
  // Records x_ref and its contacts among pairs, a neighbour list valid at x_ref.
  void reset(const std::vector<NeighbourPair<D>>& pairs, const std::vector<double>& radii,
             double kn, const Eigen::VectorXd& x_ref);

  // E(x) - E(x_ref). pairs must be a neighbour list valid at x, sorted by (i, j).
  double change(const std::vector<NeighbourPair<D>>& pairs, const std::vector<double>& radii,
                const Eigen::VectorXd& x) const;

 private:
  struct ReferenceContact {
    int i;
    int j;
    Vec<D> shift;
  };
  Eigen::VectorXd x_ref_;
  std::vector<ReferenceContact> contacts_;  // sorted by (i, j)
  double kn_ = 1.0;
};

}  // namespace loosepack
