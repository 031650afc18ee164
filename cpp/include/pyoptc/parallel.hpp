#pragma once
// Independent items on several threads: work(i, w) for the items i = 0..n-1, handed out in order, on workers
// w = 0..workers-1 (worker 0 is the calling thread). An item's result must depend on its inputs alone (each
// worker its own workspace, lent before the call: data.hpp), so that the results are the same to the bit
// whatever the number of threads and the order the items ran in.
#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace pyoptc {

// The workers for n items on `threads` threads (0: all cores): min(n, threads), at least 1.
inline long worker_count(long n, int threads) {
  const long cores = std::max(1u, std::thread::hardware_concurrency());
  return std::max(1L, std::min(n, threads > 0 ? long(threads) : cores));
}

// The first item that failed, by index (-1: none), and its exception.
struct ParallelFailure {
  long index = -1;
  std::exception_ptr error;
};

// Runs work(i, w) on up to `workers` threads (fewer when the system cannot start more: the ones running share
// the items). After a failure the workers take no new item, so every item before the first failure has run and
// that failure is the first by index, whatever the threads.
template <class F>
ParallelFailure parallel_for(long n, long workers, F&& work) {
  std::atomic<long> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;
  ParallelFailure first;
  auto run = [&](long w) {
    for (long i; !failed.load(std::memory_order_relaxed) && (i = next.fetch_add(1)) < n;) try {
        work(i, w);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (first.index < 0 || i < first.index) first = {i, std::current_exception()};
        failed = true;
      }
  };
  {
    std::vector<std::thread> pool;
    struct JoinAll {  // no thread is left joinable, whatever happens below
      std::vector<std::thread>& pool;
      ~JoinAll() {
        for (auto& t : pool)
          if (t.joinable()) t.join();
      }
    } join_all{pool};
    try {
      pool.reserve(size_t(std::max(0L, workers - 1)));
      for (long w = 1; w < workers; ++w) pool.emplace_back(run, w);
    } catch (const std::exception&) {  // (out of threads or memory)
    }
    run(0);
  }
  return first;
}

}  // namespace pyoptc
