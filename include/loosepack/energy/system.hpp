#pragma once
// Forces, energy and virial pressure of a packing from one pass over a Verlet list. The
// system is a minimise::Problem: its coordinates are the particle positions, flat, D per
// particle (unwrapped: the list carries the periodic images). With a spring model they are
// followed by the arc-length rotations q_i = R_i theta_i of every particle, and the
// generalised forces by tau_i / R_i (DESIGN.md section 2).
#include <type_traits>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "loosepack/contact/normal.hpp"
#include "loosepack/contact/tangential.hpp"
#include "loosepack/core/packing.hpp"
#include "loosepack/core/parallel.hpp"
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
  // Zero without a spring model.
  Vec<D> tangential_force = Vec<D>::Zero();  // on i
  Vec<D> spring = Vec<D>::Zero();            // the spring that would be committed at x
  bool sliding = false;                      // projected onto the Coulomb cone at x
};

// One contact of a strain step as the incremental potential sees it: the pair (input
// indices, r from j to i), its relative displacement u and rotation w = q_i + q_j since
// the step started, its committed spring and its slip limit (DESIGN.md section 2). With
// frozen limits a spring whose contact has opened within the step is one too (Tresca: its
// limit holds until the next commit), with no normal force.
template <int D>
struct StepContact {
  int i;
  int j;
  Vec<D> separation;  // x_i + image shift - x_j
  Vec<D> displacement;
  Rot<D> rotation;
  Vec<D> spring0;
  bool sprung;  // carries a spring in this step (false: formed within it)
  double reach;  // R_i + R_j
  double limit;  // frozen, or mu f_n under the Coulomb law
};

// The contact state a spring model carries, in the internal order.
template <int D>
struct SpringState {
  struct Committed {
    int a, b;  // internal indices, a < b
    Vec<D> xi;  // spring of a against b
  };
  double mu = 0.0;
  double kt = 0.0;
  std::vector<Vec<D>> reference;  // positions at the start of the strain step
  // Simple shear of the box since the step started (System::shear_box): a pair seen
  // through the images across the y faces moves by step_shear * shift_y along x on top of
  // its particles' displacements.
  double step_shear = 0.0;
  std::vector<Committed> committed;  // sorted by (a, b)
  std::vector<int> slot;             // per list pair (ordered_pairs order): committed index or -1
  std::vector<double> rotation;      // q of the last evaluation, rotation_dofs<D> per particle
  std::vector<double> torque;        // tau / R, zero between evaluations
  // Slip limit Y of each committed spring while limits_frozen; mu f_n of the evaluation
  // otherwise.
  std::vector<double> limit;
  bool limits_frozen = false;
  int sliding_contacts = 0;          // at the last evaluation
  double elastic_energy = 0.0;       // normal + k_t |xi|^2 / 2 with projected springs
};
struct NoSpringState {};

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
  // With a spring model the packing's positions are the reference of the strain step
  // (displacements and rotations are measured from them) and its springs are the
  // committed ones.
  explicit System(const Packing<D>& packing, double skin = default_skin,
                  double inner_skin = default_inner_skin);

  static constexpr bool frictional_model = Tangential::has_springs;
  static constexpr int rotation_block = Tangential::has_rotations ? rotation_dofs<D> : 0;
  Eigen::Index size() const { return static_cast<Eigen::Index>(D + rotation_block) * particles_; }
  int particles() const { return particles_; }
  const Box<D>& box() const { return box_; }
  const std::vector<double>& radii() const { return radii_; }

  // Energy at x; writes the force on every particle into force (then tau / R with a
  // spring model). With springs and frozen slip limits (freeze_limits) the energy is the
  // step's incremental potential Pi = sum k_n delta^2 / 2 + sum W(e; Y) and the force minus
  // its exact gradient; otherwise the force is the Coulomb law of DESIGN.md section 2
  // (Y = mu f_n, which has no potential once f_n moves) and the energy the same sum with
  // those limits. The two agree at the start of a step. totals().energy is the elastic
  // energy with projected springs.
  double evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& force);
  double max_block_norm(const Eigen::VectorXd& v) const;
  double force_scale() const { return totals_.mean_normal_force; }
  // The round-off of a force formed from positions of magnitude L: about eps k_n L per
  // contact, a few contacts per particle, more where springs and torques add theirs. (Seen
  // from other origins, random N = 1024 packings balanced by Newton have max forces of
  // 5-7 eps k_n L, 2D and 3D, without friction; a frictional 3D state of the reference
  // study, 8.1-8.7.) No minimiser can balance a packing below it; the stopping rule's
  // absolute floor is at least this.
  double force_floor() const {
    constexpr double contacts_round_off = Tangential::has_springs ? 16.0 : 8.0;
    return contacts_round_off * std::numeric_limits<double>::epsilon() * normal_.kn * box_.side;
  }
  const ContactTotals& totals() const { return totals_; }

  // Every contact (overlap > 0) at x, ordered by (i, j).
  std::vector<Contact<D>> contacts(const Eigen::VectorXd& x);
  // Contacts sliding at the last evaluation (0 without springs).
  int sliding_contacts() const;
  double mu() const { return mu_; }
  double kn() const { return normal_.kn; }

  // Freezes the slip limit of every spring at Y = mu f_n of x (0 where its contact is open
  // at x): the minimisers then see an ordinary potential, Pi, C^1 and with a tangential
  // part convex in the springs. A spring keeps its limit if its contact opens (Tresca), so
  // that Pi has no step there. release_limits goes back to the Coulomb law.
  void freeze_limits(const Eigen::VectorXd& x)
    requires(Tangential::has_springs);
  void release_limits()
    requires(Tangential::has_springs)
  {
    if constexpr (Tangential::has_springs) springs_.limits_frozen = false;
  }
  // The contacts of x with what the incremental potential needs of them, ordered by (i, j)
  // of the pair loop's orientation.
  std::vector<StepContact<D>> step_contacts(const Eigen::VectorXd& x)
    requires(Tangential::has_springs);
  double kt() const {
    if constexpr (Tangential::has_springs) return springs_.kt;
    return 0.0;
  }

  // Coordinates of a packing's positions (then zero rotations with a spring model), and
  // positions written back (wrapped) into it.
  static Eigen::VectorXd coordinates_of(const Packing<D>& packing);
  void store_positions(const Eigen::VectorXd& x, Packing<D>& packing) const;
  // Shears the box by dgamma (x -> x + dgamma y; its shear kept in [-1/2, 1/2] by whole
  // lattice vectors). The caller moves the positions. With a spring model this is part of
  // the strain step: the displacements since its start include the images' move.
  void shear_box(double dgamma);
  // The end of a strain step: positions stored, and with a spring model the springs of
  // the contacts at x committed (projected; contacts that opened are dropped).
  void store_state(const Eigen::VectorXd& x, Packing<D>& packing);

  // Energy changes measured precisely from x_ref on (minimise::AnchoredEnergy), for
  // line searches that compare energies near a minimum. Frictional forces have no
  // potential, so a spring model offers none.
  void set_energy_anchor(const Eigen::VectorXd& x_ref)
    requires(!Tangential::has_springs);
  void clear_energy_anchor()
    requires(!Tangential::has_springs)
  {
    anchored_ = false;
  }
  // E(x) - E(x_ref) of the last evaluation (0 without an anchor).
  double energy_change() const { return energy_change_; }

  // The list numbers particles in the internal order; input_index maps back to the input.
  const VerletList<D>& neighbour_list() const { return list_; }
  int input_index(int internal) const { return order_[static_cast<std::size_t>(internal)]; }

  // Coordinates (or forces) permuted into the internal order, positions and rotations
  // each by input_index, and back. While use_internal_order(true), evaluate,
  // set_energy_anchor and max_block_norm take and give vectors in the internal order:
  // a minimiser's vectors are then split between threads as the force loop splits space,
  // and read in the order the loop reads them. The other members keep the input order.
  Eigen::VectorXd to_internal_order(const Eigen::VectorXd& x) const { return permuted(x, true); }
  Eigen::VectorXd to_input_order(const Eigen::VectorXd& y) const { return permuted(y, false); }
  void use_internal_order(bool on) { internal_order_ = on; }
  bool in_internal_order() const { return internal_order_; }
  // Whether a minimiser should run in the internal order: once its vectors are long
  // enough to be summed in blocks (parallel::blocks_of) and no longer sit in the nearest
  // caches. Below that the input order is kept, and with it the bits of small systems.
  bool prefers_internal_order() const { return parallel::blocks_of(size()).count > 1; }

 private:
  Eigen::VectorXd permuted(const Eigen::VectorXd& v, bool into_internal) const;
  // Copies x into the internal order; reselects the candidates or rebuilds the list as needed.
  void refresh(const Eigen::VectorXd& x);
  void gather_internal_x();
  double evaluate_frictional(const Eigen::VectorXd& x, Eigen::VectorXd& force);
  // Relative displacement of internal a against b (the pair at list position index), and
  // the sum of their arc-length rotations, since the strain step started.
  [[gnu::always_inline]] inline Vec<D> relative_displacement(int index, int a, int b) const
    requires(Tangential::has_springs);
  [[gnu::always_inline]] inline Rot<D> rotation_sum(int a, int b) const
    requires(Tangential::has_springs);
  // Under the Coulomb law (Y = mu f_n), whether or not the limits are frozen.
  TangentialForce<D> contact_tangential(int index, int a, int b, const Vec<D>& n, double dist,
                                        double fn) const
    requires(Tangential::has_springs);
  // Contacts of the pair loop, gathered for tangential_forces. A contact without a spring
  // goes in with xi0 = u = w = 0 and its result is replaced by no tangential force at all.
  struct ContactBatch {
    int count = 0;
    int a[tangential_batch], b[tangential_batch];
    bool sprung[tangential_batch];
    Vec<D> n[tangential_batch], xi0[tangential_batch], u[tangential_batch];
    Rot<D> w[tangential_batch];
    double dist[tangential_batch], inv_dist[tangential_batch], overlap[tangential_batch],
        fn[tangential_batch], limit[tangential_batch];
    bool open[tangential_batch];  // a spring whose contact opened within the step (frozen limits)
    TangentialForce<D> t[tangential_batch];
  };
  // Appends the contact at list position index to the batch.
  [[gnu::always_inline]] inline void add_to_batch(ContactBatch& batch, int index, int a, int b,
                                                  const Vec<D>& n, double dist, double overlap,
                                                  double fn) const
    requires(Tangential::has_springs);
  // Points every list pair at its committed spring; after each list build.
  void map_springs();
  // Inlined into each caller so that the visitor's running sums stay in registers.
  template <class Visit, class VisitOpen>
  [[gnu::always_inline]] inline void for_candidates(int begin, int end, Visit&& visit,
                                                    VisitOpen&& visit_open);
  template <class Visit>
  [[gnu::always_inline]] inline void for_each_contact(const Eigen::VectorXd& x, Visit&& visit);
  // The same, with visit_open(index, pair, n, distance, overlap) for the candidates that do
  // not touch.
  template <class Visit, class VisitOpen>
  [[gnu::always_inline]] inline void for_each_pair(const Eigen::VectorXd& x, Visit&& visit,
                                                   VisitOpen&& visit_open);

  Box<D> box_;
  std::vector<double> radii_;
  HarmonicNormal normal_;
  double mu_ = 0.0;
  int particles_ = 0;
  double skin_ = default_skin;
  double inner_skin_ = default_inner_skin;
  double travel_ = 0.0;  // bound on any particle's move since the last selection
  // Internally particles are stored in a spatial order fixed at construction, so that the
  // pair loop reads neighbours close in memory; the list holds internal indices.
  // order_[p] is the input index of internal particle p.
  std::vector<int> order_;
  bool internal_order_ = false;  // use_internal_order
  // Input index of internal particle p in the current coordinates: order_[p], or p itself
  // in the internal order.
  int source_of(int p) const { return internal_order_ ? p : order_[static_cast<std::size_t>(p)]; }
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
  // The sums of one block of the force loop (below), added in block order.
  struct BlockTotals {
    double energy = 0.0, virial = 0.0, sum_fn = 0.0;
    int contacts = 0;
  };
  std::vector<BlockTotals> block_totals_;
  // The force loop runs in fixed blocks of whole rows (parallel::blocks_of the candidates),
  // recut per selection: block b owns rows [block_rows_[b], block_rows_[b + 1]) and
  // candidates from block_candidates_[b]. A block adds forces to its own particles; the
  // rest wait as spills, added block after block.
  void cut_blocks();
  struct Spill {
    int particle;
    double force[D];  // zero-initialised by emplace_back; minus the pair's fn n
  };
  std::vector<int> block_rows_, block_candidates_;
  std::vector<std::vector<Spill>> spills_;
  long blocks_selection_ = -1;
  [[no_unique_address]] std::conditional_t<Tangential::has_springs, SpringState<D>, NoSpringState>
      springs_;
};

}  // namespace loosepack
