// Cost of one force evaluation per particle, against N, on random scenes at the packing
// fractions of the shared benchmark scenes (3D phi = 0.65, 2D bidisperse phi = 0.86).
#include <benchmark/benchmark.h>

#include "loosepack/energy/system.hpp"

using namespace loosepack;

template <int D>
static void force_evaluation(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const double phi = D == 3 ? 0.65 : 0.86;
  const auto p = random_packing<D>(default_diameters<D>(n), phi, 1);
  System<D> system(p);
  const Eigen::VectorXd x = System<D>::coordinates_of(p);
  Eigen::VectorXd f(x.size());
  system.evaluate(x, f);  // builds the neighbour list outside the timed loop
  for (auto _ : state) {
    benchmark::DoNotOptimize(system.evaluate(x, f));
    benchmark::ClobberMemory();
  }
  state.counters["ns_per_particle"] = benchmark::Counter(
      static_cast<double>(n) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert, benchmark::Counter::OneK::kIs1000);
  state.counters["contacts_per_particle"] = static_cast<double>(system.totals().contacts) / n;
  state.counters["pairs_per_particle"] = static_cast<double>(system.neighbour_list().pairs().size()) / n;
}

template <int D>
static void neighbour_list_build(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto p = random_packing<D>(default_diameters<D>(n), D == 3 ? 0.65 : 0.86, 1);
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

BENCHMARK_TEMPLATE(force_evaluation, 3)->RangeMultiplier(4)->Range(256, 65536);
BENCHMARK_TEMPLATE(force_evaluation, 2)->RangeMultiplier(4)->Range(256, 65536);
BENCHMARK_TEMPLATE(neighbour_list_build, 3)->Arg(1024)->Arg(16384);
BENCHMARK_TEMPLATE(neighbour_list_build, 2)->Arg(1024)->Arg(16384);

BENCHMARK_MAIN();
