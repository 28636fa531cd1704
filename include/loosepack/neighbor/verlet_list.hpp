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

// A pair as the force loop sees it: the shift as an index into VerletList::shifts().
struct CompactPair {
  int i;
  int j;
  int image;
};

// A run of the force loop's list: particle i against neighbours()[previous end .. end), all
// through the same periodic image.
struct NeighbourRun {
  int i;
  int image;
  int end;
};

// A pair of the candidate list: the run of particle i (an index into runs()) and j.
struct CandidatePair {
  int run;
  int j;
};

template <int D>
class VerletList {
 public:
  // Builds from unwrapped positions and radii. O(N) through a cell list; O(N^2) for boxes
  // too small for three cells per side. Pairs come sorted by (i, j).
  void build(const Box<D>& box, const ListParticle<D>* particles, int n, double skin);
  // Same, from flat positions x (D per particle) and radii.
  void build(const Box<D>& box, const double* x, const std::vector<double>& radii, double skin);

  // True when some particle has moved more than skin / 2 since the last build.
  bool needs_rebuild(const double* x) const;
  bool needs_rebuild(const ListParticle<D>* particles) const;
  // Largest squared displacement allowed before a rebuild, (skin / 2)^2.
  double displacement_limit2() const { return 0.25 * skin_ * skin_; }
  // Positions at the last build (radii as given then).
  const std::vector<ListParticle<D>>& reference() const { return reference_; }

  // Every pair sorted by (i, j). Each shift is a whole number of box sides, the same for a
  // pair whatever the build it came from.
  const std::vector<NeighbourPair<D>>& pairs() const { return pairs_; }
  // The same pairs for the force loop, which streams them every evaluation: partners only
  // (4 bytes a pair), grouped in runs of one i and one image, ordered by (i, image, j).
  // A pair's position in neighbours() is its index for per-pair storage.
  const std::vector<NeighbourRun>& runs() const { return runs_; }
  const std::vector<int>& neighbours() const { return neighbours_; }
  // The run of each pair: the index into runs().
  const std::vector<int>& owners() const { return owners_; }
  const std::vector<Vec<D>>& shifts() const { return shifts_; }
  // shifts() laid out as particles (radius 0), for aligned loads in the force loop.
  const std::vector<ListParticle<D>>& shift_records() const { return shift_records_; }
  long builds() const { return builds_; }
  double skin() const { return skin_; }

  // A second, tighter level for the force loop: the candidates, pairs closer than
  // R_i + R_j + inner_skin at the positions given, a subsequence of neighbours() in the same
  // order. They hold every contact while no particle is more than inner_skin / 2 from those
  // positions, provided the list itself held every pair closer than R_i + R_j + inner_skin
  // there: no particle more than (skin - inner_skin) / 2 from reference(). Selecting costs a
  // pass over the list, far less than a build, and the candidates are fewer than the pairs.
  void select(const ListParticle<D>* particles, double inner_skin);
  const std::vector<CandidatePair>& candidates() const { return candidates_; }
  // The position in neighbours() of each candidate.
  const std::vector<int>& candidate_pairs() const { return candidate_pairs_; }
  // Positions at the last selection.
  const std::vector<ListParticle<D>>& candidate_reference() const { return candidate_reference_; }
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
  // Appends the partners in row_ (sorted by j) of particle i to both forms of the list.
  void finish_row(int i);
  void build_all_pairs(const Box<D>& box, const ListParticle<D>* particles, int n);
  void build_from_cells(const Box<D>& box, int n);

  std::vector<NeighbourPair<D>> pairs_;
  std::vector<NeighbourRun> runs_;
  std::vector<int> neighbours_;
  std::vector<int> owners_;
  std::vector<Entry> row_;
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
  double side_ = 0.0;
  double skin_ = 0.0;
  long builds_ = 0;
  std::vector<CandidatePair> candidates_;
  std::vector<int> candidate_pairs_;
  std::vector<ListParticle<D>> candidate_reference_;
  double inner_skin_ = 0.0;
  long selections_ = 0;
};

}  // namespace loosepack
