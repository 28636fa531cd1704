#include "loosepack/neighbor/verlet_list.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <omp.h>

#include "loosepack/core/parallel.hpp"

namespace loosepack {

namespace {

constexpr int ipow3(int d) { return d == 0 ? 1 : 3 * ipow3(d - 1); }

// Folds one coordinate into [0, L): x = folded + image * L.
inline void fold(double x, double side, double& folded, double& image) {
  image = std::floor(x / side);
  folded = x - side * image;
  if (folded >= side) {  // rounding can land exactly on L
    folded = 0.0;
    image += 1.0;
  }
}

}  // namespace

template <int D>
bool CellList<D>::build(const Box<D>& box, const ListParticle<D>* particles, int n, double cutoff) {
  // A dilute scene in a huge box would ask for more cells than particles (or overflow int):
  // cells larger than the cut-off stay correct, so their count is capped at about 4 n.
  // Cells are cut in the box's own coordinates (x - shear y, y, z), whose x planes lean:
  // a cell holds every pair closer than the cut-off while its width across them does.
  const double fit = std::floor(box.width() / cutoff);
  const double cap = std::max(3.0, std::ceil(std::pow(4.0 * std::max(n, 1), 1.0 / D)));
  if (!(fit >= 3.0)) return false;
  per_side_ = static_cast<int>(std::min(fit, cap));
  int cells = 1;
  for (int k = 0; k < D; ++k) cells *= per_side_;
  const auto count = static_cast<std::size_t>(n);
  particle_cell_.resize(count);
  cell_start_.assign(static_cast<std::size_t>(cells) + 1, 0);
  sorted_.resize(count);
  folded_.resize(count);
  image_.resize(static_cast<std::size_t>(D) * count);
  const double scale = per_side_ / box.side;
  const bool sheared = box.sheared();
  const auto cell_of = [&](const ListParticle<D>& p, double* folded, double* image) {
    int c = 0;
    for (int k = D - 1; k >= 0; --k) {
      // x is folded along the leaning axis; y is already folded.
      const double along = k == 0 && sheared ? p.x[0] - box.shear * p.x[1] : p.x[k];
      fold(along, box.side, folded[k], image[k]);
      const int ck = std::min(static_cast<int>(folded[k] * scale), per_side_ - 1);
      c = c * per_side_ + ck;
      if (k == 0 && sheared) folded[0] += box.shear * folded[1];
    }
    return c;
  };
  double u[D], m[D];
  for (int i = 0; i < n; ++i) {
    const int c = cell_of(particles[i], u, m);
    particle_cell_[static_cast<std::size_t>(i)] = c;
    ++cell_start_[static_cast<std::size_t>(c) + 1];
  }
  for (int c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
  cursor_.assign(cell_start_.begin(), cell_start_.end() - 1);
  // Counting sort: stable, so each cell lists its particles by increasing index.
  for (int i = 0; i < n; ++i) {
    const int s = cursor_[static_cast<std::size_t>(particle_cell_[static_cast<std::size_t>(i)])]++;
    sorted_[static_cast<std::size_t>(s)] = i;
    auto& f = folded_[static_cast<std::size_t>(s)];
    cell_of(particles[i], f.x, image_.data() + static_cast<std::ptrdiff_t>(D) * s);
    f.radius = particles[i].radius;
  }
  return true;
}


template <int D>
void CellList<D>::neighbours_of(int c, int* out) const {
  int coord[D];
  for (int k = 0; k < D; ++k) {
    coord[k] = c % per_side_;
    c /= per_side_;
  }
  int count = 0;
  if constexpr (D == 2) {
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int cx = (coord[0] + dx + per_side_) % per_side_;
        const int cy = (coord[1] + dy + per_side_) % per_side_;
        out[count++] = cy * per_side_ + cx;
      }
  } else {
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int cx = (coord[0] + dx + per_side_) % per_side_;
          const int cy = (coord[1] + dy + per_side_) % per_side_;
          const int cz = (coord[2] + dz + per_side_) % per_side_;
          out[count++] = (cz * per_side_ + cy) * per_side_ + cx;
        }
  }
}

template <int D>
std::vector<int> spatial_order(const Box<D>& box, const ListParticle<D>* particles, int n,
                               double cell_side) {
  CellList<D> cells;
  if (!cells.build(box, particles, n, cell_side)) {
    std::vector<int> identity(static_cast<std::size_t>(n));
    std::iota(identity.begin(), identity.end(), 0);
    return identity;
  }
  return cells.cell_order();
}

// Shifts of whole box sides k, k_d in {-1, 0, 1}, sit at sum (k_d + 1) 3^d; any others
// (unwrapped particles that drifted boxes apart) are appended as met.
template <int D>
int VerletList<D>::image_of(const double* k) {
  bool small = true;
  for (int d = 0; d < D; ++d) small = small && std::abs(k[d]) <= 1.0;
  if (small) {
    int code = 0;
    for (int d = D - 1; d >= 0; --d) code = 3 * code + static_cast<int>(k[d]) + 1;
    return code;
  }
  const Vec<D> shift = box_.lattice(k);
  for (std::size_t s = ipow3(D); s < shifts_.size(); ++s)
    if (shifts_[s] == shift) return static_cast<int>(s);
  shifts_.push_back(shift);
  return static_cast<int>(shifts_.size()) - 1;
}

// Images ordered by their shift, last axis first: the order of the codes for the small
// shifts, and for the others an order that does not depend on when they were met, so that
// the order of a particle's pairs depends on the pairs only.
template <int D>
bool VerletList<D>::image_after(int a, int b) const {
  if (a == b) return false;
  if (a < ipow3(D) && b < ipow3(D)) return a > b;
  const Vec<D>& sa = shifts_[static_cast<std::size_t>(a)];
  const Vec<D>& sb = shifts_[static_cast<std::size_t>(b)];
  for (int d = D - 1; d >= 0; --d)
    if (sa[d] != sb[d]) return sa[d] > sb[d];
  return false;
}

template <int D>
void VerletList<D>::emit_rows(int n) {
  const auto total = static_cast<std::size_t>(row_start_[static_cast<std::size_t>(n)]);
  pairs_.resize(total);
  ordered_.resize(total);
  for (int i = 0; i < n; ++i) {
    const int start = row_start_[static_cast<std::size_t>(i)];
    const int size = row_start_[static_cast<std::size_t>(i) + 1] - start;
    Entry* row = sorted_entries_.data() + start;
    // Rows are short: insertion sorts, by j for pairs(), then (stable) by image for the runs.
    for (int c = 1; c < size; ++c) {
      const Entry v = row[c];
      int e = c;
      for (; e > 0 && row[e - 1].j > v.j; --e) row[e] = row[e - 1];
      row[e] = v;
    }
    for (int c = 0; c < size; ++c)
      pairs_[static_cast<std::size_t>(start + c)] = {
          i, row[c].j, shifts_[static_cast<std::size_t>(row[c].image)]};
    for (int c = 1; c < size; ++c) {
      const Entry v = row[c];
      int e = c;
      for (; e > 0 && image_after(row[e - 1].image, v.image); --e) row[e] = row[e - 1];
      row[e] = v;
    }
    for (int c = 0; c < size; ++c)
      ordered_[static_cast<std::size_t>(start + c)] = {i, row[c].j, row[c].image};
  }
}

template <int D>
void VerletList<D>::build_all_pairs(const Box<D>& box, const ListParticle<D>* particles, int n) {
  sorted_entries_.clear();
  row_start_.assign(static_cast<std::size_t>(n) + 1, 0);
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      // The y image first: across the y faces a sheared box moves x.
      double k[D], image[D], r2 = 0.0;
      for (int d = D - 1; d >= 0; --d) {
        double r = particles[i].x[d] - particles[j].x[d];
        if (d == 0 && box.sheared()) r += k[1] * box.shear * box.side;
        k[d] = -std::nearbyint(r / box.side);
        image[d] = r + k[d] * box.side;
      }
      for (int d = 0; d < D; ++d) r2 += image[d] * image[d];
      const double reach = particles[i].radius + particles[j].radius + skin_;
      if (r2 < reach * reach) sorted_entries_.push_back({j, image_of(k)});
    }
    row_start_[static_cast<std::size_t>(i) + 1] = static_cast<int>(sorted_entries_.size());
  }
  emit_rows(n);
}

// Each cell against itself and the half of its neighbours that come after it, so that every
// pair is met once; the distance test uses folded positions and is branch-free, as about one
// pair in seven is accepted. The pairs found are then sorted by (i, j) with a counting sort
// on i and short insertion sorts.
template <int D>
void VerletList<D>::build_from_cells(const Box<D>& box, int n) {
  constexpr int stencil = ipow3(D);
  const int per_side = cells_.cells_per_side();
  const int* index = cells_.cell_order().data();
  // The base-3 digits of each stencil cell, its offset + 1 along each axis; the forward half
  // are those after the centre, (stencil - 1) / 2, in this numbering.
  int digit[stencil][D];
  for (int a = 0; a < stencil; ++a)
    for (int d = 0, rest = a; d < D; ++d, rest /= 3) digit[a][d] = rest % 3;
  constexpr int centre = (stencil - 1) / 2;

  std::size_t count = 0;
  const ListParticle<D>* folded = &cells_.folded(0);
  for (int c = 0; c < cells_.cell_count(); ++c) {
    const int begin = cells_.first(c), end = cells_.first(c + 1);
    if (begin == end) continue;
    // The cell's block: its own particles, then those of the forward half of the stencil,
    // moved by the box sides the stencil wraps across. Scanning one long block per particle
    // instead of one short cell at a time saves a mispredicted loop exit per cell.
    block_.clear();
    int coord[D];
    for (int d = 0, rest = c; d < D; ++d, rest /= per_side) coord[d] = rest % per_side;
    for (int a = centre; a < stencil; ++a) {
      int other = 0, wraps = 0;
      double wrap_count[D];
      for (int d = D - 1; d >= 0; --d) {
        const int raw = coord[d] + digit[a][d] - 1;
        const int wrap = raw < 0 ? -1 : (raw >= per_side ? 1 : 0);
        other = other * per_side + raw - wrap * per_side;
        wraps = 3 * wraps + wrap + 1;
        wrap_count[d] = wrap;
      }
      const Vec<D> offset = box.lattice(wrap_count);
      for (int t = cells_.first(other); t < cells_.first(other + 1); ++t) {
        Neighbour q;
        for (int d = 0; d < D; ++d) q.particle.x[d] = folded[t].x[d] + offset[d];
        q.particle.radius = folded[t].radius + skin_;
        q.slot = t;
        q.wraps = wraps;
        block_.push_back(q);
      }
    }
    if (found_.size() < count + static_cast<std::size_t>(end - begin) * block_.size())
      found_.resize(2 * (count + static_cast<std::size_t>(end - begin) * block_.size()));
    Found* out = found_.data();
    const Neighbour* block = block_.data();
    const int block_size = static_cast<int>(block_.size());
    for (int s = begin; s < end; ++s) {
      const ListParticle<D>& p = folded[s];
      for (int b = s - begin + 1; b < block_size; ++b) {
        const ListParticle<D>& q = block[b].particle;
        double r2 = 0.0;
        for (int d = 0; d < D; ++d) r2 += (p.x[d] - q.x[d]) * (p.x[d] - q.x[d]);
        const double reach = p.radius + q.radius;
        out[count] = {s, block[b].slot, block[b].wraps};
        count += static_cast<std::size_t>(r2 < reach * reach);
      }
    }
  }

  // Orient each pair i < j, with k the box sides to add to x_i - x_j, and sort by (i, j).
  row_start_.assign(static_cast<std::size_t>(n) + 1, 0);
  for (std::size_t f = 0; f < count; ++f) {
    const int i = std::min(index[found_[f].slot], index[found_[f].other]);
    ++row_start_[static_cast<std::size_t>(i) + 1];
  }
  for (int i = 0; i < n; ++i) row_start_[i + 1] += row_start_[i];
  sorted_entries_.resize(count);
  for (std::size_t f = 0; f < count; ++f) {
    const Found& found = found_[f];
    const double* image_s = cells_.image(found.slot);
    const double* image_t = cells_.image(found.other);
    // x_s - x_t + (image_t - image_s - wrap) L is the separation through the stencil.
    double k[D];
    for (int d = 0; d < D; ++d) k[d] = image_t[d] - image_s[d] - (digit[found.wraps][d] - 1);
    // Branch-free, as the order of i and j is a coin flip.
    const int a = index[found.slot], b = index[found.other];
    const int i = std::min(a, b), j = std::max(a, b);
    const double sign = a < b ? 1.0 : -1.0;
    for (int d = 0; d < D; ++d) k[d] *= sign;
    const int place = row_start_[static_cast<std::size_t>(i)]++;
    sorted_entries_[static_cast<std::size_t>(place)] = {j, image_of(k)};
  }
  for (int i = n; i > 0; --i) row_start_[i] = row_start_[i - 1];
  row_start_[0] = 0;
  emit_rows(n);
}

template <int D>
void VerletList<D>::build(const Box<D>& box, const ListParticle<D>* particles, int n, double skin) {
  skin_ = skin;
  box_ = box;
  pairs_.clear();
  ordered_.clear();
  shifts_.resize(ipow3(D));
  for (int code = 0; code < ipow3(D); ++code) {
    double k[D];
    for (int d = 0, rest = code; d < D; ++d, rest /= 3) k[d] = rest % 3 - 1;
    shifts_[static_cast<std::size_t>(code)] = box.lattice(k);
  }
  double r_max = 0.0;
  for (int i = 0; i < n; ++i) r_max = std::max(r_max, particles[i].radius);
  if (cells_.build(box, particles, n, 2.0 * r_max + skin))
    build_from_cells(box, n);
  else
    build_all_pairs(box, particles, n);
  shift_records_.resize(shifts_.size());
  for (std::size_t s = 0; s < shifts_.size(); ++s) {
    for (int d = 0; d < D; ++d) shift_records_[s].x[d] = shifts_[s][d];
    shift_records_[s].radius = 0.0;
  }
  reference_.assign(particles, particles + n);
  ++builds_;
}

template <int D>
void VerletList<D>::build(const Box<D>& box, const double* x, const std::vector<double>& radii,
                          double skin) {
  const auto n = radii.size();
  scratch_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < D; ++k) scratch_[i].x[k] = x[D * i + k];
    scratch_[i].radius = radii[i];
  }
  build(box, scratch_.data(), static_cast<int>(n), skin);
}

template <int D>
std::size_t VerletList<D>::select_range(const ListParticle<D>* particles, std::size_t begin,
                                        std::size_t end, CompactPair* pairs, int* positions) const {
  const double inner_skin = inner_skin_;
  std::size_t count = 0;
  for (std::size_t k = begin; k < end; ++k) {
    const CompactPair& pair = ordered_[k];
    const ListParticle<D>& a = particles[pair.i];
    const ListParticle<D>& b = particles[pair.j];
    const Vec<D>& shift = shifts_[static_cast<std::size_t>(pair.image)];
    double r2 = 0.0;
    for (int d = 0; d < D; ++d) r2 += (a.x[d] + shift[d] - b.x[d]) * (a.x[d] + shift[d] - b.x[d]);
    const double reach = a.radius + b.radius + inner_skin;
    pairs[count] = pair;
    positions[count] = static_cast<int>(k);
    count += static_cast<std::size_t>(r2 < reach * reach);
  }
  return count;
}

template <int D>
void VerletList<D>::select(const ListParticle<D>* particles, double inner_skin) {
  inner_skin_ = inner_skin;
  ++selections_;
  const std::size_t total = ordered_.size();
  // Split as the system of these particles is (parallel::threaded).
  if (!parallel::threaded(static_cast<Eigen::Index>(D) * static_cast<Eigen::Index>(reference_.size()))) {
    candidates_.resize(total);
    candidate_pairs_.resize(total);
    const std::size_t count = select_range(particles, 0, total, candidates_.data(), candidate_pairs_.data());
    candidates_.resize(count);
    candidate_pairs_.resize(count);
    return;
  }
  // Each thread selects from its share of the list into its own part; the parts are then
  // joined in list order, so the candidates are those of one pass whatever the split.
  const int team = parallel::threads();
  select_parts_.resize(static_cast<std::size_t>(team));
#pragma omp parallel num_threads(team)
  {
    const std::size_t parts = static_cast<std::size_t>(omp_get_num_threads());
    const std::size_t t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t begin = total * t / parts, end = total * (t + 1) / parts;
    SelectPart& part = select_parts_[t];
    part.pairs.resize(end - begin);
    part.positions.resize(end - begin);
    part.count = select_range(particles, begin, end, part.pairs.data(), part.positions.data());
#pragma omp barrier
#pragma omp single
    {
      std::size_t count = 0;
      for (std::size_t u = 0; u < parts; ++u) {
        select_parts_[u].offset = count;
        count += select_parts_[u].count;
      }
      candidates_.resize(count);
      candidate_pairs_.resize(count);
    }
    std::copy_n(part.pairs.begin(), part.count, candidates_.begin() + static_cast<std::ptrdiff_t>(part.offset));
    std::copy_n(part.positions.begin(), part.count,
                candidate_pairs_.begin() + static_cast<std::ptrdiff_t>(part.offset));
  }
}

template class CellList<2>;
template class CellList<3>;
template class VerletList<2>;
template class VerletList<3>;
template std::vector<int> spatial_order<2>(const Box<2>&, const ListParticle<2>*, int, double);
template std::vector<int> spatial_order<3>(const Box<3>&, const ListParticle<3>*, int, double);

}  // namespace loosepack
