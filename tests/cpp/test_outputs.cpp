// Matrix outputs (outputs.hpp): set_zero on a contiguous view and on a block of a larger matrix.
#include <doctest/doctest.h>

#include "pyoptc/outputs.hpp"

using namespace pyoptc;

TEST_CASE("set_zero clears exactly the view: a whole matrix, or a block with an outer stride") {
  Eigen::MatrixXd A = Eigen::MatrixXd::Constant(5, 4, 7.0);
  set_zero(A);
  CHECK(A.norm() == 0.0);
  A.setConstant(7.0);
  set_zero(A.block(1, 1, 3, 2));  // outer stride 5: only the block
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 4; ++j) CHECK(A(i, j) == ((i >= 1 && i <= 3 && j >= 1 && j <= 2) ? 0.0 : 7.0));
}
