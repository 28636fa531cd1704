#include "loosepack/rigidity/network.hpp"

#include <fmt/format.h>

#include "loosepack/core/errors.hpp"
#include "loosepack/energy/system.hpp"

namespace loosepack::rigidity {

template <int D>
ContactNetwork<D> frictionless_network(const Packing<D>& packing) {
  ContactNetwork<D> net;
  net.particles = packing.size();
  net.kn = packing.kn;
  net.kt = packing.kt;
  System<D> system(packing);
  for (const auto& c : system.contacts(System<D>::coordinates_of(packing))) {
    NetworkContact<D> nc;
    nc.i = c.i;
    nc.j = c.j;
    nc.normal = c.normal;
    nc.distance = c.distance;
    nc.normal_force = c.normal_force;
    net.contacts.push_back(nc);
  }
  return net;
}

template <int D>
ContactNetwork<D> frictional_network(const Packing<D>& packing) {
  throw InputError(fmt::format("mu = {}: the rigidity of frictional states is not available in "
                               "this version", packing.mu));
}

template <int D>
ContactNetwork<D> contact_network(const Packing<D>& packing) {
  return packing.frictional() ? frictional_network(packing) : frictionless_network(packing);
}

template ContactNetwork<2> frictionless_network(const Packing<2>&);
template ContactNetwork<3> frictionless_network(const Packing<3>&);
template ContactNetwork<2> frictional_network(const Packing<2>&);
template ContactNetwork<3> frictional_network(const Packing<3>&);
template ContactNetwork<2> contact_network(const Packing<2>&);
template ContactNetwork<3> contact_network(const Packing<3>&);

}  // namespace loosepack::rigidity
