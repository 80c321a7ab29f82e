// gpiftc/batch.hpp: many independent runs on a pool of std::threads.
//
// The kernel's unit of work stays simulate() (simulate.hpp) on a controller that the run owns.
// This header adds what a batch needs around it and nothing else:
//   * parallel_for: jobs 0 … n−1 on `threads` std::threads, handed out by an atomic counter. A job
//     writes only to its own slot i of a preallocated output, so the results do not depend on the
//     thread count or on the order in which jobs finish. If jobs throw, the exception of the lowest
//     failing index is rethrown after every thread has joined (so the error is deterministic too)
//     and jobs not yet started are skipped. A thread that cannot be started (a pids or
//     virtual-memory limit) is not an error: the jobs go to the threads that did start, down to
//     the calling thread alone.
//   * group_by_key: the index of the first run with an equal key, used to share one precomputed
//     nominal trajectory (NominalTable) among all runs whose nominal model, nominal controller,
//     saturation, initial state, step and reference are equal.
//
// No OpenMP, no locks on the hot path (one relaxed fetch_add per block of jobs), no I/O.
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <functional>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

namespace gpiftc {

/// Worker count: `requested` if > 0, else the hardware concurrency; never more than `jobs`.
inline int batch_threads(int requested, long long jobs) {
  long long t = requested > 0 ? requested : (long long)std::thread::hardware_concurrency();
  if (t < 1) t = 1;
  if (jobs >= 1 && t > jobs) t = jobs;
  return int(t);
}

/// Starts one worker thread (parallel_for's default; a test passes one that fails on purpose).
struct StartThread {
  template <class Work>
  std::thread operator()(Work& work) const {
    return std::thread(std::ref(work));
  }
};

/// job(i) for every i in [0, n), on up to batch_threads(threads, n) threads (the calling thread is
/// one of them). `grain` consecutive indices are handed out at a time. Returns the number of
/// threads that ran jobs (fewer than asked when some could not be started; 0 when n <= 0).
template <class Job, class Start = StartThread>
int parallel_for(long long n, int threads, Job&& job, long long grain = 1, Start&& start = Start()) {
  if (n <= 0) return 0;
  if (grain < 1) grain = 1;
  const int workers = batch_threads(threads, (n + grain - 1) / grain);
  std::atomic<long long> next{0};
  std::atomic<bool> failed{false};
  std::mutex error_mutex;
  long long error_index = n;
  std::exception_ptr error;
  auto work = [&]() {
    for (;;) {
      if (failed.load(std::memory_order_relaxed)) return;
      const long long begin = next.fetch_add(grain, std::memory_order_relaxed);
      if (begin >= n) return;
      const long long end = std::min(n, begin + grain);
      for (long long i = begin; i < end; ++i) {
        try {
          job(i);
        } catch (...) {
          std::lock_guard<std::mutex> lock(error_mutex);
          if (i < error_index) {
            error_index = i;
            error = std::current_exception();
          }
          failed.store(true, std::memory_order_relaxed);
          return;
        }
      }
    }
  };
  std::vector<std::thread> pool;
  try {
    pool.reserve(size_t(workers - 1));
    for (int w = 1; w < workers; ++w) pool.push_back(start(work));
  } catch (...) {  // std::system_error (no thread left) or std::bad_alloc: run on those that started
  }
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return int(pool.size()) + 1;
}

/// For each i, the index of the first j ≤ i with keys[j] == keys[i] (its group's representative).
template <class Key>
std::vector<long long> group_by_key(const std::vector<Key>& keys) {
  std::map<Key, long long> first;
  std::vector<long long> rep(keys.size());
  for (size_t i = 0; i < keys.size(); ++i) rep[i] = first.emplace(keys[i], (long long)i).first->second;
  return rep;
}

}  // namespace gpiftc
