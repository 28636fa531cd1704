#pragma once
// One entry point for the minimisers, chosen at run time.
#include <stdexcept>
#include <type_traits>

#include <Eigen/Core>

#include "loosepack/core/errors.hpp"
#include "loosepack/minimise/cg.hpp"
#include "loosepack/minimise/damped.hpp"
#include "loosepack/minimise/fire.hpp"
#include "loosepack/minimise/lbfgs.hpp"
#include "loosepack/minimise/lbfgs_nlopt.hpp"
#include "loosepack/minimise/newton.hpp"
#include "loosepack/minimise/options.hpp"

namespace loosepack::minimise {

namespace detail {
template <class P>
struct FrictionlessSystem : std::false_type {};
template <int D>
struct FrictionlessSystem<System<D, NoTangential>> : std::true_type {
  static constexpr int dim = D;
};
template <class P>
struct FrictionalSystem : std::false_type {};
template <int D>
struct FrictionalSystem<System<D, SpringTangential>> : std::true_type {
  static constexpr int dim = D;
};

template <Problem P>
Summary run(Method method, P& problem, Eigen::VectorXd& x, const Options& o, const Callback& cb);

// Runs a system's minimisation in its internal order (System::prefers_internal_order),
// x permuted in and back out, even if the minimiser throws.
template <class S>
Summary in_internal_order(Method method, S& system, Eigen::VectorXd& x, const Options& o,
                          const Callback& cb) {
  Eigen::VectorXd y = system.to_internal_order(x);
  struct Restore {
    S& system;
    ~Restore() { system.use_internal_order(false); }
  } restore{system};
  system.use_internal_order(true);
  const Summary s = run(method, system, y, o, cb);
  x = system.to_input_order(y);
  return s;
}
}  // namespace detail

// One minimisation of problem from x. Newton needs a packing's Hessian: on any other
// problem it throws InputError. A frictional system is minimised as it stands (its slip
// limits frozen or not); minimise/frictional.hpp relaxes a frictional packing.
template <Problem P>
Summary minimise(Method method, P& problem, Eigen::VectorXd& x, const Options& o,
                 const Callback& cb = {}) {
  if constexpr (detail::FrictionlessSystem<P>::value || detail::FrictionalSystem<P>::value)
    if (method != Method::Newton && !problem.in_internal_order() && problem.prefers_internal_order())
      return detail::in_internal_order(method, problem, x, o, cb);
  return detail::run(method, problem, x, o, cb);
}

template <Problem P>
Summary detail::run(Method method, P& problem, Eigen::VectorXd& x, const Options& o,
                    const Callback& cb) {
  switch (method) {
    case Method::Fire: return fire(problem, x, o, cb);
    case Method::Cg: return cg(problem, x, o, cb);
    case Method::Lbfgs: return lbfgs(problem, x, o, cb);
    case Method::LbfgsLean: return lbfgs_lean(problem, x, o, cb);
    case Method::Damped: return damped(problem, x, o, cb);
    case Method::Fire2006: {
      Summary s = fire(problem, x, fire_2006(o), cb);
      s.method = Method::Fire2006;
      return s;
    }
    case Method::Newton:
      if constexpr (detail::FrictionlessSystem<P>::value)
        return newton<detail::FrictionlessSystem<P>::dim>(problem, x, o, cb);
      else if constexpr (detail::FrictionalSystem<P>::value)
        return newton<detail::FrictionalSystem<P>::dim>(problem, x, o, cb);
      else
        throw InputError("the newton minimiser needs a packing (a Hessian)");
  }
  throw std::invalid_argument("minimise: unknown method");
}

}  // namespace loosepack::minimise
