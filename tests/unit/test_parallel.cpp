// parallel_for: every task runs once, the results do not depend on the thread count, nested
// calls share the threads of the outermost one (and a serial call keeps its nested calls
// serial), and the first exception by task index is rethrown after every task has run.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "ovm/provers/parallel.hpp"

namespace {

// Three levels of nested calls, each inner call asking for more threads than the outer one.
std::vector<double> nested_sums(int threads) {
  std::vector<double> out(6, 0.0);
  ovm::parallel_for(6, threads, [&](int i) {
    std::vector<double> mid(5, 0.0);
    ovm::parallel_for(5, threads + 2, [&](int j) {
      std::vector<double> inner(7, 0.0);
      ovm::parallel_for(7, 8, [&](int k) { inner[k] = std::sin(i + 0.1 * j + 0.01 * k); });
      for (double v : inner) mid[j] += v;
    });
    for (double v : mid) out[i] += v;
  });
  return out;
}

TEST(Parallel, NestedResultsDoNotDependOnTheThreads) {
  const std::vector<double> one = nested_sums(1);
  double direct = 0;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 5; ++j) {
      for (int k = 0; k < 7; ++k) direct += std::sin(i + 0.1 * j + 0.01 * k);
    }
  }
  double total = 0;
  for (double v : one) total += v;
  EXPECT_NEAR(total, direct, 1e-12);
  for (int threads : {2, 3, 8, 0}) EXPECT_EQ(nested_sums(threads), one) << threads;
}

TEST(Parallel, EveryTaskRunsOnce) {
  for (int threads : {1, 2, 5}) {
    std::vector<std::atomic<int>> runs(200);
    ovm::parallel_for(20, threads, [&](int i) {
      ovm::parallel_for(10, threads, [&](int j) { ++runs[10 * i + j]; });
    });
    for (const auto& r : runs) EXPECT_EQ(r.load(), 1) << threads;
  }
}

// The threads a nested run uses: those of the outermost call, however many the inner ones ask.
std::set<std::thread::id> threads_seen(int threads) {
  std::mutex m;
  std::set<std::thread::id> seen;
  ovm::parallel_for(4, threads, [&](int) {
    ovm::parallel_for(16, 16, [&](int) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      std::lock_guard<std::mutex> g(m);
      seen.insert(std::this_thread::get_id());
    });
  });
  return seen;
}

TEST(Parallel, NestedCallsShareTheOutermostThreads) {
  const std::set<std::thread::id> serial = threads_seen(1);
  ASSERT_EQ(serial.size(), 1u);
  EXPECT_EQ(*serial.begin(), std::this_thread::get_id());
  EXPECT_LE(threads_seen(2).size(), 2u);
  EXPECT_LE(threads_seen(3).size(), 3u);
}

TEST(Parallel, TheFirstExceptionByIndexIsRethrownAfterAllTasks) {
  for (int threads : {1, 2, 4}) {
    std::atomic<int> ran{0};
    try {
      ovm::parallel_for(12, threads, [&](int i) {
        ovm::parallel_for(3, threads, [&](int) { ++ran; });
        if (i == 9) throw std::runtime_error("nine");
        if (i == 4) throw std::runtime_error("four");
      });
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "four") << threads;
    }
    EXPECT_EQ(ran.load(), 36) << threads;
  }
}

TEST(Parallel, NoTasksIsNothing) {
  bool ran = false;
  ovm::parallel_for(0, 4, [&](int) { ran = true; });
  EXPECT_FALSE(ran);
}

}  // namespace
