#pragma once
// What a relaxed packing is measured by: pressure, energy, contacts, rattlers, z, residual,
// and with friction the mobilisation of its contacts.
#include <Eigen/Core>

#include "loosepack/analysis/contact_statistics.hpp"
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
  double sliding_fraction = 0.0;  // n_s: share of contacts with zeta >= 0.95
  double mean_zeta = 0.0;
  int sliding_contacts = 0;       // fully mobilised (zeta = 1) contacts between non-rattlers
  double max_force = 0.0;
  double max_residual = 0.0;  // max force relative to the mean normal force
};

template <int D, class T>
PackingMeasures measure(System<D, T>& system, const Eigen::VectorXd& x, double phi) {
  Eigen::VectorXd force;
  PackingMeasures m;
  m.phi = phi;
  const double energy = system.evaluate(x, force);
  (void)energy;
  m.energy_per_particle = system.totals().energy / system.particles();
  m.pressure = system.totals().pressure;
  m.max_force = system.max_block_norm(force);
  m.max_residual = minimise::relative_residual(m.max_force, system.force_scale());
  std::vector<std::pair<int, int>> pairs;
  std::vector<double> zeta;
  for (const auto& c : system.contacts(x)) {
    pairs.emplace_back(c.i, c.j);
    if (system.mu() > 0.0)
      zeta.push_back(mobilisation(c.tangential_force.norm(), c.normal_force, system.mu()));
  }
  m.contacts = static_cast<int>(pairs.size());
  const auto mobilisation_summary = summarise_mobilisation(zeta);
  m.sliding_fraction = mobilisation_summary.sliding_fraction;
  m.mean_zeta = mobilisation_summary.mean_zeta;
  const bool frictional = T::has_springs && system.mu() > 0.0;
  const auto coordination =
      find_rattlers(system.particles(), pairs, rattler_min_contacts(D, frictional));
  for (std::size_t k = 0; k < zeta.size(); ++k)
    if (fully_mobilised(zeta[k]) && !coordination.rattler[static_cast<std::size_t>(pairs[k].first)] &&
        !coordination.rattler[static_cast<std::size_t>(pairs[k].second)])
      ++m.sliding_contacts;
  m.rattlers = coordination.rattlers;
  m.backbone_contacts = coordination.backbone_contacts;
  m.z = coordination.z;
  return m;
}

}  // namespace loosepack
