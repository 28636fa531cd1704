#pragma once
// The contact network the rigidity analysis works on: every contact of a state at its
// reference configuration (the positions of the packing, zero rotation), with what the
// stiffness needs. Frictional contacts carry the committed spring and the sliding flag.
#include <vector>

#include "loosepack/analysis/rattlers.hpp"
#include "loosepack/core/packing.hpp"

namespace loosepack::rigidity {

template <int D>
struct NetworkContact {
  int i = 0;  // i < j
  int j = 0;
  Vec<D> normal = Vec<D>::UnitX();  // from j to i
  double distance = 0.0;
  double normal_force = 0.0;                      // k_n delta
  Vec<D> spring = Vec<D>::Zero();                 // committed xi_0 (frictional only)
  Vec<D> tangential_force = Vec<D>::Zero();       // on i
  bool sliding = false;                           // on the Coulomb cone (see is_mobilised)
};

template <int D>
struct ContactNetwork {
  int particles = 0;
  double kn = 1.0;
  double kt = 1.0;
  double mu = 0.0;
  bool frictional = false;
  std::vector<NetworkContact<D>> contacts;  // ordered by (i, j)
};

// A contact counts as fully mobilised when |f_t| >= (1 - mobilised_slack) mu f_n: a
// committed sliding spring sits on the cone only to rounding.
inline constexpr double mobilised_slack = 1e-9;
inline bool is_mobilised(double ft_norm, double mu, double fn) {
  return mu > 0.0 && ft_norm >= (1.0 - mobilised_slack) * mu * fn;
}

// Contacts of a frictionless state found from its positions (System<D>).
template <int D>
ContactNetwork<D> frictionless_network(const Packing<D>& packing);

// Contacts of a frictional state (System<D, SpringTangential>): springs, tangential forces
// and sliding flags at zero displacement from the packing's positions.
template <int D>
ContactNetwork<D> frictional_network(const Packing<D>& packing);

// The rattlers of the network (analysis/rattlers.hpp, the rule of its friction) and the
// coordination of what remains.
template <int D>
Coordination coordination_of(const ContactNetwork<D>& net);

// frictional_network for mu > 0, frictionless_network otherwise.
template <int D>
ContactNetwork<D> contact_network(const Packing<D>& packing);

}  // namespace loosepack::rigidity
