#pragma once
// Half Verlet list with a skin: every pair (i < j) closer than R_i + R_j + skin at build
// time, with the periodic image fixed at build time, so forces need no minimum-image
// rounding. Valid while no particle has moved more than skin / 2 since the build.
#include <vector>

#include "loosepack/core/box.hpp"
#include "loosepack/neighbor/cell_list.hpp"

namespace loosepack {

template <int D>
struct NeighbourPair {
  int i;
  int j;
  Vec<D> shift;  // add to x_i - x_j to get the minimum-image separation
};

template <int D>
class VerletList {
 public:
  // Builds from unwrapped flat positions x (D per particle) and radii. O(N) through a cell
  // list; O(N^2) for boxes too small for three cells per side.
  void build(const Box<D>& box, const double* x, const std::vector<double>& radii, double skin);

  // True when some particle has moved more than skin / 2 since the last build.
  bool needs_rebuild(const double* x) const;

  const std::vector<NeighbourPair<D>>& pairs() const { return pairs_; }
  long builds() const { return builds_; }
  double skin() const { return skin_; }

 private:
  void add_pair_if_close(int i, int j, const Box<D>& box, const double* x,
                         const std::vector<double>& radii);

  std::vector<NeighbourPair<D>> pairs_;
  std::vector<double> reference_;
  CellList<D> cells_;
  double skin_ = 0.0;
  long builds_ = 0;
};

}  // namespace loosepack
