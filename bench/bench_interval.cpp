// Cost of the sound interval core: outward arithmetic, MPFR-directed elementary functions,
// and the model's vector field on intervals and jets.
#include <benchmark/benchmark.h>

#include "ovm/arithmetic/interval.hpp"
#include "ovm/arithmetic/jet.hpp"
#include "ovm/model/model.hpp"

namespace {

using ovm::Interval;

void BM_IntervalMulAdd(benchmark::State& state) {
  Interval a(1.25, 1.5), b(-0.5, 0.75), c(0.1, 0.2);
  for (auto _ : state) {
    c = a * b + c * Interval(0.5);
    benchmark::DoNotOptimize(c);
  }
}
BENCHMARK(BM_IntervalMulAdd);

template <Interval (*F)(const Interval&)>
void BM_Elementary(benchmark::State& state) {
  Interval x(0.25, 0.375);
  for (auto _ : state) benchmark::DoNotOptimize(F(x));
}
BENCHMARK(BM_Elementary<ovm::exp>)->Name("BM_Exp");
BENCHMARK(BM_Elementary<ovm::log>)->Name("BM_Log");
BENCHMARK(BM_Elementary<ovm::tanh>)->Name("BM_Tanh");
BENCHMARK(BM_Elementary<ovm::atanh>)->Name("BM_Atanh");
BENCHMARK(BM_Elementary<ovm::log_cosh>)->Name("BM_LogCosh");
BENCHMARK(BM_Elementary<ovm::sqrt>)->Name("BM_Sqrt");

void BM_DriftInterval(benchmark::State& state) {
  const auto p = ovm::make_params(Interval(1.0), Interval(1.0), Interval(1.0), Interval(1.0),
                                  Interval(1.0), Interval(-1.0));
  const Interval x(0.9, 1.1), y(-1.1, -0.9);
  for (auto _ : state) benchmark::DoNotOptimize(ovm::B(p, x, y));
}
BENCHMARK(BM_DriftInterval);

void BM_DriftJet(benchmark::State& state) {
  const int order = static_cast<int>(state.range(0));
  const auto p = ovm::make_params(Interval(1.0), Interval(1.0), Interval(1.0), Interval(1.0),
                                  Interval(1.0), Interval(-1.0));
  const auto x = ovm::Jet<Interval>::variable(Interval(1.0), order);
  const auto y = ovm::Jet<Interval>::variable(Interval(-1.0), order);
  for (auto _ : state) benchmark::DoNotOptimize(ovm::B(p, x, y));
}
BENCHMARK(BM_DriftJet)->Arg(4)->Arg(12)->Arg(20);

}  // namespace

BENCHMARK_MAIN();
