// Deterministic parallel work: n independent tasks, each writing only its own result slot,
// run on up to `threads` threads; the results do not depend on the thread count or on the
// order in which the tasks finish.
//
// Calls nest: a parallel_for inside a task of another shares that call's threads instead of
// starting its own, so certify-all's parts and the tasks inside each part (the simulations of
// the stochastic part, the covers of the constants) are one pool of `threads` threads. A
// thread whose call waits for tasks that other threads run meanwhile runs tasks of any call
// (its own first, then the oldest call's), so no thread idles while a task is left. List each
// call's tasks largest first: the last to start decide how long the run takes.
#pragma once

#include <algorithm>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace ovm {

// The number of threads to use when the caller asks for 0: every hardware thread.
inline int default_threads() {
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

namespace parallel_detail {

// One call of parallel_for: its tasks are claimed by index; the pool's mutex guards the counts.
struct Job {
  int n = 0;
  const std::function<void(int)>* task = nullptr;
  int next = 0, finished = 0;
  std::vector<std::exception_ptr> errors;
};

// The threads of an outermost call and the jobs of every call nested in its tasks.
class Pool {
 public:
  // Runs `job` to its end on this thread and on those of the pool.
  void run(Job& job) {
    std::unique_lock<std::mutex> lk(m_);
    jobs_.push_back(&job);
    cv_.notify_all();
    while (job.finished < job.n) {
      if (!run_one(lk, &job)) cv_.wait(lk);
    }
    jobs_.erase(std::find(jobs_.begin(), jobs_.end(), &job));
  }
  // A worker: runs tasks until close().
  void serve() {
    std::unique_lock<std::mutex> lk(m_);
    while (!closing_) {
      if (!run_one(lk, nullptr)) cv_.wait(lk);
    }
  }
  void close() {
    std::lock_guard<std::mutex> g(m_);
    closing_ = true;
    cv_.notify_all();
  }

 private:
  // Runs one unclaimed task (of `preferred` if it has one, else of the oldest job that has, so
  // that the outer calls' tasks start early and the small inner ones come last); false when
  // there is none.
  bool run_one(std::unique_lock<std::mutex>& lk, Job* preferred) {
    Job* job = preferred != nullptr && preferred->next < preferred->n ? preferred : nullptr;
    for (auto it = jobs_.begin(); job == nullptr && it != jobs_.end(); ++it) {
      if ((*it)->next < (*it)->n) job = *it;
    }
    if (job == nullptr) return false;
    const int i = job->next++;
    lk.unlock();
    try {
      (*job->task)(i);
    } catch (...) {
      job->errors[static_cast<std::size_t>(i)] = std::current_exception();
    }
    lk.lock();
    if (++job->finished == job->n) cv_.notify_all();
    return true;
  }

  std::mutex m_;
  std::condition_variable cv_;
  std::vector<Job*> jobs_;
  bool closing_ = false;
};

// The pool of the outermost call this thread works for (nullptr outside any), and whether it
// runs the tasks of a serial call (threads == 1), whose nested calls are serial too.
inline thread_local Pool* current_pool = nullptr;
inline thread_local bool in_serial_call = false;

inline void run_serially(Job& job) {
  const bool was = in_serial_call;
  in_serial_call = true;
  for (int i = 0; i < job.n; ++i) {
    try {
      (*job.task)(i);
    } catch (...) {
      job.errors[static_cast<std::size_t>(i)] = std::current_exception();
    }
  }
  in_serial_call = was;
}

// An outermost call: a pool of `threads` threads (this one and threads - 1 workers).
inline void run_outermost(Job& job, int threads) {
  Pool pool;
  current_pool = &pool;
  std::vector<std::thread> workers;
  try {
    for (int k = 1; k < threads; ++k) {
      workers.emplace_back([&pool] {
        current_pool = &pool;
        pool.serve();
      });
    }
  } catch (...) {
    pool.close();
    for (std::thread& t : workers) t.join();
    current_pool = nullptr;
    throw;
  }
  pool.run(job);
  pool.close();
  for (std::thread& t : workers) t.join();
  current_pool = nullptr;
}

}  // namespace parallel_detail

// Runs task(i) for i in [0, n): serially for threads == 1 or inside a task of a serial call, in
// the pool of the enclosing call inside one of its tasks, else on `threads` threads (0: every
// hardware thread).
// The first exception (by task index) is rethrown after every task has finished.
template <class Task>
void parallel_for(int n, int threads, Task&& task) {
  if (n <= 0) return;
  if (threads <= 0) threads = default_threads();
  const std::function<void(int)> f = [&task](int i) { task(i); };
  parallel_detail::Job job;
  job.n = n;
  job.task = &f;
  job.errors.resize(static_cast<std::size_t>(n));
  if (threads == 1 || parallel_detail::in_serial_call) {
    parallel_detail::run_serially(job);
  } else if (parallel_detail::current_pool != nullptr) {
    parallel_detail::current_pool->run(job);
  } else {
    parallel_detail::run_outermost(job, std::min(threads, 64));
  }
  for (const std::exception_ptr& e : job.errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace ovm
