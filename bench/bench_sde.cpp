// Path-steps per second of the SDE module: the default (X, U) scheme with tau^H tracking and
// the Brownian-bridge correction (the configuration check-stochastic runs), on one and two
// threads, with the kernel variant chosen at run time (third argument 0: automatic, the
// default; 1: generic; 2: avx2; 3: avx512; the label names the variant that ran), beside a plain
// Euler-Maruyama loop with std::mt19937_64 and std::normal_distribution on the same model in
// the same run.
//
//   build/<dir>/bench/bench_sde --benchmark_counters_tabular=true --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <chrono>
#include <random>

#include "ovm/model/model.hpp"
#include "ovm/simulation/sde.hpp"

namespace {

constexpr double kEps = 0.8, kDt = 1e-3;
constexpr std::int64_t kSteps = 4000;

ovm::Params<double> params() {
  return ovm::make_params(1.0, 1.0, 1.0, 1.0, 1.0, -1.0);
}

// Counters: per_core_steps_per_s and ns_per_step_core use the process CPU time (all threads),
// so they are per core; wall_steps_per_s uses the wall clock (the two-thread speed-up is its
// ratio between the two rows, meaningful on an otherwise idle machine).
void set_counters(benchmark::State& state, double steps, double wall_seconds) {
  state.counters["per_core_steps_per_s"] = benchmark::Counter(steps, benchmark::Counter::kIsRate);
  state.counters["ns_per_step_core"] =
      benchmark::Counter(steps, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["wall_steps_per_s"] = steps / wall_seconds;
}

void BM_DefaultScheme(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const std::uint64_t paths = static_cast<std::uint64_t>(state.range(1));
  constexpr ovm::simd::Isa kIsa[] = {ovm::simd::Isa::automatic, ovm::simd::Isa::generic,
                                     ovm::simd::Isa::avx2, ovm::simd::Isa::avx512};
  ovm::sde::Config c;
  c.isa = kIsa[state.range(2)];
  state.SetLabel(ovm::simd::isa_name(ovm::sde::resolve_kernel(c.isa)));
  c.p = params();
  c.eps = kEps;
  c.dt = kDt;
  c.steps = kSteps;
  c.levels = ovm::sde::default_levels(c.p);
  std::uint64_t seed = 0;
  double wall = 0;
  for (auto _ : state) {
    c.seed = ++seed;
    const auto start = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(ovm::sde::simulate(c, paths, threads));
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  set_counters(state,
               static_cast<double>(state.iterations()) * static_cast<double>(paths) *
                   static_cast<double>(kSteps),
               wall);
}
BENCHMARK(BM_DefaultScheme)
    ->Args({1, 256, 0})
    ->Args({2, 512, 0})
    ->Args({1, 256, 1})
    ->Args({2, 512, 1})
    ->Args({1, 256, 2})
    ->Args({2, 512, 2})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

// The baseline: explicit Euler-Maruyama on (X, Y) with the model's B, one path after another,
// std::mt19937_64 and std::normal_distribution; no stopping times tracked.
void BM_BaselineEulerMaruyama(benchmark::State& state) {
  const ovm::Params<double> p = params();
  const std::uint64_t paths = static_cast<std::uint64_t>(state.range(0));
  std::mt19937_64 gen(1);
  std::normal_distribution<double> normal;
  const double sdt = std::sqrt(kDt);
  double wall = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    double sum = 0;
    for (std::uint64_t i = 0; i < paths; ++i) {
      double x = p.x0, y = p.y0;
      for (std::int64_t n = 0; n < kSteps; ++n) {
        const auto b = ovm::B(p, x, y);
        x += kDt * b[0];
        y += kDt * b[1] - kEps * sdt * normal(gen);
      }
      sum += x;
    }
    benchmark::DoNotOptimize(sum);
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  set_counters(state,
               static_cast<double>(state.iterations()) * static_cast<double>(paths) *
                   static_cast<double>(kSteps),
               wall);
}
BENCHMARK(BM_BaselineEulerMaruyama)
    ->Arg(64)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

}  // namespace

BENCHMARK_MAIN();
