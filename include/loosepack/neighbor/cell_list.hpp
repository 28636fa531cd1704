#pragma once
// Bins particles into cubic cells of side >= a cut-off so that every pair closer than the
// cut-off sits in the same or adjacent cells (periodic). Storage is reused across builds.
#include <vector>

#include "loosepack/core/box.hpp"

namespace loosepack {

// A particle as the pair loops read it: position (unwrapped) and radius side by side in 32
// aligned bytes, so a neighbour costs one cache line, and two SSE2 loads.
template <int D>
struct ListParticle;

template <>
struct alignas(32) ListParticle<3> {
  double x[3];
  double radius;
};

template <>
struct alignas(32) ListParticle<2> {
  double x[2];
  double radius;
  double unused = 0.0;  // loaded with the radius; kept 0 so that lane stays finite
};

template <int D>
class CellList {
 public:
  // Bins the particles. Returns false when fewer than three cells fit per side, where the
  // adjacent-cell stencil would visit cells twice.
  bool build(const Box<D>& box, const ListParticle<D>* particles, int n, double cutoff);

  int cells_per_side() const { return per_side_; }
  int cell_count() const { return static_cast<int>(cell_start_.size()) - 1; }
  // Particles of cell c are sorted_[cell_start_[c] .. cell_start_[c+1]), by increasing index.
  const int* begin(int c) const { return sorted_.data() + cell_start_[static_cast<std::size_t>(c)]; }
  const int* end(int c) const { return sorted_.data() + cell_start_[static_cast<std::size_t>(c) + 1]; }
  // Slot form of the same: slots first(c) .. first(c+1) hold the particles of cell c.
  int first(int c) const { return cell_start_[static_cast<std::size_t>(c)]; }
  // Every particle, cell after cell.
  const std::vector<int>& cell_order() const { return sorted_; }
  // Per slot: the position folded into the box and its radius, and the number of box sides
  // folded away (x = folded + image * L).
  const ListParticle<D>& folded(int slot) const { return folded_[static_cast<std::size_t>(slot)]; }
  const double* image(int slot) const {
    return image_.data() + static_cast<std::ptrdiff_t>(D) * slot;
  }
  // The 3^D cells adjacent to c (c included), periodic.
  void neighbours_of(int c, int* out) const;

 private:
  int per_side_ = 0;
  std::vector<int> particle_cell_;
  std::vector<int> cell_start_;
  std::vector<int> sorted_;
  std::vector<int> cursor_;
  std::vector<ListParticle<D>> folded_;
  std::vector<double> image_;
};

// A storage order of the particles that keeps neighbours close in memory: cell after cell
// (cells of side about cell_side), by increasing index within a cell. Identity for boxes
// too small for three cells per side.
template <int D>
std::vector<int> spatial_order(const Box<D>& box, const ListParticle<D>* particles, int n,
                               double cell_side);

}  // namespace loosepack
