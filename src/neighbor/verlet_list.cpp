#include "loosepack/neighbor/verlet_list.hpp"

#include <algorithm>
#include <cmath>

namespace loosepack {

template <int D>
bool CellList<D>::build(const Box<D>& box, const double* x, int n, double cutoff) {
  per_side_ = static_cast<int>(std::floor(box.side / cutoff));
  if (per_side_ < 3) return false;
  int cells = 1;
  for (int k = 0; k < D; ++k) cells *= per_side_;
  particle_cell_.resize(static_cast<std::size_t>(n));
  cell_start_.assign(static_cast<std::size_t>(cells) + 1, 0);
  sorted_.resize(static_cast<std::size_t>(n));
  const double scale = per_side_ / box.side;
  for (int i = 0; i < n; ++i) {
    int c = 0;
    for (int k = D - 1; k >= 0; --k) {
      const double u = x[D * i + k] - box.side * std::floor(x[D * i + k] / box.side);
      const int ck = std::min(static_cast<int>(u * scale), per_side_ - 1);
      c = c * per_side_ + ck;
    }
    particle_cell_[static_cast<std::size_t>(i)] = c;
    ++cell_start_[static_cast<std::size_t>(c) + 1];
  }
  for (int c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
  cursor_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (int i = 0; i < n; ++i) sorted_[static_cast<std::size_t>(cursor_[particle_cell_[i]]++)] = i;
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
void VerletList<D>::add_pair_if_close(int i, int j, const Box<D>& box, const double* x,
                                      const std::vector<double>& radii) {
  Vec<D> r;
  for (int k = 0; k < D; ++k) r[k] = x[D * i + k] - x[D * j + k];
  const Vec<D> image = box.minimum_image(r);
  const double reach = radii[static_cast<std::size_t>(i)] + radii[static_cast<std::size_t>(j)] + skin_;
  if (image.squaredNorm() < reach * reach) pairs_.push_back({i, j, image - r});
}

template <int D>
void VerletList<D>::build(const Box<D>& box, const double* x, const std::vector<double>& radii,
                          double skin) {
  const int n = static_cast<int>(radii.size());
  skin_ = skin;
  pairs_.clear();
  const double r_max = *std::max_element(radii.begin(), radii.end());
  if (cells_.build(box, x, n, 2.0 * r_max + skin)) {
    constexpr int stencil = D == 2 ? 9 : 27;
    int adjacent[stencil];
    for (int c = 0; c < cells_.cell_count(); ++c) {
      cells_.neighbours_of(c, adjacent);
      for (const int* pi = cells_.begin(c); pi != cells_.end(c); ++pi)
        for (int a = 0; a < stencil; ++a)
          for (const int* pj = cells_.begin(adjacent[a]); pj != cells_.end(adjacent[a]); ++pj)
            if (*pi < *pj) add_pair_if_close(*pi, *pj, box, x, radii);
    }
    // Sorting by (i, j) makes the summation order, and so every bit of the forces,
    // independent of how particles fall into cells.
    std::sort(pairs_.begin(), pairs_.end(),
              [](const auto& a, const auto& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
  } else {
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) add_pair_if_close(i, j, box, x, radii);
  }
  reference_.assign(x, x + static_cast<std::ptrdiff_t>(D) * n);
  ++builds_;
}

template <int D>
bool VerletList<D>::needs_rebuild(const double* x) const {
  if (reference_.empty()) return true;
  const double limit = 0.25 * skin_ * skin_;
  const std::size_t n = reference_.size() / D;
  for (std::size_t i = 0; i < n; ++i) {
    double d2 = 0.0;
    for (int k = 0; k < D; ++k) {
      const double d = x[D * i + k] - reference_[D * i + k];
      d2 += d * d;
    }
    if (d2 > limit) return true;
  }
  return false;
}

template class CellList<2>;
template class CellList<3>;
template class VerletList<2>;
template class VerletList<3>;

}  // namespace loosepack
