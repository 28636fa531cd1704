// One shared check runs every minimiser over the same small problems.
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include <Eigen/Dense>

#include "loosepack/core/errors.hpp"
#include "loosepack/minimise/minimise.hpp"

namespace lm = loosepack::minimise;

namespace {

double max_block(const Eigen::VectorXd& v, Eigen::Index block) {
  double m = 0.0;
  for (Eigen::Index i = 0; i < v.size(); i += block) m = std::max(m, v.segment(i, block).norm());
  return m;
}

// E = (x - x*)^T A (x - x*) / 2 with A = Q^T diag(k) Q, k log-spaced over [1, 100] and Q a
// fixed random rotation: condition number 100, coordinates coupled. Blocks of 2.
struct Quadratic {
  static constexpr double k_min = 1.0, k_max = 100.0;  // stiffness range, for damped dynamics
  Eigen::MatrixXd a;
  Eigen::VectorXd x_star;
  long evals = 0;

  explicit Quadratic(int n = 20) {
    std::mt19937 rng(12345);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Eigen::MatrixXd m(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) m(i, j) = u(rng);
    const Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(m).householderQ();
    Eigen::VectorXd k(n);
    for (int i = 0; i < n; ++i) k[i] = std::pow(100.0, double(i) / (n - 1));
    a = q.transpose() * k.asDiagonal() * q;
    x_star.resize(n);
    for (int i = 0; i < n; ++i) x_star[i] = 0.1 * i - 0.7;
  }
  Eigen::VectorXd start() const {
    Eigen::VectorXd x = x_star;
    for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += (i % 3 == 0 ? 0.5 : -0.3);
    return x;
  }
  Eigen::Index size() const { return x_star.size(); }
  double evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& f) {
    ++evals;
    const Eigen::VectorXd d = x - x_star;
    f.noalias() = -a * d;
    return -0.5 * d.dot(f);
  }
  double max_block_norm(const Eigen::VectorXd& v) const { return max_block(v, 2); }
  double force_scale() const { return 1.0; }
};

// The quadratic with energy and forces scaled by 1e-6 and a force scale to match: the
// converged forces (1e-15) lie far below NLopt's fixed gradient tolerance of 1e-8.
struct TinyQuadratic : Quadratic {
  static constexpr double k_min = 1e-6, k_max = 1e-4;
  double evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& f) {
    const double e = Quadratic::evaluate(x, f);
    f *= 1e-6;
    return 1e-6 * e;
  }
  double force_scale() const { return 1e-6; }
};

// 2D Rosenbrock, minimum at (1, 1). Blocks of 1.
struct Rosenbrock {
  static constexpr double k_min = 0.4, k_max = 1002.0;  // Hessian at the minimum
  long evals = 0;

  Eigen::VectorXd start() const { return Eigen::Vector2d(-1.2, 1.0); }
  Eigen::VectorXd minimum() const { return Eigen::Vector2d(1.0, 1.0); }
  Eigen::Index size() const { return 2; }
  double evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& f) {
    ++evals;
    const double u = 1.0 - x[0], w = x[1] - x[0] * x[0];
    f[0] = 2.0 * u + 400.0 * x[0] * w;
    f[1] = -200.0 * w;
    return u * u + 100.0 * w * w;
  }
  double max_block_norm(const Eigen::VectorXd& v) const { return v.cwiseAbs().maxCoeff(); }
  double force_scale() const { return 1.0; }
};

// A quadratic whose energy and force turn to NaN after a number of evaluations.
struct Poisoned : Quadratic {
  long healthy = 10;
  double evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& f) {
    const double e = Quadratic::evaluate(x, f);
    if (evals <= healthy) return e;
    f.setConstant(std::numeric_limits<double>::quiet_NaN());
    return std::numeric_limits<double>::quiet_NaN();
  }
};

// A force that points uphill: no step along it lowers E = |x|^2 / 2.
struct Uphill {
  long evals = 0;
  Eigen::Index size() const { return 4; }
  double evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& f) {
    ++evals;
    f = x;
    return 0.5 * x.squaredNorm();
  }
  double max_block_norm(const Eigen::VectorXd& v) const { return max_block(v, 2); }
  double force_scale() const { return 1.0; }
};

// A problem whose evaluation throws partway through.
struct Throwing : Rosenbrock {
  double evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& f) {
    if (evals >= 4) throw std::runtime_error("evaluation failed");
    return Rosenbrock::evaluate(x, f);
  }
};

static_assert(lm::Problem<Quadratic> && lm::Problem<TinyQuadratic> && lm::Problem<Rosenbrock> && lm::Problem<Poisoned> &&
              lm::Problem<Uphill> && lm::Problem<Throwing>);

const lm::Method all_methods[] = {lm::Method::Fire, lm::Method::Cg, lm::Method::Lbfgs, lm::Method::LbfgsLean,
                                  lm::Method::Damped};

// Damped dynamics has a fixed time step and damping, set for packings with k_n = 1; on a toy
// problem they follow its stiffness: dt below the stability limit 2 / sqrt(k_max), and
// critical damping of the softest direction.
template <class Prob>
lm::Options options_for(lm::Method m, lm::Options o = {}) {
  if (m == lm::Method::Damped) {
    o.damped_dt = 1.0 / std::sqrt(Prob::k_max);
    o.damped_gamma = 2.0 * std::sqrt(Prob::k_min);
  }
  return o;
}

std::string name(lm::Method m) { return std::string(lm::to_string(m)); }

// Runs m from x0 and checks it converges to x_star with a summary that describes x.
template <class Prob>
void check_converges(lm::Method m, Prob& p, Eigen::VectorXd x, const Eigen::VectorXd& x_star,
                     const lm::Options& o, double x_tol) {
  p.evals = 0;
  const lm::Summary s = lm::minimise(m, p, x, o);
  INFO(s.brief_report());
  CHECK(s.method == m);
  REQUIRE(s.termination == lm::Termination::Converged);
  CHECK(s.converged());
  CHECK((x - x_star).lpNorm<Eigen::Infinity>() < x_tol);
  CHECK(s.force_evals == p.evals);
  CHECK(s.force_evals <= o.max_force_evals);
  CHECK(s.iterations >= 1);
  CHECK(s.iterations <= s.force_evals);
  CHECK(s.wall_seconds >= 0.0);

  Eigen::VectorXd f(x.size());
  const double e = p.evaluate(x, f);
  CHECK(s.energy == Approx(e).epsilon(1e-12));
  CHECK(s.max_force == Approx(p.max_block_norm(f)).epsilon(1e-12));
  CHECK(s.max_residual == Approx(lm::relative_residual(s.max_force, p.force_scale())));
  CHECK(lm::force_converged(s.max_force, p.force_scale(), o));
}

}  // namespace

TEST_CASE("every minimiser converges on an anisotropic quadratic", "[minimise]") {
  const lm::Method m = GENERATE(from_range(std::begin(all_methods), std::end(all_methods)));
  INFO(name(m));
  Quadratic p;
  const lm::Options o = options_for<Quadratic>(m);
  // |F| <= tol with the smallest stiffness 1 bounds |x - x*| by about tol.
  check_converges(m, p, p.start(), p.x_star, o, 1e-7);
}

TEST_CASE("every minimiser converges when forces are tiny in absolute terms", "[minimise]") {
  const lm::Method m = GENERATE(from_range(std::begin(all_methods), std::end(all_methods)));
  INFO(name(m));
  TinyQuadratic p;
  check_converges(m, p, p.start(), p.x_star, options_for<TinyQuadratic>(m), 1e-7);
}

TEST_CASE("every minimiser converges on the Rosenbrock function", "[minimise]") {
  const lm::Method m = GENERATE(from_range(std::begin(all_methods), std::end(all_methods)));
  INFO(name(m));
  Rosenbrock p;
  const lm::Options o = options_for<Rosenbrock>(m);
  check_converges(m, p, p.start(), p.minimum(), o, 1e-6);
}

TEST_CASE("an already converged state costs one evaluation", "[minimise]") {
  const lm::Method m = GENERATE(from_range(std::begin(all_methods), std::end(all_methods)));
  INFO(name(m));
  Quadratic p;
  Eigen::VectorXd x = p.x_star;
  const lm::Summary s = lm::minimise(m, p, x, options_for<Quadratic>(m));
  CHECK(s.termination == lm::Termination::Converged);
  CHECK(s.force_evals == 1);
  CHECK(p.evals == 1);
  CHECK(s.iterations == 0);
  CHECK(x == p.x_star);
}

TEST_CASE("a small budget ends the run as exhausted, not converged", "[minimise]") {
  const lm::Method m = GENERATE(from_range(std::begin(all_methods), std::end(all_methods)));
  INFO(name(m));
  Rosenbrock p;
  Eigen::VectorXd x = p.start();
  lm::Options o = options_for<Rosenbrock>(m);
  o.max_force_evals = 5;
  const lm::Summary s = lm::minimise(m, p, x, o);
  INFO(s.brief_report());
  CHECK(s.termination == lm::Termination::BudgetExhausted);
  CHECK_FALSE(s.converged());
  CHECK(s.force_evals <= 5);
  CHECK(s.force_evals == p.evals);
  CHECK(x.allFinite());
}

TEST_CASE("a callback returning false stops the run", "[minimise]") {
  const lm::Method m = GENERATE(from_range(std::begin(all_methods), std::end(all_methods)));
  INFO(name(m));
  Rosenbrock p;
  Eigen::VectorXd x = p.start();
  std::vector<lm::Progress> seen;
  const lm::Callback cb = [&](const lm::Progress& pr) {
    seen.push_back(pr);
    return seen.size() < 3;
  };
  const lm::Summary s = lm::minimise(m, p, x, options_for<Rosenbrock>(m), cb);
  CHECK(s.termination == lm::Termination::StoppedByCallback);
  REQUIRE(seen.size() == 3);
  CHECK(s.iterations == 3);
  for (std::size_t i = 0; i < seen.size(); ++i) {
    CHECK(seen[i].iteration == long(i) + 1);
    CHECK(seen[i].force_evals <= s.force_evals);
    CHECK(std::isfinite(seen[i].energy));
  }
  CHECK(seen.back().force_evals == s.force_evals);
  CHECK(seen.back().energy == s.energy);
}

TEST_CASE("non-finite energy or force is reported as divergence", "[minimise]") {
  const lm::Method m = GENERATE(from_range(std::begin(all_methods), std::end(all_methods)));
  INFO(name(m));
  Poisoned p;
  Eigen::VectorXd x = p.start();
  const lm::Summary s = lm::minimise(m, p, x, options_for<Poisoned>(m));
  INFO(s.brief_report());
  CHECK(s.termination == lm::Termination::Diverged);
  CHECK(x.allFinite());
  CHECK(std::isfinite(s.energy));
  CHECK(s.force_evals == p.evals);
}

TEST_CASE("CG and lbfgs-lean never raise the energy across a line search", "[minimise]") {
  const lm::Method method = GENERATE(lm::Method::Cg, lm::Method::LbfgsLean);
  INFO(name(method));
  const auto run = [method](auto& p, Eigen::VectorXd x) {
    Eigen::VectorXd f(x.size());
    std::vector<double> energies{p.evaluate(x, f)};
    p.evals = 0;
    const lm::Callback cb = [&](const lm::Progress& pr) {
      energies.push_back(pr.energy);
      return true;
    };
    const lm::Summary s = lm::minimise(method, p, x, lm::Options{}, cb);
    INFO(s.brief_report());
    CHECK(s.converged());
    REQUIRE(energies.size() >= 2);
    for (std::size_t i = 1; i < energies.size(); ++i) {
      INFO("iteration " << i);
      CHECK(energies[i] <= energies[i - 1] + 1e-12 * std::abs(energies[i - 1]));
    }
  };
  SECTION("quadratic") {
    Quadratic p;
    run(p, p.start());
  }
  SECTION("Rosenbrock") {
    Rosenbrock p;
    run(p, p.start());
  }
}

TEST_CASE("CG and lbfgs-lean report a failed line search and keep the start", "[minimise]") {
  const lm::Method method = GENERATE(lm::Method::Cg, lm::Method::LbfgsLean);
  INFO(name(method));
  Uphill p;
  const Eigen::VectorXd x0 = Eigen::Vector4d(0.3, -0.2, 0.1, 0.4);
  Eigen::VectorXd x = x0;
  const lm::Summary s = lm::minimise(method, p, x, lm::Options{});
  CHECK(s.termination == lm::Termination::LineSearchFailed);
  CHECK(x == x0);
  CHECK(s.energy == Approx(0.5 * x0.squaredNorm()));
  CHECK(s.force_evals == p.evals);
}

TEST_CASE("L-BFGS maps NLopt's failures and lets problem exceptions through", "[minimise]") {
  SECTION("an uphill force is not reported as converged") {
    Uphill p;
    Eigen::VectorXd x = Eigen::Vector4d(0.3, -0.2, 0.1, 0.4);
    lm::Options o;
    o.max_force_evals = 200;
    lm::Summary s;
    REQUIRE_NOTHROW(s = lm::lbfgs(p, x, o));
    CHECK_FALSE(s.converged());
    CHECK(s.force_evals <= o.max_force_evals);
    CHECK(x.allFinite());
  }
  SECTION("an exception from the problem propagates") {
    Throwing p;
    Eigen::VectorXd x = p.start();
    CHECK_THROWS_WITH(lm::lbfgs(p, x, lm::Options{}), "evaluation failed");
  }
}

namespace {

// Rosenbrock relaxed by m with max_step 0.01: the largest move of one block between two
// evaluations.
double largest_move(lm::Method m) {
  struct Recording : Rosenbrock {
    std::vector<Eigen::VectorXd> points;
    double evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& f) {
      points.push_back(x);
      return Rosenbrock::evaluate(x, f);
    }
  } p;
  Eigen::VectorXd x = p.start();
  lm::Options o = options_for<Rosenbrock>(m);
  o.max_step = 0.01;
  const lm::Summary s = lm::minimise(m, p, x, o);
  CHECK(s.converged());
  REQUIRE(p.points.size() > 2);
  double largest = 0.0;
  for (std::size_t i = 1; i < p.points.size(); ++i)
    largest = std::max(largest, p.max_block_norm(p.points[i] - p.points[i - 1]));
  return largest;
}

}  // namespace

TEST_CASE("FIRE moves no block further than max_step plus the half step back", "[minimise]") {
  CHECK(largest_move(lm::Method::Fire) <= 1.5 * 0.01 * (1.0 + 1e-12));
}

TEST_CASE("damped dynamics moves no block further than max_step", "[minimise]") {
  CHECK(largest_move(lm::Method::Damped) <= 0.01 * (1.0 + 1e-12));
}

TEST_CASE("damped dynamics relaxes a force field that has no potential", "[minimise]") {
  // F = -A x with A = k I + w J (J a rotation by 90 degrees in each pair of coordinates):
  // the curl w makes the field non-conservative. Equilibrium at 0.
  struct Swirl {
    double w = 0.5;
    long evals = 0;
    Eigen::Index size() const { return 4; }
    double evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& f) {
      ++evals;
      f.resize(4);
      for (int i = 0; i < 4; i += 2) {
        f[i] = -(x[i] - w * x[i + 1]);
        f[i + 1] = -(x[i + 1] + w * x[i]);
      }
      return 0.5 * x.squaredNorm();
    }
    double max_block_norm(const Eigen::VectorXd& v) const { return max_block(v, 2); }
    double force_scale() const { return 1.0; }
  } p;
  Eigen::VectorXd x(4);
  x << 1.0, -0.5, 0.3, 0.8;
  lm::Options o;
  o.damped_dt = 0.25;   // eigenvalues of A: 1 +- 0.5i
  o.damped_gamma = 1.0;
  const lm::Summary s = lm::damped(p, x, o);
  INFO(s.brief_report());
  REQUIRE(s.converged());
  CHECK(x.lpNorm<Eigen::Infinity>() < 1e-8);
  CHECK(s.force_evals == p.evals);
}

TEST_CASE("Options::is_valid names the bad option", "[minimise]") {
  std::string why;
  CHECK(lm::Options{}.is_valid(&why));
  CHECK(lm::Options{}.is_valid(nullptr));

  lm::Options o;
  o.tol = -1.0;
  CHECK_FALSE(o.is_valid(&why));
  CHECK(why == "tol must be > 0, got -1");

  o = {};
  o.tol = 0.0;
  CHECK_FALSE(o.is_valid(&why));
  CHECK_THAT(why, Catch::StartsWith("tol "));

  o = {};
  o.tol = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(o.is_valid(&why));
  CHECK_THAT(why, Catch::StartsWith("tol "));

  o = {};
  o.max_force_evals = -1;
  CHECK_FALSE(o.is_valid(&why));
  CHECK_THAT(why, Catch::StartsWith("max_force_evals "));

  o = {};
  o.max_step = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(o.is_valid(&why));
  CHECK_THAT(why, Catch::StartsWith("max_step "));

  o = {};
  o.fire_dt0 = std::numeric_limits<double>::infinity();
  CHECK_FALSE(o.is_valid(&why));
  CHECK_THAT(why, Catch::StartsWith("fire_dt0 "));

  o = {};
  o.cg_curvature = o.cg_armijo;
  CHECK_FALSE(o.is_valid(&why));
  CHECK_THAT(why, Catch::StartsWith("cg_curvature "));

  o = {};
  o.damped_dt = 0.0;
  CHECK_FALSE(o.is_valid(&why));
  CHECK_THAT(why, Catch::StartsWith("damped_dt "));

  o = {};
  o.damped_gamma = 1.0 / o.damped_dt + 1.0;  // would reverse the velocity every step
  CHECK_FALSE(o.is_valid(&why));
  CHECK_THAT(why, Catch::StartsWith("damped_gamma "));

  o = {};
  o.lbfgs_memory = 0;
  CHECK_FALSE(o.is_valid(&why));
  CHECK_THAT(why, Catch::StartsWith("lbfgs_memory "));
}

TEST_CASE("minimisers reject invalid options", "[minimise]") {
  const lm::Method m = GENERATE(from_range(std::begin(all_methods), std::end(all_methods)));
  INFO(name(m));
  Quadratic p;
  Eigen::VectorXd x = p.start();
  lm::Options o;
  o.tol = 0.0;
  CHECK_THROWS_AS(lm::minimise(m, p, x, o), loosepack::InputError);
  CHECK(p.evals == 0);
}

TEST_CASE("method and termination names", "[minimise]") {
  for (lm::Method m : all_methods) CHECK(lm::parse_method(lm::to_string(m)) == m);
  CHECK_FALSE(lm::parse_method("bfgs").has_value());
  CHECK(lm::to_string(lm::Termination::Converged) == "converged");
  CHECK(lm::to_string(lm::Termination::BudgetExhausted) == "budget_exhausted");
  CHECK(lm::to_string(lm::Termination::Stalled) == "stalled");
  CHECK(lm::to_string(lm::Termination::LineSearchFailed) == "line_search_failed");
  CHECK(lm::to_string(lm::Termination::Diverged) == "diverged");
  CHECK(lm::to_string(lm::Termination::StoppedByCallback) == "stopped_by_callback");

  lm::Summary s;
  s.method = lm::Method::Cg;
  s.termination = lm::Termination::Converged;
  const std::string line = s.brief_report();
  CHECK(line.find("cg") == 0);
  CHECK(line.find("converged") != std::string::npos);
  CHECK(line.find('\n') == std::string::npos);
  // A stalled run continued by damped dynamics names both.
  s.method = lm::Method::Damped;
  s.stalled_method = lm::Method::Fire;
  s.stalled_evals = 1234;
  CHECK_THAT(s.brief_report(), Catch::StartsWith("fire stalled after 1234 force evaluations, then damped: converged"));
}

// Packings: the real problem. Every method must relax a small packing well above jamming,
// and a start from huge overlaps (coincident centres included) must not blow up.
#include "loosepack/energy/system.hpp"

namespace {

template <int D>
void check_relaxes_packing(lm::Method m, loosepack::Packing<D> p) {
  loosepack::System<D> system(p);
  Eigen::VectorXd x = loosepack::System<D>::coordinates_of(p);
  const Eigen::VectorXd start = x;
  const lm::Options o;
  const lm::Summary s = lm::minimise(m, system, x, o);
  INFO(s.brief_report());
  REQUIRE(s.converged());
  Eigen::VectorXd f;
  const double e = system.evaluate(x, f);
  CHECK(std::isfinite(e));
  CHECK(e > 0.0);  // still jammed: the test is about relaxing, not emptying, the packing
  CHECK(system.max_block_norm(f) <= minimise::force_bound(system.force_scale(), o, system.force_floor()));
  // Newton's third law: the forces of a periodic packing sum to zero.
  Eigen::Matrix<double, D, 1> total = Eigen::Matrix<double, D, 1>::Zero();
  for (int i = 0; i < p.size(); ++i) total += f.template segment<D>(D * i);
  CHECK(total.norm() < 1e-12);
  // Nothing flew off: no particle moved further than the box side.
  CHECK(system.max_block_norm(x - start) < p.box.side);
}

}  // namespace

TEST_CASE("every minimiser relaxes a small packing", "[minimise]") {
  const lm::Method m = GENERATE(from_range(std::begin(all_methods), std::end(all_methods)));
  INFO(name(m));
  SECTION("2D bidisperse") {
    check_relaxes_packing(m, loosepack::random_packing<2>(loosepack::default_diameters<2>(64), 0.9, 2));
  }
  SECTION("3D monodisperse") {
    check_relaxes_packing(m, loosepack::random_packing<3>(loosepack::default_diameters<3>(128), 0.7, 2));
  }
}

TEST_CASE("every minimiser survives a start from huge overlaps", "[minimise]") {
  const lm::Method m = GENERATE(from_range(std::begin(all_methods), std::end(all_methods)));
  INFO(name(m));
  auto p = loosepack::random_packing<3>(loosepack::default_diameters<3>(128), 0.95, 9);
  p.positions[1] = p.positions[0];
  p.positions[2] = p.positions[0] + Eigen::Vector3d(1e-9, 0, 0);
  check_relaxes_packing(m, p);
}
