#pragma once
// Tangential contact models (DESIGN.md section 2). A model declares what state it needs:
// the history-free model needs none, so a frictionless scene carries no springs, rotations
// or slip projection; the spring model carries one tangential spring per contact and a
// rotation per particle.
#include <cmath>

#include <Eigen/Geometry>

#include "loosepack/core/packed_math.hpp"
#include "loosepack/core/vec.hpp"

namespace loosepack {

// No tangential force: no contact springs, no rotational degrees of freedom.
struct NoTangential {
  static constexpr bool has_springs = false;
  static constexpr bool has_rotations = false;
};

// Linear tangential spring with Coulomb friction: the spring xi of a contact is committed
// at the end of each strain step and the trial spring of the current step is
// T(xi_0) + du_t, projected onto the Coulomb cone.
struct SpringTangential {
  static constexpr bool has_springs = true;
  static constexpr bool has_rotations = true;
};

// w x n for a rotation w (a 3-vector in 3D, a scalar about z in 2D).
inline Vec<3> rotation_cross(const Vec<3>& w, const Vec<3>& n) { return w.cross(n); }
inline Vec<2> rotation_cross(const Eigen::Matrix<double, 1, 1>& w, const Vec<2>& n) {
  return Vec<2>(-w[0] * n[1], w[0] * n[0]);
}

// n x f as a rotation: a 3-vector in 3D, its z component in 2D.
inline Vec<3> normal_cross(const Vec<3>& n, const Vec<3>& f) { return n.cross(f); }
inline Eigen::Matrix<double, 1, 1> normal_cross(const Vec<2>& n, const Vec<2>& f) {
  return Eigen::Matrix<double, 1, 1>(n[0] * f[1] - n[1] * f[0]);
}

// The projection onto a slip limit Y: |k_t xi| <= Y afterwards.
template <int D>
inline bool project_onto_cone(Vec<D>& xi, double length, double kt, double limit) {
  if (!(kt * length > limit)) return false;
  xi *= limit / (kt * length);
  return true;
}

// The Coulomb slip projection: if the spring force k_t |xi| exceeds mu f_n, xi is shortened
// along itself to |xi| = mu f_n / k_t, and the contact slides (returns true). The force
// on i is then -k_t xi, of magnitude mu f_n exactly; a spring within the cone is untouched.
// |xi| already known.
template <int D>
inline bool project_onto_coulomb_cone(Vec<D>& xi, double length, double kt, double mu, double fn) {
  return project_onto_cone(xi, length, kt, mu * fn);
}

// The same with |xi| computed.
template <int D>
inline bool project_onto_coulomb_cone(Vec<D>& xi, double kt, double mu, double fn) {
  return project_onto_coulomb_cone(xi, xi.norm(), kt, mu, fn);
}

// The tangential part of one contact's state at the current coordinates.
template <int D>
struct TangentialForce {
  Vec<D> spring = Vec<D>::Zero();  // trial spring after the slip projection: to be committed
  Vec<D> force = Vec<D>::Zero();   // on i: -k_t spring, which sets the torques
  // On i, and minus it on j: the part of the incremental potential's gradient that comes
  // from the turning of the tangent plane within the step (DESIGN.md section 2). It is of
  // order |f_t| times the step's relative displacement over r, and zero at the start of a
  // step, where the contact's force is that of the spring alone.
  Vec<D> transport_force = Vec<D>::Zero();
  double trial_length = 0.0;  // |xi_trial| before the projection
  bool sliding = false;
};

// Contacts handed to tangential_forces at once: enough for the square roots and divisions
// of successive contacts to overlap, few enough for the arrays to stay in L1.
inline constexpr int tangential_batch = 32;

// The trial springs e = T(xi_0) + du_t of count <= tangential_batch contacts and the
// gradient of their incremental potential W(e; Y) (the Huber function of
// spring_potential). Each contact comes with its committed spring xi0, its relative
// displacement u = (x_i - x_i0) - (x_j - x_j0) and rotation w = q_i + q_j since the step
// started, its normal n (from j to i), 1 / r and its slip limit Y: mu f_n under the Coulomb
// law, or a limit frozen for a minimisation. du = u - w x n; T carries xi_0 onto the
// tangent plane: its normal part removed and the rest rescaled to the old length (zero if
// nothing is left). The spring's force -dW/de is -k_t e inside the limit and -Y e / |e|
// beyond it (the slip projection); since e depends on n = r / |r|, the exact gradient has
// one more term, transport_force (computed where exact_gradient is set). Stage by stage
// over the batch, so that the square roots go two at a time.
template <int D>
inline void tangential_forces(int count, const Vec<D>* xi0, const Vec<D>* u, const Rot<D>* w,
                              const Vec<D>* n, const double* inv_r, const double* limit,
                              double kt, bool exact_gradient, TangentialForce<D>* t) {
  Vec<D> in_plane[tangential_batch], du_t[tangential_batch];
  double length2[tangential_batch], in_plane2[tangential_batch], root[tangential_batch],
      length[tangential_batch];
  for (int k = 0; k < count; ++k) {
    length2[k] = xi0[k].squaredNorm();
    in_plane[k] = xi0[k] - xi0[k].dot(n[k]) * n[k];
    in_plane2[k] = in_plane[k].squaredNorm();
    const Vec<D> du = u[k] - rotation_cross(w[k], n[k]);
    du_t[k] = du - du.dot(n[k]) * n[k];
  }
  // Lanes with nothing to transport give 0/0; their roots are not used.
  sqrt_of_quotients(length2, in_plane2, root, count);
  for (int k = 0; k < count; ++k) {
    const bool lost = length2[k] == 0.0 || in_plane2[k] == 0.0;
    if (lost) root[k] = 0.0;
    t[k].spring = in_plane[k] * root[k] + du_t[k];
    length2[k] = t[k].spring.squaredNorm();
  }
  square_roots(length2, length, count);
  for (int k = 0; k < count; ++k) {
    t[k].trial_length = length[k];
    t[k].sliding = project_onto_cone(t[k].spring, length[k], kt, limit[k]);
    t[k].force = -kt * t[k].spring;
    if (!exact_gradient) continue;
    // P J_n^T g with g = -force: how W changes as n turns, at fixed u and w.
    const Vec<D> g = -t[k].force;
    const Vec<D> wg = rotation_cross(w[k], g);
    Vec<D> turn = -u[k].dot(n[k]) * g + (wg - wg.dot(n[k]) * n[k]);
    if (root[k] != 0.0) {
      const Vec<D> a = xi0[k] - xi0[k].dot(n[k]) * n[k];
      const Vec<D> g_across = g - a * (a.dot(g) / a.squaredNorm());
      turn -= (root[k] * xi0[k].dot(n[k])) * g_across;
    }
    t[k].transport_force = -inv_r[k] * turn;
  }
}

// The same for one contact.
template <int D>
inline TangentialForce<D> tangential_force(const Vec<D>& xi0, const Vec<D>& u, const Rot<D>& w,
                                           const Vec<D>& n, double inv_r, double kt, double limit) {
  TangentialForce<D> t;
  tangential_forces<D>(1, &xi0, &u, &w, &n, &inv_r, &limit, kt, true, &t);
  return t;
}

// The incremental potential W(e; Y) of one tangential spring (a Huber function): k_t |e|^2 / 2
// inside the slip limit Y and, once it slides, continued linearly in |e| with slope Y, so
// that its gradient in e is minus the projected force. Convex and C^1 in e.
inline double spring_potential(double kt, double trial_length, double limit, bool sliding) {
  if (!sliding) return 0.5 * kt * trial_length * trial_length;
  return limit * trial_length - 0.5 * limit * limit / kt;
}

}  // namespace loosepack
