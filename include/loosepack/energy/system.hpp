#pragma once
// Forces, energy and virial pressure of a packing from one pass over a Verlet list. The
// system is a minimise::Problem: its coordinates are the particle positions, flat, D per
// particle (unwrapped: the list carries the periodic images).
#include <vector>

#include <Eigen/Core>

#include "loosepack/contact/normal.hpp"
#include "loosepack/contact/tangential.hpp"
#include "loosepack/core/packing.hpp"
#include "loosepack/neighbor/verlet_list.hpp"

namespace loosepack {

// Totals of the last force evaluation.
struct ContactTotals {
  double energy = 0.0;
  double pressure = 0.0;  // contact virial, sum f_n r / (D V)
  double mean_normal_force = 0.0;
  int contacts = 0;
};

// One contact as seen from the current coordinates; n points from j to i.
template <int D>
struct Contact {
  int i;
  int j;
  Vec<D> normal;
  double distance;
  double overlap;
  double normal_force;
};

template <int D, class Tangential = NoTangential>
class System {
 public:
  static constexpr double default_skin = 0.3;  // in units of the smallest diameter

  // Takes box, diameters and constants from the packing (positions are passed per call).
  explicit System(const Packing<D>& packing, double skin = default_skin);

  Eigen::Index size() const { return static_cast<Eigen::Index>(D) * particles_; }
  int particles() const { return particles_; }
  const Box<D>& box() const { return box_; }
  const std::vector<double>& radii() const { return radii_; }

  // Energy at x; writes the force on every particle into force.
  double evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& force);
  double max_block_norm(const Eigen::VectorXd& v) const;
  double force_scale() const { return totals_.mean_normal_force; }
  const ContactTotals& totals() const { return totals_; }

  // Every contact (overlap > 0) at x, ordered by (i, j).
  std::vector<Contact<D>> contacts(const Eigen::VectorXd& x);

  // Coordinates of a packing's positions, and positions written back (wrapped) into it.
  static Eigen::VectorXd coordinates_of(const Packing<D>& packing);
  void store_positions(const Eigen::VectorXd& x, Packing<D>& packing) const;

  const VerletList<D>& neighbour_list() const { return list_; }
  // Forces a rebuild on the next evaluation (after the caller changed the box, say).
  void invalidate_neighbour_list() { list_needs_build_ = true; }

 private:
  void refresh_list(const Eigen::VectorXd& x);
  template <class Visit>
  void for_each_contact(const Eigen::VectorXd& x, Visit&& visit);

  Box<D> box_;
  std::vector<double> radii_;
  HarmonicNormal normal_;
  int particles_ = 0;
  double skin_ = default_skin;
  VerletList<D> list_;
  bool list_needs_build_ = true;
  ContactTotals totals_;
};

}  // namespace loosepack
