// certify-flow's work on the scenarios of issue 8 (targets on the 2-core machine: default point
// under 50 ms, each near-collision start under 0.5 s, the first box under 5 s; the near-collision
// starts cross their stiff phase by trapping bands, flow_band.hpp; a box of initial data is
// enclosed through its boundary, BoxCover, or in 2-D pieces for comparison). Counters:
// `pieces` of the box of initial data, `steps` of the validated integrator, `proved`.
#include <benchmark/benchmark.h>

#include "ovm/certificates/flow.hpp"
#include "ovm/io/scenario.hpp"
#include "ovm/model/model.hpp"

namespace {

ovm::Scenario scenario(const char* x0_lo, const char* x0_hi, const char* y0_lo, const char* y0_hi) {
  ovm::Scenario s = ovm::default_scenario();
  s.x0 = {x0_lo, x0_hi};
  s.y0 = {y0_lo, y0_hi};
  return s;
}

// The whole certificate (enclosure, min_gap, every claim).
void certify(benchmark::State& state, const ovm::Scenario& s, bool bands = true,
             ovm::BoxCover cover = ovm::BoxCover::boundary) {
  ovm::Certificate c;
  ovm::FlowOptions o;
  o.bands = bands;
  o.box_cover = cover;
  for (auto _ : state) {
    c = ovm::certify_flow(s, o);
    benchmark::DoNotOptimize(c);
  }
  const nlohmann::json d = c.claims.front().details;
  state.counters["pieces"] = d.value("pieces", 0.0);
  state.counters["steps"] = d.value("steps", 0.0);
  state.counters["proved"] = c.verdict() == ovm::Verdict::proved ? 1 : 0;
}

void BM_FlowDefaultPoint(benchmark::State& state) {
  certify(state, ovm::default_scenario());
}
void BM_FlowCloseCall(benchmark::State& state) {
  certify(state, scenario("0.1", "0.1", "-10", "-10"));
}
void BM_FlowNearCollisionFast(benchmark::State& state) {
  certify(state, scenario("0.01", "0.01", "-3", "-3"));
}
void BM_FlowBoxFollowers(benchmark::State& state) {
  certify(state, scenario("0.5", "1", "-1.5", "-1"));
}
void BM_FlowBoxFollowersWhole(benchmark::State& state) {
  certify(state, scenario("0.5", "1", "-1.5", "-1"), true, ovm::BoxCover::whole);
}
// The hard box (scenarios/box-near-collision.json); in 2-D pieces it is inconclusive.
void BM_FlowHardBox(benchmark::State& state) {
  certify(state, scenario("0.05", "0.2", "-5", "-1"));
}
// The integrator alone (no trapping bands), for comparison.
void BM_FlowCloseCallNoBands(benchmark::State& state) {
  certify(state, scenario("0.1", "0.1", "-10", "-10"), false);
}

}  // namespace

BENCHMARK(BM_FlowDefaultPoint)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FlowCloseCall)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FlowNearCollisionFast)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_FlowBoxFollowers)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_FlowBoxFollowersWhole)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_FlowHardBox)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_FlowCloseCallNoBands)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
