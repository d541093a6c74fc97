// Cost of one AMS replica (ams.hpp) on the default scenario at eps = 0.5, 0.4, 0.3, for both
// events (exceedance with xi = H; X < r = 0.3 with the time-aware -U coordinate), 50
// particles, L = 2.5, dt = 5e-4, and the brute-force cost that the same relative accuracy
// would need. Counters:
//   p                 the replica estimate's mean over the benchmark's iterations
//   path_steps        time steps one replica simulates
//   ns_per_step       processor time per path-step
//   bf_steps_per_rel2 brute-force path-steps for relative variance 1: (1 - p)/p * L/dt;
//                     divide by the squared target relative error (e.g. 0.1^2) for a budget
// Run: build/release/bench/bench_ams --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include "ovm/model/model.hpp"
#include "ovm/simulation/ams.hpp"
#include "ovm/simulation/sde.hpp"

namespace {

void BM_AmsReplica(benchmark::State& state) {
  ovm::ams::Config c;
  c.p = ovm::make_params(1.0, 1.0, 1.0, 1.0, 1.0, -1.0);
  c.event = state.range(0) == 0 ? ovm::ams::Event::exceedance : ovm::ams::Event::near_collision;
  c.eps = static_cast<double>(state.range(1)) / 10.0;
  c.dt = 5e-4;
  c.steps = ovm::sde::steps_for(2.5, c.dt);
  c.h_exceed = ovm::h0(c.p) + 1.0;
  c.r = 0.3;
  c.particles = 50;
  c.replicas = 2;
  double steps = 0, sum = 0, n = 0;
  std::uint64_t replica = 0;
  for (auto _ : state) {
    const ovm::ams::Replica r = ovm::ams::run_replica(c, replica++);
    steps += static_cast<double>(r.path_steps);
    sum += r.estimate;
    n += 1;
  }
  const double p = sum / n;
  state.counters["p"] = p;
  state.counters["path_steps"] = steps / n;
  state.counters["ns_per_step"] =
      benchmark::Counter(steps, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["bf_steps_per_rel2"] = p > 0 ? (1 - p) / p * static_cast<double>(c.steps) : 0.0;
  state.SetLabel(ovm::ams::event_name(c.event));
}
BENCHMARK(BM_AmsReplica)
    ->ArgsProduct({{0, 1}, {5, 4, 3}})
    ->Unit(benchmark::kSecond)
    ->Iterations(4)
    ->MeasureProcessCPUTime();

}  // namespace

BENCHMARK_MAIN();
