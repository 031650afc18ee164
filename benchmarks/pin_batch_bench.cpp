// C++ timing reference: Pinocchio doing the job of pyoptc's batched calls, each state's result written
// into its own slot of one batch output in memory: tau = rnea and a = aba as (B, nv), the full M of
// crba as (B, nv, nv) (Pinocchio fills M's upper triangle; the lower one is copied from it).
// Microseconds per state, the best of `rounds` batches into one reused output, as bench_core.py times
// pyoptc's batches of 200 states with out= (between two batches of an algorithm come one of each
// other algorithm; the output of crba, 4 MB on a 50-dof robot, outgrows the caches closest to the core).
// ../shared/bench/pin_bench.cpp times the same algorithms with one Data, its output always in the cache.
#include <pinocchio/multibody.hpp>

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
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
  const int B = argc > 2 ? atoi(argv[2]) : 200, rounds = argc > 3 ? atoi(argv[3]) : 12, nv = model.nv;
  std::vector<Eigen::VectorXd> qs, vs, as;
  for (int i = 0; i < B; i++) {
    qs.push_back(randomConfiguration(model, -Eigen::VectorXd::Ones(model.nq), Eigen::VectorXd::Ones(model.nq)));
    vs.push_back(Eigen::VectorXd::Random(model.nv));
    as.push_back(Eigen::VectorXd::Random(model.nv));
  }
  std::vector<double> tau(size_t(B) * nv), acc(size_t(B) * nv), M(size_t(B) * nv * nv);
  const auto batch = [&](auto f) { return timeit(f, B); };
  double best_r = 1e9, best_a = 1e9, best_c = 1e9;
  for (int r = 0; r < rounds; r++) {
    best_r = std::min(best_r, batch([&](int i) {
      Eigen::Map<Eigen::VectorXd>(&tau[size_t(i) * nv], nv) = rnea(model, data, qs[i], vs[i], as[i]);
    }));
    best_a = std::min(best_a, batch([&](int i) {
      Eigen::Map<Eigen::VectorXd>(&acc[size_t(i) * nv], nv) = aba(model, data, qs[i], vs[i], as[i], Convention::WORLD);
    }));
    best_c = std::min(best_c, batch([&](int i) {
      crba(model, data, qs[i], Convention::WORLD);
      Eigen::Map<Eigen::MatrixXd>(&M[size_t(i) * nv * nv], nv, nv) = data.M.selfadjointView<Eigen::Upper>();
    }));
  }
  std::cout << argv[1] << " nq=" << model.nq << " nv=" << nv << " batch=" << B << "  rnea_us=" << best_r
            << " aba_us=" << best_a << " crba_us=" << best_c << " (check " << tau[1] + acc[1] + M[1] << ")" << std::endl;
}
