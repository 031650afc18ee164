// C++ timing reference for Pinocchio's computeRNEADerivatives and computeABADerivatives (best of
// 5 rounds, microseconds per call, 1000 random states cycled), after ../shared/bench/pin_bench.cpp.
// The model comes as Pinocchio's text serialization (see benchmarks/bench_derivatives.py).
#include <pinocchio/multibody.hpp>

#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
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
  std::vector<Eigen::VectorXd> qs, vs, as;
  for (int i = 0; i < N; i++) {
    qs.push_back(randomConfiguration(model, -Eigen::VectorXd::Ones(model.nq), Eigen::VectorXd::Ones(model.nq)));
    vs.push_back(Eigen::VectorXd::Random(model.nv));
    as.push_back(Eigen::VectorXd::Random(model.nv));
  }
  const int R = argc > 2 ? atoi(argv[2]) : 100000;
  double rnea_d = 1e9, aba_d = 1e9;
  for (int rep = 0; rep < 5; rep++) {
    rnea_d = std::min(rnea_d, timeit([&](int i) { computeRNEADerivatives(model, data, qs[i % N], vs[i % N], as[i % N]); }, R));
    aba_d = std::min(aba_d, timeit([&](int i) { computeABADerivatives(model, data, qs[i % N], vs[i % N], as[i % N]); }, R));
  }
  std::cout << argv[1] << " nq=" << model.nq << " nv=" << model.nv << "  rnea_derivatives_us=" << rnea_d
            << " aba_derivatives_us=" << aba_d << std::endl;
}
