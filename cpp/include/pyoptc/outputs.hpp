#pragma once
// Matrix outputs of the algorithms: views of the caller's memory (a numpy array, one matrix of a batch).
#include <Eigen/Core>

namespace pyoptc {

using OutMat = Eigen::Ref<Eigen::MatrixXd>;

// X = 0 as one fill when X's columns are contiguous. (Eigen zeroes a Ref with an outer stride column
// by column, each with an alignment prologue: a quarter of crba's time on a 50-dof tree.)
inline void set_zero(OutMat X) {
  if (X.outerStride() == X.rows())
    Eigen::Map<Eigen::VectorXd>(X.data(), X.size()).setZero();
  else
    X.setZero();
}

}  // namespace pyoptc
