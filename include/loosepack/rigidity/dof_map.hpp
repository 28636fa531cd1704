#pragma once
// Numbering of the degrees of freedom of a rigidity matrix or Hessian. Either every
// coordinate in the System layout (positions D N, then arc-length rotations R N), or the
// reduced set of an analysis: rattlers excluded, and the positions of one particle pinned,
// which removes the D global translations exactly (they are zero modes of both matrices,
// so pinning drops D zero eigenvalues and leaves rank and inertia otherwise unchanged).
#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "loosepack/core/vec.hpp"

namespace loosepack::rigidity {

template <int D>
class DofMap {
 public:
  static constexpr int R = rotation_dofs<D>;

  static DofMap full(int particles, bool rotations) {
    DofMap m;
    m.position_.resize(static_cast<std::size_t>(particles));
    m.rotation_.assign(static_cast<std::size_t>(particles), -1);
    for (int i = 0; i < particles; ++i) m.position_[i] = std::int64_t{D} * i;
    m.size_ = std::int64_t{D} * particles;
    m.rotations_ = rotations;
    if (rotations)
      for (int i = 0; i < particles; ++i, m.size_ += R) m.rotation_[i] = m.size_;
    return m;
  }

  // excluded[i]: particle i takes no part (a rattler). With pin, the first included
  // particle's positions are not coordinates.
  static DofMap reduced(const std::vector<bool>& excluded, bool rotations, bool pin = true) {
    DofMap m;
    const auto n = excluded.size();
    m.position_.assign(n, -1);
    m.rotation_.assign(n, -1);
    m.included_.assign(n, false);
    for (std::size_t i = 0; i < n; ++i) {
      if (excluded[i]) continue;
      m.included_[i] = true;
      ++m.particles_;
      if (pin && m.pinned_ < 0) {
        m.pinned_ = static_cast<int>(i);
        continue;
      }
      m.position_[i] = m.size_;
      m.size_ += D;
    }
    m.rotations_ = rotations;
    if (rotations)
      for (std::size_t i = 0; i < n; ++i)
        if (m.included_[i]) {
          m.rotation_[i] = m.size_;
          m.size_ += R;
        }
    return m;
  }

  // First index of the particle's position (D entries) or rotation (R entries); -1 if the
  // particle is excluded or pinned (positions), or has no rotations.
  std::int64_t position(int i) const { return position_[static_cast<std::size_t>(i)]; }
  std::int64_t rotation(int i) const { return rotation_[static_cast<std::size_t>(i)]; }
  bool includes(int i) const {
    return included_.empty() || included_[static_cast<std::size_t>(i)];
  }
  bool has_rotations() const { return rotations_; }
  int pinned() const { return pinned_; }  // -1 if none

  // Columns e_k / sqrt(N'), e_k = 1 on the k-th position of every particle that has position
  // coordinates. Unpinned: the D global translations, orthonormal. Pinned: u such that
  // I - u u^T is the metric of the pinned coordinates y, |x - mean(x)|^2 = y^T (I - u u^T) y
  // for the displacement x they stand for (the pinned particle at rest).
  Eigen::MatrixXd translations() const {
    Eigen::MatrixXd t = Eigen::MatrixXd::Zero(size_, D);
    const double norm = 1.0 / std::sqrt(static_cast<double>(particles()));
    for (std::size_t i = 0; i < position_.size(); ++i)
      if (position_[i] >= 0)
        for (int k = 0; k < D; ++k) t(position_[i] + k, k) = norm;
    return t;
  }
  int particles() const {
    return included_.empty() ? static_cast<int>(position_.size()) : particles_;
  }
  std::int64_t size() const { return size_; }

 private:
  bool rotations_ = false;
  std::vector<std::int64_t> position_;
  std::vector<std::int64_t> rotation_;
  std::vector<bool> included_;  // empty: every particle
  int pinned_ = -1;
  int particles_ = 0;
  std::int64_t size_ = 0;
};

}  // namespace loosepack::rigidity
