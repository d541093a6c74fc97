// Deterministic parallel work: n independent tasks, each writing only its own result slot,
// run on up to `threads` threads; the results do not depend on the thread count or on the
// order in which the tasks finish.
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <thread>
#include <vector>

namespace ovm {

// The number of threads to use when the caller asks for 0: every hardware thread.
inline int default_threads() {
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// Runs task(i) for i in [0, n). The first exception (by task index) is rethrown after every
// task has finished.
template <class Task>
void parallel_for(int n, int threads, Task&& task) {
  if (threads <= 0) threads = default_threads();
  threads = std::max(1, std::min(threads, n));
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(std::max(n, 0)));
  std::atomic<int> next{0};
  auto work = [&] {
    for (int i = next++; i < n; i = next++) {
      try {
        task(i);
      } catch (...) {
        errors[static_cast<std::size_t>(i)] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < threads; ++k) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace ovm
