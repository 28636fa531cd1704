// Cost of one force evaluation per particle, against N, on random scenes at the packing
// fractions of the shared benchmark scenes (3D phi = 0.65, 2D bidisperse phi = 0.86), and
// on the same scenes partly relaxed by FIRE, where contacts are as many as in the tail of a
// minimisation; and on those relaxed scenes with friction (mu = 1, k_t = k_n, rotations
// and a spring per contact). The evaluations alternate between two positions 1e-7 apart,
// as successive steps of a minimiser do, so the input is read afresh each time. Also the
// list build and the selection of the candidates, and the bare pair loop they are held to.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "loosepack/core/parallel.hpp"
#include "loosepack/energy/system.hpp"
#include "loosepack/minimise/fire.hpp"

using namespace loosepack;

namespace {

template <int D>
Packing<D> scene(int n) {
  return random_packing<D>(default_diameters<D>(n), D == 3 ? 0.65 : 0.86, 1);
}

// The scene after some FIRE steps: most overlaps relaxed, about 3 contacts per particle in
// 3D, 2 in 2D.
template <int D>
Packing<D> relaxed_scene(int n) {
  Packing<D> p = scene<D>(n);
  System<D> system(p);
  Eigen::VectorXd x = System<D>::coordinates_of(p);
  minimise::Options o;
  o.max_force_evals = 3000;
  minimise::fire(system, x, o);
  system.store_positions(x, p);
  return p;
}

Eigen::VectorXd nudged(const Eigen::VectorXd& x) {
  std::mt19937_64 rng(2);
  std::normal_distribution<double> step(0.0, 1e-7);
  Eigen::VectorXd y = x;
  for (Eigen::Index k = 0; k < y.size(); ++k) y[k] += step(rng);
  return y;
}

template <int D, class Tangential = NoTangential>
void time_evaluations(benchmark::State& state, const Packing<D>& p) {
  using S = System<D, Tangential>;
  const int n = p.size();
  S system(p);
  // In the order the minimisers give it: the internal one for large systems.
  system.use_internal_order(system.prefers_internal_order());
  const Eigen::VectorXd x_input = S::coordinates_of(p);
  const Eigen::VectorXd x0 = system.in_internal_order() ? system.to_internal_order(x_input) : x_input;
  const Eigen::VectorXd x1 = nudged(x0);
  Eigen::VectorXd f(x0.size());
  system.evaluate(x0, f);  // builds the neighbour list outside the timed loop
  bool odd = false;
  for (auto _ : state) {
    benchmark::DoNotOptimize(system.evaluate(odd ? x1 : x0, f));
    benchmark::ClobberMemory();
    odd = !odd;
  }
  const auto& list = system.neighbour_list();
  state.counters["ns_per_particle"] = benchmark::Counter(
      static_cast<double>(n) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert, benchmark::Counter::OneK::kIs1000);
  state.counters["contacts_per_particle"] = static_cast<double>(system.totals().contacts) / n;
  state.counters["candidates_per_particle"] = static_cast<double>(list.candidates().size()) / n;
  state.counters["pairs_per_particle"] = static_cast<double>(list.pairs().size()) / n;
  state.counters["list_builds"] = static_cast<double>(list.builds());
  if constexpr (S::frictional_model)
    state.counters["sliding_per_particle"] = static_cast<double>(system.sliding_contacts()) / n;
}

template <int D>
void force_evaluation(benchmark::State& state) {
  time_evaluations<D>(state, scene<D>(static_cast<int>(state.range(0))));
}

template <int D>
void force_evaluation_relaxed(benchmark::State& state) {
  time_evaluations<D>(state, relaxed_scene<D>(static_cast<int>(state.range(0))));
}

// The relaxed scene on 1 or 2 threads (wall time): the threaded loop and its gather.
template <int D>
void force_evaluation_threads(benchmark::State& state) {
  const Packing<D> p = relaxed_scene<D>(static_cast<int>(state.range(0)));
  const int saved = parallel::threads();
  parallel::set_threads(static_cast<int>(state.range(1)));
  time_evaluations<D>(state, p);
  parallel::set_threads(saved);
}

// The relaxed scene with friction and a committed spring on every contact: the system
// starts every touching contact at a zero spring, a random move of 1e-3 (positions and
// rotations) loads them and they are committed, so that the pair loop transports and
// projects real springs. A contact without a committed spring skips all of that and would
// time only the normal force.
template <int D>
Packing<D> sprung_scene(int n) {
  using S = System<D, SpringTangential>;
  Packing<D> p = relaxed_scene<D>(n);
  p.mu = 1.0;
  p.kt = p.kn;
  S system(p);
  Eigen::VectorXd x = S::coordinates_of(p);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> step(0.0, 1e-3);
  for (Eigen::Index k = 0; k < x.size(); ++k) x[k] += step(rng);
  system.store_state(x, p);
  return p;
}

// Evaluations at the committed state and 1e-7 from it: the springs are the transported
// committed ones, mostly sticking, as near the end of a minimisation.
template <int D>
void force_evaluation_frictional(benchmark::State& state) {
  const Packing<D> p = sprung_scene<D>(static_cast<int>(state.range(0)));
  time_evaluations<D, SpringTangential>(state, p);
  state.counters["springs_per_particle"] = static_cast<double>(p.springs.size()) / p.size();
}

// The reference of the force loop: a bare harmonic loop over the system's own candidate
// pairs (prebuilt, images resolved), positions and radii in flat arrays, no skin check, no
// contact records, no measures. What any force evaluation must at least do.
template <int D>
void bare_pair_loop(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Packing<D> p = scene<D>(n);
  System<D> system(p);
  const Eigen::VectorXd x0 = System<D>::coordinates_of(p), x1 = nudged(x0);
  Eigen::VectorXd f(x0.size());
  system.evaluate(x0, f);
  const auto& list = system.neighbour_list();
  const std::vector<CompactPair> pairs = list.candidates();
  const std::vector<Vec<D>> shifts = list.shifts();
  // The pairs number particles in the system's internal (spatial) order: so do these arrays.
  const auto internal = [&](const Eigen::VectorXd& x) {
    Eigen::VectorXd y(x.size());
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < D; ++k) y[D * i + k] = x[D * system.input_index(i) + k];
    return y;
  };
  const Eigen::VectorXd y0 = internal(x0), y1 = internal(x1);
  std::vector<double> radius(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    radius[static_cast<std::size_t>(i)] = 0.5 * p.diameters[static_cast<std::size_t>(system.input_index(i))];
  const double kn = p.kn;
  bool odd = false;
  long contacts = 0;
  for (auto _ : state) {
    const double* x = (odd ? y1 : y0).data();
    double* force = f.data();
    f.setZero();
    double energy = 0.0;
    contacts = 0;
    for (const CompactPair& c : pairs) {
      const Vec<D>& shift = shifts[static_cast<std::size_t>(c.image)];
      double r2 = 0.0;
      double dx[D];
      for (int k = 0; k < D; ++k) {
        dx[k] = x[D * c.i + k] - x[D * c.j + k] + shift[k];
        r2 += dx[k] * dx[k];
      }
      const double sum = radius[static_cast<std::size_t>(c.i)] + radius[static_cast<std::size_t>(c.j)];
      if (r2 >= sum * sum) continue;
      const double r = std::sqrt(r2);
      const double overlap = sum - r;
      const double scale = kn * overlap / r;
      for (int k = 0; k < D; ++k) {
        force[D * c.i + k] += scale * dx[k];
        force[D * c.j + k] -= scale * dx[k];
      }
      energy += 0.5 * kn * overlap * overlap;
      ++contacts;
    }
    benchmark::DoNotOptimize(energy);
    benchmark::ClobberMemory();
    odd = !odd;
  }
  state.counters["ns_per_particle"] = benchmark::Counter(
      static_cast<double>(n) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert, benchmark::Counter::OneK::kIs1000);
  state.counters["contacts_per_particle"] = static_cast<double>(contacts) / n;
  state.counters["candidates_per_particle"] = static_cast<double>(pairs.size()) / n;
}

template <int D>
void neighbour_list_build(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto p = scene<D>(n);
  const Eigen::VectorXd x = System<D>::coordinates_of(p);
  std::vector<double> radii;
  for (double d : p.diameters) radii.push_back(0.5 * d);
  VerletList<D> list;
  for (auto _ : state) {
    list.build(p.box, x.data(), radii, System<D>::default_skin);
    benchmark::DoNotOptimize(list.pairs().data());
  }
  state.counters["ns_per_particle"] = benchmark::Counter(
      static_cast<double>(n) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert, benchmark::Counter::OneK::kIs1000);
}

template <int D>
void candidate_selection(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto p = scene<D>(n);
  std::vector<ListParticle<D>> particles(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < particles.size(); ++i) {
    for (int k = 0; k < D; ++k) particles[i].x[k] = p.positions[i][k];
    particles[i].radius = 0.5 * p.diameters[i];
  }
  VerletList<D> list;
  list.build(p.box, particles.data(), n, System<D>::default_skin);
  for (auto _ : state) {
    list.select(particles.data(), System<D>::default_inner_skin);
    benchmark::DoNotOptimize(list.candidates().data());
  }
  state.counters["ns_per_particle"] = benchmark::Counter(
      static_cast<double>(n) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert, benchmark::Counter::OneK::kIs1000);
}

// With --benchmark_repetitions, the fastest repetition too: on a shared machine the others
// carry the noise of whatever else runs.
double fastest(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

}  // namespace

BENCHMARK_TEMPLATE(force_evaluation, 3)->RangeMultiplier(4)->Range(256, 262144)
    ->ComputeStatistics("min", fastest);
BENCHMARK_TEMPLATE(force_evaluation, 2)->RangeMultiplier(4)->Range(256, 262144)
    ->ComputeStatistics("min", fastest);
BENCHMARK_TEMPLATE(bare_pair_loop, 3)->RangeMultiplier(4)->Range(256, 262144)
    ->ComputeStatistics("min", fastest);
BENCHMARK_TEMPLATE(bare_pair_loop, 2)->RangeMultiplier(4)->Range(256, 262144)
    ->ComputeStatistics("min", fastest);
BENCHMARK_TEMPLATE(force_evaluation_relaxed, 3)->Arg(1024)->Arg(16384)
    ->ComputeStatistics("min", fastest);
BENCHMARK_TEMPLATE(force_evaluation_relaxed, 2)->Arg(1024)->Arg(16384)
    ->ComputeStatistics("min", fastest);
BENCHMARK_TEMPLATE(force_evaluation_threads, 3)->ArgsProduct({{16384, 65536}, {1, 2}})
    ->UseRealTime()->ComputeStatistics("min", fastest);
BENCHMARK_TEMPLATE(force_evaluation_threads, 2)->ArgsProduct({{16384, 65536}, {1, 2}})
    ->UseRealTime()->ComputeStatistics("min", fastest);
BENCHMARK_TEMPLATE(force_evaluation_frictional, 3)->Arg(1024)->Arg(16384)
    ->ComputeStatistics("min", fastest);
BENCHMARK_TEMPLATE(force_evaluation_frictional, 2)->Arg(1024)->Arg(16384)
    ->ComputeStatistics("min", fastest);
BENCHMARK_TEMPLATE(neighbour_list_build, 3)->Arg(1024)->Arg(16384)
    ->ComputeStatistics("min", fastest);
BENCHMARK_TEMPLATE(neighbour_list_build, 2)->Arg(1024)->Arg(16384)
    ->ComputeStatistics("min", fastest);
BENCHMARK_TEMPLATE(candidate_selection, 3)->Arg(1024)->Arg(16384)
    ->ComputeStatistics("min", fastest);
BENCHMARK_TEMPLATE(candidate_selection, 2)->Arg(1024)->Arg(16384)
    ->ComputeStatistics("min", fastest);

BENCHMARK_MAIN();
