// Cost of one AMS replica (ams.hpp) on the default scenario at eps = 0.5, 0.4, 0.3, for both
// events (exceedance, and X < r = 0.3) and both reaction coordinates (third argument 0: the
// cost to go -V of cost_to_go.hpp, the default of check-rare; 1: the simple ones, H + 0.3 t and
// the time-aware -U), 50 particles, L = 2.5, dt = 5e-4, and the brute-force cost that the same
// relative accuracy would need; and the cost of building V (BM_CostToGo, one thread).
// Counters:
//   p                 the replica estimate's mean over the benchmark's iterations
//   path_steps        time steps one replica simulates
//   ns_per_step       processor time per path-step
//   bf_steps_per_rel2 brute-force path-steps for relative variance 1: (1 - p)/p * L/dt;
//                     divide by the squared target relative error (e.g. 0.1^2) for a budget
//   rel_var           the replica estimates' variance over p^2 (AMS's relative variance per
//                     replica; times path_steps, the AMS cost for relative variance 1)
// Run: build/release/bench/bench_ams --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include "ovm/model/model.hpp"
#include "ovm/simulation/ams.hpp"
#include "ovm/simulation/cost_to_go.hpp"
#include "ovm/simulation/sde.hpp"

namespace {

ovm::ams::Config config(const benchmark::State& state) {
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
  return c;
}

void BM_AmsReplica(benchmark::State& state) {
  ovm::ams::Config c = config(state);
  if (state.range(2) == 0) c.cost_to_go = std::make_shared<const ovm::ams::CostToGo>(c, 1);
  double steps = 0, sum = 0, sum2 = 0, n = 0;
  std::uint64_t replica = 0;
  for (auto _ : state) {
    const ovm::ams::Replica r = ovm::ams::run_replica(c, replica++);
    steps += static_cast<double>(r.path_steps);
    sum += r.estimate;
    sum2 += r.estimate * r.estimate;
    n += 1;
  }
  const double p = sum / n;
  state.counters["p"] = p;
  state.counters["rel_var"] = p > 0 ? (sum2 / n - p * p) * n / (n - 1) / (p * p) : 0.0;
  state.counters["path_steps"] = steps / n;
  state.counters["ns_per_step"] =
      benchmark::Counter(steps, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["bf_steps_per_rel2"] = p > 0 ? (1 - p) / p * static_cast<double>(c.steps) : 0.0;
  state.SetLabel(ovm::ams::event_name(c.event) + (c.cost_to_go ? " cost-to-go" : " simple"));
}
BENCHMARK(BM_AmsReplica)
    ->ArgsProduct({{0, 1}, {5, 4, 3}, {0, 1}})
    ->Unit(benchmark::kSecond)
    ->Iterations(16)
    ->MeasureProcessCPUTime();

void BM_CostToGo(benchmark::State& state) {
  const ovm::ams::Config c = config(state);
  for (auto _ : state) benchmark::DoNotOptimize(ovm::ams::CostToGo(c, 1).at_start());
  state.SetLabel(ovm::ams::event_name(c.event));
}
BENCHMARK(BM_CostToGo)
    ->ArgsProduct({{0, 1}, {5}, {0}})
    ->Unit(benchmark::kSecond)
    ->Iterations(2)
    ->MeasureProcessCPUTime();

}  // namespace

BENCHMARK_MAIN();
