#pragma once
// The incremental potential of one contact within a strain step (DESIGN.md section 2),
// Pi_c = k_n delta^2 / 2 + W(e; Y), and its gradient, written once for any scalar type: in
// doubles it is the slow, obviously correct reference of the force loop; in forward-mode
// automatic differentiation (Eigen's AutoDiffScalar) its derivative is the exact Hessian
// that Newton's method factorises.
//
// The contact's coordinates are s = x_i - x_j and w = q_i + q_j (arc-length rotations):
// Pi_c depends on nothing else, so its gradient in (x_i, x_j, q_i, q_j) is (g_s, -g_s, g_w,
// g_w). The variables enter as r = r_now + ds, u = u_now + ds and w = w_now + dw, with
// r the separation from j to i and u the relative displacement since the step started.
#include <cmath>

#include <Eigen/Core>

#include "loosepack/core/vec.hpp"

namespace loosepack {

// What a contact brings to the step besides its coordinates.
template <int D>
struct StepContactParameters {
  Vec<D> spring0 = Vec<D>::Zero();  // committed spring, in the tangent plane of the step's start
  bool sprung = false;              // false: no tangential force (formed within the step)
  double reach = 0.0;               // R_i + R_j
  double kn = 1.0;
  double kt = 1.0;
  double limit = 0.0;  // slip limit Y, frozen
};

namespace detail {
inline double value_of(double v) { return v; }
template <class S>
double value_of(const S& v) {
  return v.value();
}

template <class S>
Eigen::Matrix<S, 3, 1> cross(const Eigen::Matrix<S, 3, 1>& w, const Eigen::Matrix<S, 3, 1>& v) {
  return w.cross(v);
}
// w x v for a rotation w about z.
template <class S>
Eigen::Matrix<S, 2, 1> cross(const Eigen::Matrix<S, 1, 1>& w, const Eigen::Matrix<S, 2, 1>& v) {
  return Eigen::Matrix<S, 2, 1>(-w[0] * v[1], w[0] * v[0]);
}
// n x g as a rotation.
template <class S>
Eigen::Matrix<S, 3, 1> normal_cross(const Eigen::Matrix<S, 3, 1>& n, const Eigen::Matrix<S, 3, 1>& g) {
  return n.cross(g);
}
template <class S>
Eigen::Matrix<S, 1, 1> normal_cross(const Eigen::Matrix<S, 2, 1>& n, const Eigen::Matrix<S, 2, 1>& g) {
  return Eigen::Matrix<S, 1, 1>(n[0] * g[1] - n[1] * g[0]);
}
}  // namespace detail

// Gradient (g_s, g_w) of Pi_c at (r, u, w), and Pi_c itself. Where the particles do not
// overlap at r only the spring's W counts (a sprung contact that opened within the step).
template <int D, class S>
void step_contact_gradient(const Eigen::Matrix<S, D, 1>& r, const Eigen::Matrix<S, D, 1>& u,
                           const Eigen::Matrix<S, rotation_dofs<D>, 1>& w,
                           const StepContactParameters<D>& c, Eigen::Matrix<S, D, 1>& g_s,
                           Eigen::Matrix<S, rotation_dofs<D>, 1>& g_w, S& energy) {
  using std::sqrt;
  using V = Eigen::Matrix<S, D, 1>;
  g_s.setZero();
  g_w.setZero();
  energy = S(0.0);
  const S dist = sqrt(r.squaredNorm());
  if (!(detail::value_of(dist) > 0.0)) return;
  const S overlap = c.reach - dist;
  const V n = r / dist;
  if (detail::value_of(overlap) > 0.0) {
    const S fn = c.kn * overlap;
    energy = 0.5 * c.kn * overlap * overlap;
    g_s = -fn * n;
  }
  if (!c.sprung) return;

  // e = T(xi0) + P (u - w x n), T the transport onto the plane of n.
  const V xi0 = c.spring0.template cast<S>();
  const S xi0_n = xi0.dot(n);
  const V a = xi0 - xi0_n * n;
  const S a2 = a.squaredNorm();
  const double s2 = c.spring0.squaredNorm();
  const bool transported = s2 > 0.0 && detail::value_of(a2) > 0.0;
  const S rescale = transported ? S(sqrt(S(s2) / a2)) : S(0.0);
  const V du = u - detail::cross(w, n);
  const V e = rescale * a + (du - du.dot(n) * n);
  const S length = sqrt(e.squaredNorm());
  const bool sliding = c.kt * detail::value_of(length) > c.limit;
  // g = dW/de.
  V g = c.kt * e;
  if (sliding) {
    g = (c.limit / length) * e;
    energy += c.limit * length - 0.5 * c.limit * c.limit / c.kt;
  } else {
    energy += 0.5 * c.kt * e.squaredNorm();
  }
  // dW/dr = (P / |r|) J_n^T g, with J_n = de/dn at fixed u and w.
  const V wg = detail::cross(w, g);
  V turn = -u.dot(n) * g + (wg - wg.dot(n) * n);
  if (transported) turn -= (rescale * xi0_n) * (g - a * (a.dot(g) / a2));
  g_s += g + turn / dist;
  g_w = -detail::normal_cross(n, g);
}

}  // namespace loosepack
