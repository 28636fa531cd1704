#pragma once
// Forces, energy and virial pressure of a packing from one pass over a Verlet list. The
// system is a minimise::Problem: its coordinates are the particle positions, flat, D per
// particle (unwrapped: the list carries the periodic images).
#include <vector>

#include <Eigen/Core>

#include "loosepack/contact/normal.hpp"
#include "loosepack/contact/tangential.hpp"
#include "loosepack/core/packing.hpp"
#include "loosepack/energy/energy_anchor.hpp"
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
  // Skins are lengths (the shared scenes have unit smallest diameter). The list holds the
  // pairs within skin and is rebuilt from cells once a particle has moved
  // (skin - inner_skin) / 2; the force loop screens only the pairs within inner_skin,
  // reselected from the list (a cheap pass) once a particle has moved inner_skin / 2. With
  // FIRE on the shared 1024-particle scenes the cost per evaluation is flat within a few per
  // cent for skin 0.3 to 0.7 and inner_skin 0.02 to 0.1.
  static constexpr double default_skin = 0.4;
  static constexpr double default_inner_skin = 0.05;

  // Takes box, diameters and constants from the packing (positions are passed per call).
  explicit System(const Packing<D>& packing, double skin = default_skin,
                  double inner_skin = default_inner_skin);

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

  // Energy changes measured precisely from x_ref on (minimise::AnchoredEnergy), for
  // line searches that compare energies near a minimum.
  void set_energy_anchor(const Eigen::VectorXd& x_ref);
  void clear_energy_anchor() { anchored_ = false; }
  // E(x) - E(x_ref) of the last evaluation (0 without an anchor).
  double energy_change() const { return energy_change_; }

  // The list numbers particles in the internal order; input_index maps back to the input.
  const VerletList<D>& neighbour_list() const { return list_; }
  int input_index(int internal) const { return order_[static_cast<std::size_t>(internal)]; }
  // Forces a rebuild on the next evaluation (after the caller changed the box, say).
  void invalidate_neighbour_list() { list_needs_build_ = true; }

 private:
  // Copies x into the internal order; reselects the candidates or rebuilds the list as needed.
  void refresh(const Eigen::VectorXd& x);
  void gather_internal_x();
  // Inlined into each caller so that the visitor's running sums stay in registers.
  template <class Visit>
  [[gnu::always_inline]] inline void for_each_contact(const Eigen::VectorXd& x, Visit&& visit);

  Box<D> box_;
  std::vector<double> radii_;
  HarmonicNormal normal_;
  int particles_ = 0;
  double skin_ = default_skin;
  double inner_skin_ = default_inner_skin;
  double travel_ = 0.0;  // bound on any particle's move since the last selection
  // Internally particles are stored in a spatial order fixed at construction, so that the
  // pair loop reads neighbours close in memory; the list holds internal indices.
  // order_[p] is the input index of internal particle p.
  std::vector<int> order_;
  std::vector<ListParticle<D>> internal_;  // positions at the last x, radii
  // Forces per internal particle, D doubles each (unpadded: at large N the loop is bound by
  // memory traffic); zero between evaluations.
  static constexpr int force_stride = D;
  std::vector<double> internal_force_;
  VerletList<D> list_;
  bool list_needs_build_ = true;
  ContactTotals totals_;
  // The anchor sees the internal order: list pairs with internal_radii_ and internal_x_.
  EnergyAnchor<D> anchor_;
  bool anchored_ = false;
  double energy_change_ = 0.0;
  std::vector<double> internal_radii_;
  Eigen::VectorXd internal_x_;
};

}  // namespace loosepack
