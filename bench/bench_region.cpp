// The region prover (E:digammaclaim) alone: sup digamma over the danger region of a scenario,
// on 1 and 2 threads (the result, and so the counters, do not depend on the thread count).
// Counters: `boxes` of the branch and bound, `width` of the enclosure of digamma_max.
// Before this prover's rewrite the default scenario took 11,688 boxes (1.26 s on one thread).
#include <benchmark/benchmark.h>

#include <string>

#include "ovm/provers/region.hpp"

namespace {

// scenarios/box-near-default.json and scenarios/edge-v0-low.json.
ovm::Params<ovm::Interval> scenario(const std::string& name) {
  if (name == "box-near-default") {
    return ovm::parse_scenario({{"name", name},
                                {"alpha", {"0.9", "1.1"}},
                                {"beta", {"0.95", "1.05"}},
                                {"d", "1"},
                                {"v0", {"0.95", "1.05"}},
                                {"x0", {"0.9", "1.1"}},
                                {"y0", {"-1.1", "-0.9"}}})
        .enclosure();
  }
  if (name == "edge-v0-low") {
    return ovm::parse_scenario({{"name", name},
                                {"alpha", "1"},
                                {"beta", "1"},
                                {"d", "1"},
                                {"v0", "1e-3"},
                                {"x0", "1"},
                                {"y0", "-1"}})
        .enclosure();
  }
  return ovm::default_scenario().enclosure();
}

void run(benchmark::State& state, const std::string& name) {
  const auto p = scenario(name);
  const int threads = static_cast<int>(state.range(0));
  ovm::Region2dMaximum m;
  for (auto _ : state) {
    m = ovm::certify_digamma_max(p, 30000, threads);
    benchmark::DoNotOptimize(m);
  }
  state.counters["boxes"] = static_cast<double>(m.boxes);
  state.counters["width"] = m.value.width();
}

void BM_RegionDefault(benchmark::State& state) {
  run(state, "default");
}
void BM_RegionBoxNearDefault(benchmark::State& state) {
  run(state, "box-near-default");
}
void BM_RegionEdgeV0Low(benchmark::State& state) {
  run(state, "edge-v0-low");
}

BENCHMARK(BM_RegionDefault)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RegionBoxNearDefault)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RegionEdgeV0Low)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
