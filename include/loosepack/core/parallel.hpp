#pragma once
// Threads for the force loop and the minimisers' vector work, with results that do not
// depend on the thread count. Sums are cut into blocks fixed by the length alone; each block
// is summed in order and the block sums in block order, and threads only decide who
// computes which block. Elementwise work and maxima are exact under any split.
#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Core>
#include <omp.h>

namespace loosepack::parallel {

// Threads used from now on (>= 1); 1 until set.
void set_threads(int count);
int threads();
// Processors OpenMP sees: the default of the command line.
int available_threads();

// The fixed blocks of a sum over n terms: one block up to 2^14 terms, where threads do not
// pay; above, a multiple of 8 blocks (at most 512) of whole 8-term groups.
struct Blocks {
  Eigen::Index count = 1;
  Eigen::Index size = 0;
  Eigen::Index begin(Eigen::Index b) const { return b * size; }
  Eigen::Index end(Eigen::Index b, Eigen::Index n) const { return std::min(n, (b + 1) * size); }
};
Blocks blocks_of(Eigen::Index n);
constexpr Eigen::Index max_blocks = 512;
// Work on at most this many terms (coordinates, for a system's vectors and loops) stays on
// one thread: a system of 4,096 particles in 3D, 12,288 coordinates, ran FIRE 1.7x slower on
// two threads than on one, where the fork and join of each parallel region and the traffic
// between the cores cost more than the split saves. The same bound as blocks_of's one block,
// so a system is split in every respect or in none.
constexpr Eigen::Index worth_threads = Eigen::Index{1} << 14;
inline bool threaded(Eigen::Index terms) { return threads() > 1 && terms > worth_threads; }

namespace detail {
// Runs body(begin, end) over [0, n) split between the threads when there are several and n
// is worth it; body must not throw.
template <class Body>
void split(Eigen::Index n, Body&& body) {
  if (!threaded(n)) {
    body(Eigen::Index{0}, n);
    return;
  }
#pragma omp parallel num_threads(threads())
  {
    const Eigen::Index parts = omp_get_num_threads();
    const Eigen::Index t = omp_get_thread_num();
    body(n * t / parts, n * (t + 1) / parts);
  }
}
}  // namespace detail

// A segment of every vector it is applied to: each(n, [&](auto s) { s(x) += a * s(h); }).
struct Segment {
  Eigen::Index begin, length;
  // Also of a temporary column, which the segment then holds by value.
  template <class V>
  auto operator()(V&& v) const {
    return v.segment(begin, length);
  }
};

// Elementwise work over [0, n), split between the threads.
template <class Body>
void each(Eigen::Index n, Body&& body) {
  detail::split(n, [&](Eigen::Index b, Eigen::Index e) { body(Segment{b, e - b}); });
}

// The largest of term(begin, end) over a split of [0, n): exact, whatever the split. NaN
// terms are skipped, as std::max(largest, NaN) does. Each index stands for terms_each terms
// (a particle's coordinates) in deciding whether to split.
template <class Term>
double max_over(Eigen::Index n, Term&& term, Eigen::Index terms_each = 1) {
  if (!threaded(n * terms_each)) return term(Eigen::Index{0}, n);
  double largest[max_blocks];
  const int parts = std::min<int>(threads(), max_blocks);
#pragma omp parallel for schedule(static) num_threads(parts)
  for (int t = 0; t < parts; ++t) largest[t] = term(n * t / parts, n * (t + 1) / parts);
  double out = largest[0];
  for (int t = 1; t < parts; ++t) out = std::max(out, largest[t]);
  return out;
}

// K sums over the fixed blocks b of term(b, begin, end) (a std::array<double, K>), in
// block order; term may also do elementwise work on its block.
template <std::size_t K, class Term>
std::array<double, K> sums_over_blocks(Eigen::Index n, Term&& term) {
  const Blocks blocks = blocks_of(n);
  if (blocks.count == 1) return term(Eigen::Index{0}, Eigen::Index{0}, n);
  std::array<double, K> partial[max_blocks];
#pragma omp parallel for schedule(static) num_threads(threads()) if (threads() > 1)
  for (Eigen::Index b = 0; b < blocks.count; ++b)
    partial[b] = term(b, blocks.begin(b), blocks.end(b, n));
  std::array<double, K> sum = partial[0];
  for (Eigen::Index b = 1; b < blocks.count; ++b)
    for (std::size_t k = 0; k < K; ++k) sum[k] += partial[b][k];
  return sum;
}
template <class Term>
double sum_over_blocks(Eigen::Index n, Term&& term) {
  return sums_over_blocks<1>(n, [&](Eigen::Index b, Eigen::Index begin, Eigen::Index end) {
    return std::array<double, 1>{term(b, begin, end)};
  })[0];
}

// a.b and |a|^2 in fixed blocks; up to 2^14 terms Eigen's own.
template <class A, class B>
double dot(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  if (blocks_of(a.size()).count == 1) return a.dot(b);
  return sum_over_blocks(a.size(), [&](Eigen::Index, Eigen::Index begin, Eigen::Index end) {
    return a.segment(begin, end - begin).dot(b.segment(begin, end - begin));
  });
}
template <class A>
double squared_norm(const Eigen::MatrixBase<A>& a) {
  if (blocks_of(a.size()).count == 1) return a.squaredNorm();
  return sum_over_blocks(a.size(), [&](Eigen::Index, Eigen::Index begin, Eigen::Index end) {
    return a.segment(begin, end - begin).squaredNorm();
  });
}

// Whether every entry is finite.
bool all_finite(const Eigen::VectorXd& v);

}  // namespace loosepack::parallel
