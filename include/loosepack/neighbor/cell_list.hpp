#pragma once
// Bins particles into cubic cells of side >= a cut-off so that every pair closer than the
// cut-off sits in the same or adjacent cells (periodic). Storage is reused across builds.
#include <vector>

#include "loosepack/core/box.hpp"

namespace loosepack {

template <int D>
class CellList {
 public:
  // Bins the positions x (flat, D per particle, unwrapped). Returns false when fewer than
  // three cells fit per side, where the adjacent-cell stencil would visit cells twice.
  bool build(const Box<D>& box, const double* x, int n, double cutoff);

  int cells_per_side() const { return per_side_; }
  int cell_count() const { return static_cast<int>(cell_start_.size()) - 1; }
  int cell_of_particle(int i) const { return particle_cell_[static_cast<std::size_t>(i)]; }
  // Particles of cell c are sorted_[cell_start_[c] .. cell_start_[c+1]).
  const int* begin(int c) const { return sorted_.data() + cell_start_[static_cast<std::size_t>(c)]; }
  const int* end(int c) const { return sorted_.data() + cell_start_[static_cast<std::size_t>(c) + 1]; }
  // The 3^D cells adjacent to c (c included), periodic.
  void neighbours_of(int c, int* out) const;

 private:
  int per_side_ = 0;
  std::vector<int> particle_cell_;
  std::vector<int> cell_start_;
  std::vector<int> sorted_;
  std::vector<int> cursor_;
};

}  // namespace loosepack
