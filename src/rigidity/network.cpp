#include "loosepack/rigidity/network.hpp"

#include <map>
#include <utility>
#include <vector>

#include "loosepack/energy/system.hpp"

namespace loosepack::rigidity {

namespace {

template <int D>
NetworkContact<D> network_contact(const Contact<D>& c) {
  NetworkContact<D> nc;
  nc.i = c.i;
  nc.j = c.j;
  nc.normal = c.normal;
  nc.distance = c.distance;
  nc.normal_force = c.normal_force;
  return nc;
}

}  // namespace

template <int D>
ContactNetwork<D> frictionless_network(const Packing<D>& packing) {
  ContactNetwork<D> net;
  net.particles = packing.size();
  net.kn = packing.kn;
  net.kt = packing.kt;
  System<D> system(packing);
  for (const auto& c : system.contacts(System<D>::coordinates_of(packing)))
    net.contacts.push_back(network_contact(c));
  return net;
}

template <int D>
ContactNetwork<D> frictional_network(const Packing<D>& packing) {
  ContactNetwork<D> net;
  net.particles = packing.size();
  net.kn = packing.kn;
  net.kt = packing.kt;
  net.mu = packing.mu;
  net.frictional = true;
  // The packing's positions are the reference of the step: zero displacement and rotation.
  System<D, SpringTangential> system(packing);
  std::map<std::pair<int, int>, Vec<D>> committed;
  for (const auto& s : packing.springs) committed[{s.i, s.j}] = s.spring;
  for (const auto& c : system.contacts(System<D, SpringTangential>::coordinates_of(packing))) {
    NetworkContact<D> nc = network_contact(c);
    nc.tangential_force = c.tangential_force;
    if (const auto it = committed.find({c.i, c.j}); it != committed.end()) nc.spring = it->second;
    // A committed sliding spring is on the cone only to rounding, on either side of it.
    nc.sliding = c.sliding || is_mobilised(c.tangential_force.norm(), packing.mu, c.normal_force);
    net.contacts.push_back(nc);
  }
  return net;
}

template <int D>
ContactNetwork<D> contact_network(const Packing<D>& packing) {
  return packing.frictional() ? frictional_network(packing) : frictionless_network(packing);
}

template <int D>
Coordination coordination_of(const ContactNetwork<D>& net) {
  std::vector<std::pair<int, int>> pairs;
  pairs.reserve(net.contacts.size());
  for (const auto& c : net.contacts) pairs.emplace_back(c.i, c.j);
  return find_rattlers(net.particles, pairs, rattler_min_contacts(D, net.frictional));
}

template ContactNetwork<2> frictionless_network(const Packing<2>&);
template ContactNetwork<3> frictionless_network(const Packing<3>&);
template ContactNetwork<2> frictional_network(const Packing<2>&);
template ContactNetwork<3> frictional_network(const Packing<3>&);
template ContactNetwork<2> contact_network(const Packing<2>&);
template ContactNetwork<3> contact_network(const Packing<3>&);

template Coordination coordination_of(const ContactNetwork<2>&);
template Coordination coordination_of(const ContactNetwork<3>&);

}  // namespace loosepack::rigidity
