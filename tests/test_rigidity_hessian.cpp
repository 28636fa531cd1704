// The assembled stiffness matrix against the finite-difference Jacobian of the forces.
#include <catch2/catch.hpp>

#include "loosepack/energy/system.hpp"
#include "loosepack/rigidity/hessian.hpp"
#include "test_helpers.hpp"

using namespace loosepack;
using namespace loosepack::rigidity;

namespace {

// -dF/dx by central differences of System::evaluate, dense.
template <int D>
Eigen::MatrixXd fd_stiffness(const Packing<D>& p, double h) {
  System<D> system(p);
  const Eigen::VectorXd x0 = System<D>::coordinates_of(p);
  const Eigen::Index n = x0.size();
  Eigen::MatrixXd j(n, n);
  Eigen::VectorXd fp, fm;
  for (Eigen::Index k = 0; k < n; ++k) {
    Eigen::VectorXd x = x0;
    x[k] += h;
    system.evaluate(x, fp);
    x[k] = x0[k] - h;
    system.evaluate(x, fm);
    j.col(k) = -(fp - fm) / (2.0 * h);
  }
  return j;
}

}  // namespace

TEMPLATE_TEST_CASE_SIG("frictionless stiffness matrix is the Jacobian of the forces",
                       "[rigidity]", ((int D), D), 2, 3) {
  // Dense enough that every particle has several contacts with overlaps of order 0.1.
  const Packing<D> p = test::random_scene<D>(48, D == 2 ? 1.0 : 0.8, 11);
  const ContactNetwork<D> net = frictionless_network(p);
  REQUIRE(net.contacts.size() > static_cast<std::size_t>(p.size()));
  const Eigen::MatrixXd h = Eigen::MatrixXd(stiffness_matrix(net, DofMap<D>::full(p.size(), false)));
  const Eigen::MatrixXd fd = fd_stiffness(p, 1e-6);
  // Central differences with h = 1e-6 are exact to ~1e-9 here (no contact opens or closes
  // within h); the prestress term alone is of order f_n / r ~ 0.1.
  CHECK((h - fd).cwiseAbs().maxCoeff() < 1e-7 * h.cwiseAbs().maxCoeff());
  CHECK((h - h.transpose()).cwiseAbs().maxCoeff() == 0.0);
  // Dropping the prestress term is caught: it is far above the difference error.
  ContactNetwork<D> no_prestress = net;
  for (auto& c : no_prestress.contacts) c.normal_force = 0.0;
  const Eigen::MatrixXd h0 =
      Eigen::MatrixXd(stiffness_matrix(no_prestress, DofMap<D>::full(p.size(), false)));
  CHECK((h0 - fd).cwiseAbs().maxCoeff() > 1e-3 * h.cwiseAbs().maxCoeff());
}
