#include "loosepack/analysis/rattlers.hpp"

namespace loosepack {

int rattler_min_contacts(int dim, bool frictional) { return frictional ? 2 : dim + 1; }

const char* rattler_rule_description(int dim, bool frictional) {
  if (frictional) return "iterative: fewer than 2 contacts with non-rattlers (frictional)";
  return dim == 2 ? "iterative: fewer than 3 contacts with non-rattlers (frictionless, D+1)"
                  : "iterative: fewer than 4 contacts with non-rattlers (frictionless, D+1)";
}

Coordination find_rattlers(int particles, const std::vector<std::pair<int, int>>& contacts,
                           int min_contacts) {
  const auto n = static_cast<std::size_t>(particles);
  std::vector<int> degree(n, 0);
  std::vector<std::vector<int>> partners(n);
  for (auto [i, j] : contacts) {
    ++degree[static_cast<std::size_t>(i)];
    ++degree[static_cast<std::size_t>(j)];
    partners[static_cast<std::size_t>(i)].push_back(j);
    partners[static_cast<std::size_t>(j)].push_back(i);
  }
  Coordination c;
  c.rattler.assign(n, false);
  std::vector<int> pending;
  for (std::size_t i = 0; i < n; ++i)
    if (degree[i] < min_contacts) {
      c.rattler[i] = true;
      pending.push_back(static_cast<int>(i));
    }
  // Each removal lowers its partners' degrees; those that drop below the rule follow.
  while (!pending.empty()) {
    const auto i = static_cast<std::size_t>(pending.back());
    pending.pop_back();
    for (int j : partners[i]) {
      const auto sj = static_cast<std::size_t>(j);
      if (c.rattler[sj]) continue;
      if (--degree[sj] < min_contacts) {
        c.rattler[sj] = true;
        pending.push_back(j);
      }
    }
  }
  for (bool r : c.rattler) c.rattlers += r ? 1 : 0;
  for (auto [i, j] : contacts)
    if (!c.rattler[static_cast<std::size_t>(i)] && !c.rattler[static_cast<std::size_t>(j)])
      ++c.backbone_contacts;
  const int backbone = particles - c.rattlers;
  c.z = backbone > 0 ? 2.0 * c.backbone_contacts / backbone : 0.0;
  return c;
}

}  // namespace loosepack
