// C++ timing reference for Pinocchio's computeCoriolisMatrix (best of 5 rounds, microseconds per
// call, 1000 random states cycled), after ../shared/bench/pin_bench.cpp. The model comes as
// Pinocchio's text serialization (see benchmarks/bench_analysis.py).
#include <pinocchio/multibody.hpp>

#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/serialization.hpp>

#include "pin_timing.hpp"

#include <iostream>
#include <vector>

using namespace pinocchio;

int main(int argc, char** argv) {
  Model model;
  model.loadFromText(argv[1]);
  Data data(model);
  const int N = 1000;
  std::vector<Eigen::VectorXd> qs, vs;
  for (int i = 0; i < N; i++) {
    qs.push_back(randomConfiguration(model, -Eigen::VectorXd::Ones(model.nq), Eigen::VectorXd::Ones(model.nq)));
    vs.push_back(Eigen::VectorXd::Random(model.nv));
  }
  const int R = argc > 2 ? atoi(argv[2]) : 100000;
  double best = 1e9;
  for (int rep = 0; rep < 5; rep++)
    best = std::min(best, timeit([&](int i) { computeCoriolisMatrix(model, data, qs[i % N], vs[i % N]); }, R));
  std::cout << argv[1] << " nq=" << model.nq << " nv=" << model.nv << "  coriolis_us=" << best << std::endl;
}
