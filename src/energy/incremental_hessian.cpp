#include "loosepack/energy/incremental_hessian.hpp"

#include <vector>

#include <unsupported/Eigen/AutoDiff>

#include "loosepack/contact/incremental_potential.hpp"

namespace loosepack {

template <int D>
rigidity::SparseMatrix incremental_hessian(System<D, SpringTangential>& system,
                                           const Eigen::VectorXd& x) {
  constexpr int R = rotation_dofs<D>;
  constexpr int K = D + R;  // the contact's coordinates (s, w)
  using Derivatives = Eigen::Matrix<double, K, 1>;
  using AD = Eigen::AutoDiffScalar<Derivatives>;
  const int n = system.particles();
  const auto contacts = system.step_contacts(x);
  std::vector<rigidity::Triplet> triplets;
  triplets.reserve(contacts.size() * 4 * K * K);
  StepContactParameters<D> c;
  c.kn = system.kn();
  c.kt = system.kt();
  for (const auto& contact : contacts) {
    c.spring0 = contact.spring0;
    c.sprung = contact.sprung;
    c.reach = contact.reach;
    c.limit = contact.limit;
    Eigen::Matrix<AD, D, 1> r, u;
    Eigen::Matrix<AD, R, 1> w;
    for (int k = 0; k < D; ++k) {
      r[k] = AD(contact.separation[k], K, k);
      u[k] = AD(contact.displacement[k], K, k);
    }
    for (int k = 0; k < R; ++k) w[k] = AD(contact.rotation[k], K, D + k);
    Eigen::Matrix<AD, D, 1> g_s;
    Eigen::Matrix<AD, R, 1> g_w;
    AD energy;
    step_contact_gradient<D, AD>(r, u, w, c, g_s, g_w, energy);
    // Local Hessian in (s, w), symmetrised against the round-off of the derivatives.
    Eigen::Matrix<double, K, K> local;
    for (int k = 0; k < D; ++k) local.row(k) = g_s[k].derivatives().transpose();
    for (int k = 0; k < R; ++k) local.row(D + k) = g_w[k].derivatives().transpose();
    local = 0.5 * (local + local.transpose()).eval();
    // s = x_i - x_j, w = q_i + q_j: the global coordinates and their signs in s or w.
    Eigen::Index index[2 * K];
    double sign[2 * K];
    int local_of[2 * K];
    for (int k = 0; k < D; ++k) {
      index[k] = D * contact.i + k, sign[k] = 1.0, local_of[k] = k;
      index[D + k] = D * contact.j + k, sign[D + k] = -1.0, local_of[D + k] = k;
    }
    for (int k = 0; k < R; ++k) {
      const Eigen::Index rot = static_cast<Eigen::Index>(D) * n;
      index[2 * D + k] = rot + R * contact.i + k, sign[2 * D + k] = 1.0, local_of[2 * D + k] = D + k;
      index[2 * D + R + k] = rot + R * contact.j + k, sign[2 * D + R + k] = 1.0,
                       local_of[2 * D + R + k] = D + k;
    }
    for (int a = 0; a < 2 * K; ++a)
      for (int b = 0; b < 2 * K; ++b) {
        const double v = sign[a] * sign[b] * local(local_of[a], local_of[b]);
        if (v != 0.0) triplets.emplace_back(index[a], index[b], v);
      }
  }
  rigidity::SparseMatrix h(system.size(), system.size());
  h.setFromTriplets(triplets.begin(), triplets.end());
  return h;
}

template rigidity::SparseMatrix incremental_hessian<2>(System<2, SpringTangential>&, const Eigen::VectorXd&);
template rigidity::SparseMatrix incremental_hessian<3>(System<3, SpringTangential>&, const Eigen::VectorXd&);

}  // namespace loosepack
