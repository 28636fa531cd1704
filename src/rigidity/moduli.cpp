#include "loosepack/rigidity/moduli.hpp"

#include "loosepack/core/errors.hpp"
#include "loosepack/rigidity/dof_map.hpp"
#include "loosepack/rigidity/hessian.hpp"
#include "loosepack/rigidity/network.hpp"
#include "loosepack/rigidity/suitesparse.hpp"

namespace loosepack::rigidity {

template <int D>
double ElasticConstants<D>::bulk_of(const Tensor& c) {
  double sum = 0.0;
  for (int i = 0; i < D; ++i)
    for (int k = 0; k < D; ++k) sum += c(i * D + i, k * D + k);
  return sum / (D * D);
}

template <int D>
double ElasticConstants<D>::shear_of(const Tensor& c) {
  double shears = 0.0, dilations = 0.0;
  for (int i = 0; i < D; ++i)
    for (int j = 0; j < D; ++j) {
      shears += c(i * D + j, i * D + j);
      dilations += c(i * D + i, j * D + j);
    }
  return (D * shears - dilations) / (D * (D - 1.0) * (D + 2.0));
}

template <int D>
ElasticConstants<D> elastic_constants(const Packing<D>& packing) {
  if (packing.frictional())
    throw InputError("the elastic constants are computed for frictionless states (mu = 0) only");
  return elastic_constants(frictionless_network(packing), packing.box.volume());
}

template <int D>
ElasticConstants<D> elastic_constants(const ContactNetwork<D>& net, double volume) {
  if (net.frictional)
    throw InputError("the elastic constants are computed for frictionless states (mu = 0) only");
  if (net.contacts.empty())
    throw InputError("the state has no contacts: it has no elastic constants");
  const Coordination coordination = coordination_of(net);
  if (coordination.rattlers == net.particles)
    throw InputError("every particle is a rattler: the state is not jammed and has no elastic constants");

  constexpr int S = D * D;
  using Tensor = typename ElasticConstants<D>::Tensor;
  const DofMap<D> dofs = DofMap<D>::reduced(coordination.rattler, false);
  Eigen::Matrix<double, D, D> virial = Eigen::Matrix<double, D, D>::Zero();
  Tensor affine = Tensor::Zero();
  Eigen::MatrixXd xi = Eigen::MatrixXd::Zero(dofs.size(), S);
  for (const auto& c : net.contacts) {
    const Vec<D>& n = c.normal;
    const double r = c.distance, f = c.normal_force;
    virial -= f * r * n * n.transpose();
    if (coordination.rattler[static_cast<std::size_t>(c.i)] || coordination.rattler[static_cast<std::size_t>(c.j)])
      continue;
    const double stretch = net.kn * r * r + f * r, tension = f * r;
    for (int a = 0; a < D; ++a)
      for (int b = 0; b < D; ++b)
        for (int cc = 0; cc < D; ++cc)
          for (int d = 0; d < D; ++d)
            affine(a * D + b, cc * D + d) +=
                stretch * n[a] * n[b] * n[cc] * n[d] - (a == cc ? tension * n[b] * n[d] : 0.0);
    const int pi = dofs.position(c.i), pj = dofs.position(c.j);
    for (int a = 0; a < D; ++a)
      for (int b = 0; b < D; ++b) {
        Vec<D> g = (net.kn * r + f) * n[a] * n[b] * n;
        g[a] -= f * n[b];
        if (pi >= 0) xi.col(a * D + b).template segment<D>(pi) += g;
        if (pj >= 0) xi.col(a * D + b).template segment<D>(pj) -= g;
      }
  }
  SuiteSparse ss;
  const Factor h = ss.factor(stiffness_matrix(net, dofs), 0.0, Factor::Kind::Cholesky);
  if (!h.ok())
    throw InputError("the backbone's Hessian is not positive definite (floppy or unstable): "
                     "the state is not a jammed minimum and has no elastic constants");
  Eigen::MatrixXd u(xi.rows(), S);
  for (int s = 0; s < S; ++s) h.solve(xi.col(s).data(), u.col(s).data());
  Tensor relaxation = xi.transpose() * u;
  relaxation = 0.5 * (relaxation + relaxation.transpose());  // symmetric but for round-off

  ElasticConstants<D> e;
  e.stress = virial / volume;
  e.pressure = -e.stress.trace() / D;
  // C = M + sigma_il delta_jk - sigma_ij delta_kl.
  Tensor stress_terms = Tensor::Zero();
  for (int i = 0; i < D; ++i)
    for (int j = 0; j < D; ++j)
      for (int k = 0; k < D; ++k)
        for (int l = 0; l < D; ++l)
          stress_terms(i * D + j, k * D + l) =
              (j == k ? e.stress(i, l) : 0.0) - (k == l ? e.stress(i, j) : 0.0);
  e.affine = affine / volume + stress_terms;
  e.relaxed = (affine - relaxation) / volume + stress_terms;
  return e;
}

template struct ElasticConstants<2>;
template struct ElasticConstants<3>;
template ElasticConstants<2> elastic_constants<2>(const Packing<2>&);
template ElasticConstants<3> elastic_constants<3>(const Packing<3>&);
template ElasticConstants<2> elastic_constants<2>(const ContactNetwork<2>&, double);
template ElasticConstants<3> elastic_constants<3>(const ContactNetwork<3>&, double);

}  // namespace loosepack::rigidity
