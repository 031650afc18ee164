// parallel_for (parallel.hpp): every item once, on any number of workers; the first failure by index.
#include <atomic>
#include <stdexcept>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "pyoptc/parallel.hpp"

using namespace pyoptc;

TEST_CASE("parallel_for runs every item once, each on one of the workers") {
  for (long workers : {1L, 2L, 3L, 8L}) {
    std::vector<std::atomic<int>> runs(100);
    std::vector<long> on(100, -1);
    const ParallelFailure failure = parallel_for(100, workers, [&](long i, long w) {
      ++runs[size_t(i)];
      on[size_t(i)] = w;
    });
    CHECK(failure.index == -1);
    for (long i = 0; i < 100; ++i) {
      CHECK(runs[size_t(i)] == 1);
      CHECK(on[size_t(i)] >= 0);
      CHECK(on[size_t(i)] < workers);
    }
  }
  CHECK(parallel_for(0, 4, [](long, long) { throw std::runtime_error("no item"); }).index == -1);
}

TEST_CASE("parallel_for reports the first failing item by index, whatever the workers") {
  for (long workers : {1L, 2L, 4L}) {
    std::vector<std::atomic<int>> runs(50);
    const ParallelFailure failure = parallel_for(50, workers, [&](long i, long) {
      ++runs[size_t(i)];
      if (i == 17 || i == 31 || i == 40) throw std::runtime_error("item " + std::to_string(i));
    });
    REQUIRE(failure.index == 17);
    try {
      std::rethrow_exception(failure.error);
    } catch (const std::runtime_error& e) {
      CHECK(std::string(e.what()) == "item 17");
    }
    for (long i = 0; i <= 17; ++i) CHECK(runs[size_t(i)] == 1);  // (every item before it ran)
  }
}

TEST_CASE("worker_count is min(items, threads), all cores for 0, at least one") {
  CHECK(worker_count(10, 3) == 3);
  CHECK(worker_count(2, 8) == 2);
  CHECK(worker_count(0, 4) == 1);
  CHECK(worker_count(100, 0) >= 1);
  CHECK(worker_count(1, 0) == 1);
}
