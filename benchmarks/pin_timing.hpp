// Shared by the Pinocchio C++ timing references (pin_*_bench.cpp): mean microseconds per call of
// f(0) .. f(n - 1).
#pragma once
#include <chrono>

template <class F>
double timeit(F f, int n) {
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; i++) f(i);
  const auto t1 = std::chrono::steady_clock::now();
  return std::chrono::duration<double, std::micro>(t1 - t0).count() / n;
}
