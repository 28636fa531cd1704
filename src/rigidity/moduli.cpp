#include "loosepack/rigidity/moduli.hpp"

#include <Eigen/Core>

#include "loosepack/core/errors.hpp"
#include "loosepack/rigidity/dof_map.hpp"
#include "loosepack/rigidity/hessian.hpp"
#include "loosepack/rigidity/network.hpp"
#include "loosepack/rigidity/suitesparse.hpp"

namespace loosepack::rigidity {

template <int D>
BulkModulus bulk_modulus(const Packing<D>& packing) {
  if (packing.frictional())
    throw InputError("the bulk modulus is computed for frictionless states (mu = 0) only");
  return bulk_modulus(frictionless_network(packing), packing.box.volume());
}

template <int D>
BulkModulus bulk_modulus(const ContactNetwork<D>& net, double volume) {
  if (net.frictional)
    throw InputError("the bulk modulus is computed for frictionless states (mu = 0) only");
  if (net.contacts.empty())
    throw InputError("the state has no contacts: it has no bulk modulus");
  const Coordination coordination = coordination_of(net);
  if (coordination.rattlers == net.particles)
    throw InputError("every particle is a rattler: the state is not jammed and has no bulk modulus");

  const DofMap<D> dofs = DofMap<D>::reduced(coordination.rattler, false);
  double virial = 0.0, affine = 0.0;
  Eigen::VectorXd xi = Eigen::VectorXd::Zero(dofs.size());
  for (const auto& c : net.contacts) {
    virial += c.normal_force * c.distance;
    if (coordination.rattler[static_cast<std::size_t>(c.i)] || coordination.rattler[static_cast<std::size_t>(c.j)])
      continue;
    affine += net.kn * c.distance * c.distance;
    const Vec<D> g = net.kn * c.distance * c.normal;
    if (dofs.position(c.i) >= 0) xi.template segment<D>(dofs.position(c.i)) += g;
    if (dofs.position(c.j) >= 0) xi.template segment<D>(dofs.position(c.j)) -= g;
  }
  SuiteSparse ss;
  const Factor h = ss.factor(stiffness_matrix(net, dofs), 0.0, Factor::Kind::Cholesky);
  if (!h.ok())
    throw InputError("the backbone's Hessian is not positive definite (floppy or unstable): "
                     "the state is not a jammed minimum and has no bulk modulus");
  Eigen::VectorXd u(xi.size());
  h.solve(xi.data(), u.data());
  BulkModulus b;
  b.pressure = virial / (D * volume);
  const double isotropic = (D - 1.0) / D * b.pressure;
  b.affine = affine / (D * D * volume) + isotropic;
  b.bulk = (affine - xi.dot(u)) / (D * D * volume) + isotropic;
  return b;
}

template BulkModulus bulk_modulus<2>(const Packing<2>&);
template BulkModulus bulk_modulus<3>(const Packing<3>&);
template BulkModulus bulk_modulus<2>(const ContactNetwork<2>&, double);
template BulkModulus bulk_modulus<3>(const ContactNetwork<3>&, double);

}  // namespace loosepack::rigidity
