#pragma once
// Half Verlet list with a skin: every pair (i < j) closer than R_i + R_j + skin at build
// time, with the periodic image fixed at build time, so forces need no minimum-image
// rounding. Valid while no particle has moved more than skin / 2 since the build. A second
// level, the candidates, holds the pairs within a smaller inner skin for the force loop.
#include <cstddef>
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

// A pair as the force loop sees it: the shift as an index into VerletList::shifts().
struct CompactPair {
  int i;
  int j;
  int image;
};

template <int D>
class VerletList {
 public:
  // Builds from unwrapped positions and radii. O(N) through a cell list; O(N^2) for boxes
  // too small for three cells per side. Pairs come sorted by (i, j).
  void build(const Box<D>& box, const ListParticle<D>* particles, int n, double skin);
  // Same, from flat positions x (D per particle) and radii.
  void build(const Box<D>& box, const double* x, const std::vector<double>& radii, double skin);

  // Positions at the last build (radii as given then).
  const std::vector<ListParticle<D>>& reference() const { return reference_; }

  // Every pair sorted by (i, j). Each shift is a lattice vector of the box, the same for a
  // pair whatever the build it came from.
  const std::vector<NeighbourPair<D>>& pairs() const { return pairs_; }
  // The same pairs in the order of the force loop, (i, image, j), images ordered by their
  // shift: an order that depends on the pairs only. A pair's position here is its index for
  // per-pair storage.
  const std::vector<CompactPair>& ordered_pairs() const { return ordered_; }
  const std::vector<Vec<D>>& shifts() const { return shifts_; }
  // shifts() laid out as particles (radius 0), for aligned loads in the force loop.
  const std::vector<ListParticle<D>>& shift_records() const { return shift_records_; }
  long builds() const { return builds_; }
  double skin() const { return skin_; }

  // A second, tighter level for the force loop: the candidates, pairs closer than
  // R_i + R_j + inner_skin at the positions given, a subsequence of ordered_pairs(). They
  // hold every contact while no particle is more than inner_skin / 2 from those positions,
  // provided the list itself held every pair closer than R_i + R_j + inner_skin there: no
  // particle more than (skin - inner_skin) / 2 from reference(). Selecting costs a pass over
  // the list, far less than a build, and the candidates are fewer than the pairs.
  void select(const ListParticle<D>* particles, double inner_skin);
  const std::vector<CompactPair>& candidates() const { return candidates_; }
  // The position in ordered_pairs() of each candidate.
  const std::vector<int>& candidate_pairs() const { return candidate_pairs_; }
  double inner_skin() const { return inner_skin_; }
  long selections() const { return selections_; }

 private:
  // One per pair found while building: the two slots, and how the stencil wrapped across the
  // box to reach the second (sum over axes of (wrap + 1) 3^d).
  struct Found {
    int slot;
    int other;
    int wraps;
  };
  // A partner of the particle being listed.
  struct Entry {
    int j;
    int image;
  };
  int image_of(const double* k);
  bool image_after(int a, int b) const;
  // Fills both forms of the list from the rows of sorted_entries_, row i being
  // [row_start_[i], row_start_[i + 1]), in any order within a row.
  void emit_rows(int n);
  void build_all_pairs(const Box<D>& box, const ListParticle<D>* particles, int n);
  void build_from_cells(const Box<D>& box, int n);

  std::vector<NeighbourPair<D>> pairs_;
  std::vector<CompactPair> ordered_;
  std::vector<Vec<D>> shifts_;
  std::vector<ListParticle<D>> shift_records_;
  std::vector<ListParticle<D>> reference_;
  std::vector<ListParticle<D>> scratch_;
  // A particle of the stencil while building: folded and moved position, radius + skin.
  struct Neighbour {
    ListParticle<D> particle;
    int slot;
    int wraps;
  };
  std::vector<Found> found_;
  std::vector<Neighbour> block_;
  std::vector<int> row_start_;
  std::vector<Entry> sorted_entries_;
  CellList<D> cells_;
  Box<D> box_;
  double skin_ = 0.0;
  long builds_ = 0;
  std::vector<CompactPair> candidates_;
  std::vector<int> candidate_pairs_;
  // The candidates among ordered_[begin, end), written to pairs and positions; their count.
  std::size_t select_range(const ListParticle<D>* particles, std::size_t begin, std::size_t end,
                           CompactPair* pairs, int* positions) const;
  // One thread's share of a selection.
  struct SelectPart {
    std::vector<CompactPair> pairs;
    std::vector<int> positions;
    std::size_t count = 0, offset = 0;
  };
  std::vector<SelectPart> select_parts_;
  double inner_skin_ = 0.0;
  long selections_ = 0;
};

}  // namespace loosepack
