#pragma once
// What a relaxed packing is measured by: pressure, energy, contacts, rattlers, z, residual.
#include <Eigen/Core>

#include "loosepack/analysis/rattlers.hpp"
#include "loosepack/energy/system.hpp"
#include "loosepack/minimise/options.hpp"

namespace loosepack {

struct PackingMeasures {
  double phi = 0.0;
  double pressure = 0.0;
  double energy_per_particle = 0.0;
  double z = 0.0;
  int contacts = 0;           // all contacts, rattlers included
  int backbone_contacts = 0;  // contacts between non-rattlers
  int rattlers = 0;
  double sliding_fraction = 0.0;
  double max_force = 0.0;
  double max_residual = 0.0;  // max force relative to the mean normal force
};

template <int D, class T>
PackingMeasures measure(System<D, T>& system, const Eigen::VectorXd& x, double phi) {
  Eigen::VectorXd force;
  PackingMeasures m;
  m.phi = phi;
  const double energy = system.evaluate(x, force);
  m.energy_per_particle = energy / system.particles();
  m.pressure = system.totals().pressure;
  m.max_force = system.max_block_norm(force);
  m.max_residual = minimise::relative_residual(m.max_force, system.force_scale());
  std::vector<std::pair<int, int>> pairs;
  for (const auto& c : system.contacts(x)) pairs.emplace_back(c.i, c.j);
  m.contacts = static_cast<int>(pairs.size());
  const auto coordination =
      find_rattlers(system.particles(), pairs, rattler_min_contacts(D, T::has_springs));
  m.rattlers = coordination.rattlers;
  m.backbone_contacts = coordination.backbone_contacts;
  m.z = coordination.z;
  return m;
}

}  // namespace loosepack
