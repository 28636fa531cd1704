#include "loosepack/core/parallel.hpp"

#include <stdexcept>

namespace loosepack::parallel {

namespace {
int thread_count = 1;
}

void set_threads(int count) {
  if (count < 1) throw std::invalid_argument("threads must be at least 1");
  thread_count = count;
}

int threads() { return thread_count; }

int available_threads() { return std::max(1, omp_get_num_procs()); }

Blocks blocks_of(Eigen::Index n) {
  constexpr Eigen::Index single = Eigen::Index{1} << 14;
  if (n <= single) return {1, n};
  constexpr Eigen::Index group = 8;
  const Eigen::Index count = std::min<Eigen::Index>(max_blocks, group * ((n + group * single - 1) / (group * single)));
  const Eigen::Index size = group * ((n + count * group - 1) / (count * group));
  return {(n + size - 1) / size, size};
}

bool all_finite(const Eigen::VectorXd& v) {
  const double bad = max_over(v.size(), [&](Eigen::Index begin, Eigen::Index end) {
    return v.segment(begin, end - begin).allFinite() ? 0.0 : 1.0;
  });
  return bad == 0.0;
}

}  // namespace loosepack::parallel
