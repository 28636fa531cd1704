#pragma once
// Rattlers and coordination (DESIGN.md section 3).
#include <utility>
#include <vector>

namespace loosepack {

// The rattler rule: a particle with fewer than this many contacts with non-rattlers is a
// rattler. Frictionless: D + 1 (a particle needs D + 1 unilateral contacts to be held);
// frictional: 2 (tangential forces can balance a particle held by two contacts).
int rattler_min_contacts(int dim, bool frictional);
const char* rattler_rule_description(int dim, bool frictional);

struct Coordination {
  std::vector<bool> rattler;  // per particle
  int rattlers = 0;
  int backbone_contacts = 0;  // contacts between non-rattlers, N_c'
  double z = 0.0;             // 2 N_c' / (N - N_r); 0 when every particle rattles
};

// Removes rattlers iteratively (removing one can make its neighbours rattlers) and counts
// the coordination of what remains. contacts are (i, j) pairs, each listed once.
Coordination find_rattlers(int particles, const std::vector<std::pair<int, int>>& contacts,
                           int min_contacts);

}  // namespace loosepack
