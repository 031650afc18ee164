#pragma once
// Checked conversion of Python inputs to float64 arrays (the validation boundary).
#include <numeric>
#include <string>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "pyoptc/errors.hpp"
#include "pyoptc/kinematics.hpp"
#include "pyoptc/model.hpp"

namespace pyoptc {
struct Data;
}

namespace pyoptc::bind {

namespace py = pybind11;
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
using ModelPtr = std::shared_ptr<Model>;  // the holder of Model in Python (immutable: read-only API)

// A (n,) vector or an (N, n) batch of them; rows(i) gives row i (a 1-D input repeats).
struct Input {
  Array array = py::reinterpret_steal<Array>(py::handle());  // null (a default array_t allocates one)
  std::string name;
  long n = 0, batch = -1;  // batch = -1 for a single vector
  Eigen::Map<const Eigen::VectorXd> row(long i) const {
    const double* base = array.data();
    return {base + (batch < 0 ? 0 : i * n), n};
  }
};

Input to_input(const py::handle& x, const std::string& name, long n, bool allow_batch);

// Checks that 2-D inputs agree on N; returns N, or -1 when all are single vectors.
long batch_size(const std::vector<const Input*>& inputs);

// Floating-base q: the base quaternion must not be zero.
void check_configuration(const Model& model, const Input& q);

// Eigen vector from any array-like, exact size, finite.
Eigen::VectorXd to_vector(const py::handle& x, const std::string& name, long n);
Vec3 to_vec3(const py::handle& x, const std::string& name);
Mat3 to_mat3(const py::handle& x, const std::string& name);
Eigen::Matrix4d to_mat4(const py::handle& x, const std::string& name);

// "local", "world_aligned" (or Pinocchio's "local_world_aligned"), "world"; InvalidArgument otherwise.
Reference parse_reference(const std::string& s);

// The destination of a result of shape `shape`: a new array when `out` is None, else `out` itself,
// which must be a writeable, native float64, aligned, C-contiguous ndarray of exactly that shape
// that shares no memory with `inputs` nor `taken` (it is written with the GIL released while they
// are read). `name` names it in the errors ("out", "out[1]").
py::array_t<double> output(const py::handle& out, const std::vector<py::ssize_t>& shape, const std::string& name,
                           const std::vector<const Input*>& inputs, const std::vector<py::array_t<double>>& taken = {});

// Whether the n numbers at p are all finite, in one vectorized pass without a branch per entry: x - x
// is 0 for a finite x and NaN for an infinite or NaN one, and a sum of zeros stays 0 while a NaN
// propagates. (Eigen's allFinite tests entry by entry: 2.6x slower on a batch of mass matrices.)
inline bool all_finite(const double* p, py::ssize_t n) {
  const auto x = Eigen::Map<const Eigen::ArrayXd>(p, n);
  return (x - x).sum() == 0.0;
}

// Results of finite inputs are finite, unless the numbers overflow double precision (a velocity of
// 1e200 squared): then InvalidArgument naming the largest input entry of the first row whose result
// is not finite. p holds `rows` items of `size` entries (rows = 1 for a single call). One pass over
// the output, outside the algorithms' loops.
void check_finite_result(const double* p, py::ssize_t size, long rows, const std::vector<const Input*>& inputs);

// (N, *shape) for a batch, `shape` for a single item (N = -1).
inline std::vector<py::ssize_t> batch_shape(long N, std::vector<py::ssize_t> shape) {
  if (N >= 0) shape.insert(shape.begin(), N);
  return shape;
}

// Output of shape `shape` (or (N, *shape) for a batch, evaluated with the GIL released), written
// into `out` when it is not None (see output()); f(i, p) fills item i (C order) at p.
template <class F>
inline py::array_t<double> evaluate(long N, const std::vector<py::ssize_t>& shape, const py::handle& out,
                                    const std::vector<const Input*>& inputs, F&& f) {
  const auto size = std::accumulate(shape.begin(), shape.end(), py::ssize_t{1}, std::multiplies<>());
  py::array_t<double> result = output(out, batch_shape(N, shape), "out", inputs);
  double* p = result.mutable_data();
  if (N < 0) {
    f(0, p);
  } else {
    py::gil_scoped_release release;
    for (long i = 0; i < N; ++i) f(i, p + i * size);
  }
  check_finite_result(p, size, N < 0 ? 1 : N, inputs);
  return result;
}

}  // namespace pyoptc::bind
