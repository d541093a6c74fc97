// certify-all on the default scenario (issue 9's target: under 1 s wall on 2 cores), end to end
// as a user runs it (the executable, figures included) on 1 and 2 threads, and its two largest
// parts in process, each in a pool of 1 or 2 threads (their inner tasks share it, as in
// certify-all). Counters: `cpu_s`, the CPU seconds (user + system) of the run, children
// included. Run on a quiet machine: other load makes the wall time meaningless.
#include <benchmark/benchmark.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "ovm/certificates/constants.hpp"
#include "ovm/certificates/stochastic.hpp"
#include "ovm/io/scenario.hpp"
#include "ovm/provers/parallel.hpp"

extern char** environ;

namespace {

double cpu_seconds(int who) {
  rusage u{};
  getrusage(who, &u);
  auto s = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * t.tv_usec; };
  return s(u.ru_utime) + s(u.ru_stime);
}

// Runs the command line `words`; its exit status.
int run_command(std::vector<std::string> words) {
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) < 0 || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

void BM_CertifyAllDefault(benchmark::State& state) {
  const std::filesystem::path out =
      std::filesystem::temp_directory_path() / ("bench-certify-all-" + std::to_string(getpid()));
  const std::vector<std::string> words = {std::string(OVM_BINARY_DIR) + "/certify-all",
                                          "--scenario",
                                          std::string(OVM_SOURCE_DIR) + "/scenarios/default.json",
                                          "--out",
                                          out.string(),
                                          "-q",
                                          "--threads",
                                          std::to_string(state.range(0))};
  const double cpu0 = cpu_seconds(RUSAGE_CHILDREN);
  for (auto _ : state) {
    if (run_command(words) != 0) {
      state.SkipWithError("certify-all did not prove the default scenario");
      break;
    }
  }
  state.counters["cpu_s"] =
      benchmark::Counter(cpu_seconds(RUSAGE_CHILDREN) - cpu0, benchmark::Counter::kAvgIterations);
  std::filesystem::remove_all(out);
}

// A part in a pool of state.range(0) threads.
template <class Part>
void in_pool(benchmark::State& state, Part part) {
  const int threads = static_cast<int>(state.range(0));
  const double cpu0 = cpu_seconds(RUSAGE_SELF);
  for (auto _ : state) {
    ovm::parallel_for(1, threads, [&](int) { benchmark::DoNotOptimize(part()); });
  }
  state.counters["cpu_s"] =
      benchmark::Counter(cpu_seconds(RUSAGE_SELF) - cpu0, benchmark::Counter::kAvgIterations);
}

void BM_ConstantsDefault(benchmark::State& state) {
  in_pool(state, [] { return ovm::certify_constants(ovm::default_scenario()); });
}

void BM_StochasticDefault(benchmark::State& state) {
  const ovm::Scenario s = ovm::default_scenario();
  in_pool(state, [&] { return ovm::check_stochastic_with_barrier(s, ovm::stochastic_options(s)); });
}

BENCHMARK(BM_CertifyAllDefault)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ConstantsDefault)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_StochasticDefault)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
