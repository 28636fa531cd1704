#pragma once
// One entry point for the three minimisers, chosen at run time.
#include <stdexcept>

#include <Eigen/Core>

#include "loosepack/minimise/cg.hpp"
#include "loosepack/minimise/fire.hpp"
#include "loosepack/minimise/lbfgs_nlopt.hpp"
#include "loosepack/minimise/options.hpp"

namespace loosepack::minimise {

template <Problem P>
Summary minimise(Method method, P& problem, Eigen::VectorXd& x, const Options& o,
                 const Callback& cb = {}) {
  switch (method) {
    case Method::Fire: return fire(problem, x, o, cb);
    case Method::Cg: return cg(problem, x, o, cb);
    case Method::Lbfgs: return lbfgs(problem, x, o, cb);
  }
  throw std::invalid_argument("minimise: unknown method");
}

}  // namespace loosepack::minimise
