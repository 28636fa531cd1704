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

// The Coulomb slip projection: if the spring force k_t |xi| exceeds mu f_n, xi is shortened
// along itself to |xi| = mu f_n / k_t, and the contact slides (returns true). The force
// on i is then -k_t xi, of magnitude mu f_n exactly; a spring within the cone is untouched.
template <int D>
inline bool project_onto_coulomb_cone(Vec<D>& xi, double kt, double mu, double fn) {
  return project_onto_coulomb_cone(xi, xi.norm(), kt, mu, fn);
}

// The same with |xi| already known.
template <int D>
inline bool project_onto_coulomb_cone(Vec<D>& xi, double length, double kt, double mu, double fn) {
  const double limit = mu * fn;
  if (!(kt * length > limit)) return false;
  xi *= limit / (kt * length);
  return true;
}

// The tangential part of one contact's state at the current coordinates.
template <int D>
struct TangentialForce {
  Vec<D> spring = Vec<D>::Zero();  // trial spring after the slip projection: to be committed
  Vec<D> force = Vec<D>::Zero();   // on i: -k_t spring
  double trial_length = 0.0;  // |xi_trial| before the projection
  bool sliding = false;
};

// Contacts handed to tangential_forces at once: enough for the square roots and divisions
// of successive contacts to overlap, few enough for the arrays to stay in L1.
inline constexpr int tangential_batch = 32;

// The trial springs T(xi_0) + du_t of count <= tangential_batch contacts, each from its
// committed spring xi0, normal n (from j to i) and relative contact-point displacement du
// since the step started, projected onto the cone. T carries xi_0 onto the tangent plane:
// its normal part removed and the rest rescaled to the old length (zero if nothing is
// left). Stage by stage over the batch, so that the square roots go two at a time.
template <int D>
inline void tangential_forces(int count, const Vec<D>* xi0, const Vec<D>* du, const Vec<D>* n,
                              const double* fn, double kt, double mu, TangentialForce<D>* t) {
  Vec<D> in_plane[tangential_batch], du_t[tangential_batch];
  double length2[tangential_batch], in_plane2[tangential_batch], root[tangential_batch];
  for (int k = 0; k < count; ++k) {
    length2[k] = xi0[k].squaredNorm();
    in_plane[k] = xi0[k] - xi0[k].dot(n[k]) * n[k];
    in_plane2[k] = in_plane[k].squaredNorm();
    du_t[k] = du[k] - du[k].dot(n[k]) * n[k];
  }
  // Lanes with nothing to transport give 0/0; their roots are not used.
  sqrt_of_quotients(length2, in_plane2, root, count);
  for (int k = 0; k < count; ++k) {
    const bool lost = length2[k] == 0.0 || in_plane2[k] == 0.0;
    const Vec<D> transported = lost ? Vec<D>::Zero() : Vec<D>(in_plane[k] * root[k]);
    t[k].spring = transported + du_t[k];
    length2[k] = t[k].spring.squaredNorm();
  }
  square_roots(length2, root, count);
  for (int k = 0; k < count; ++k) {
    t[k].trial_length = root[k];
    t[k].sliding = project_onto_coulomb_cone(t[k].spring, root[k], kt, mu, fn[k]);
    t[k].force = -kt * t[k].spring;
  }
}

// The same for one contact.
template <int D>
inline TangentialForce<D> tangential_force(const Vec<D>& xi0, const Vec<D>& du, const Vec<D>& n,
                                           double kt, double mu, double fn) {
  TangentialForce<D> t;
  tangential_forces<D>(1, &xi0, &du, &n, &fn, kt, mu, &t);
  return t;
}

// The minimisers' potential of one tangential spring: k_t |xi|^2 / 2 inside the cone and,
// once it slides, continued linearly in |xi_trial| with slope mu f_n, so that its gradient
// in xi_trial (f_n and n fixed) is minus the projected force.
inline double spring_potential(double kt, double trial_length, double limit, bool sliding) {
  if (!sliding) return 0.5 * kt * trial_length * trial_length;
  return limit * trial_length - 0.5 * limit * limit / kt;
}

}  // namespace loosepack
