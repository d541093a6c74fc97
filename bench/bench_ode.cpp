// The validated integrator on the three problems of issue 3, against the figures quoted there
// (CAPD C0Rect2Set: 1.7e-15 in 2.6 ms; 3.6e-14 in 13.5 ms; 7.3e-11 in 25 ms). The counter
// `width` is the largest width of the final enclosure; `steps` the number of steps.
#include <benchmark/benchmark.h>

#include "ovm/certificates/barrier.hpp"
#include "ovm/model/model.hpp"
#include "ovm/provers/ode.hpp"

namespace {

using ovm::Interval;
namespace ode = ovm::ode;

template <int N>
void report(benchmark::State& state, const ode::Result<N>& r) {
  if (!r.ok) state.SkipWithError(r.diagnostic.c_str());
  state.counters["width"] = r.max_end_width();
  state.counters["steps"] = static_cast<double>(r.steps.size());
}

ode::Options options(benchmark::State& state) {
  ode::Options opt;
  opt.order = static_cast<int>(state.range(0));  // 0: from the tolerance
  return opt;
}

// phi' = -phi^2/(phi^2 + 1), phi(-2) = 1, y from -2 to 2; exact phi(2) = sqrt(5) - 2.
void BM_Barrier(benchmark::State& state) {
  const ode::Integrator<1> integ(
      [](const auto& u) {
        const auto p2 = sqr(u[0]);
        return std::array{-p2 / (p2 + 1.0)};
      },
      options(state));
  ode::Result<1> r;
  for (auto _ : state) {
    r = integ.integrate({Interval(1.0)}, -2.0, 2.0);
    benchmark::DoNotOptimize(r);
  }
  report(state, r);
  state.counters["contains_exact"] = r.end[0].contains(std::sqrt(5.0) - 2.0) ? 1 : 0;
}

// x' = y, y' = -(tanh(x - 2) + tanh 2 - 1 + y) - y/x^2: B of E:B_dynamic with
// alpha = beta = d = v0 = 1, from (1, -1) (radius 0) or a box of radius 1e-6, t in [0, 20].
void flow(benchmark::State& state, double rad) {
  const auto p = ovm::make_params<Interval>(1.0, 1.0, 1.0, 1.0, 1.0, -1.0);
  ode::Options opt = options(state);
  opt.positive = {0};
  opt.names = {"x", "y"};
  const ode::Integrator<2> integ([&](const auto& u) { return ovm::B(p, u[0], u[1]); }, opt);
  ode::Result<2> r;
  for (auto _ : state) {
    r = integ.integrate({Interval(1 - rad, 1 + rad), Interval(-1 - rad, -1 + rad)}, 0.0, 20.0);
    benchmark::DoNotOptimize(r);
  }
  report(state, r);
}
void BM_FlowPoint(benchmark::State& state) {
  flow(state, 0.0);
}
void BM_FlowBox(benchmark::State& state) {
  flow(state, 1e-6);
}

// The whole barrier certificate on the default scenario.
void BM_CertifyBarrier(benchmark::State& state) {
  const ovm::Scenario s = ovm::default_scenario();
  for (auto _ : state) benchmark::DoNotOptimize(ovm::certify_barrier(s));
}

}  // namespace

BENCHMARK(BM_Barrier)->Arg(0)->Arg(16)->Arg(28)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FlowPoint)->Arg(0)->Arg(16)->Arg(28)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FlowBox)->Arg(0)->Arg(16)->Arg(28)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CertifyBarrier)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
