#include "arrays.hpp"

namespace pyoptc::bind {

Input to_input(const py::handle& x, const std::string& name, long n, bool allow_batch) {
  if (x.is_none()) throw InvalidArgument(name + " is None; expected an array of " + std::to_string(n) + " numbers");
  if (py::isinstance<py::str>(x) || py::isinstance<py::bytes>(x))
    throw InvalidArgument(name + " must be an array of numbers, got a string");
  Input in;
  in.name = name;
  in.n = n;
  // Fast path: a C-contiguous float64 ndarray is used as is (no conversion call).
  const auto& api = py::detail::npy_api::get();
  bool converted = false;
  if (api.PyArray_Check_(x.ptr())) {
    const auto* arr = py::detail::array_proxy(x.ptr());
    if (py::detail::array_descriptor_proxy(arr->descr)->type_num == api.NPY_DOUBLE_ &&
        (arr->flags & api.NPY_ARRAY_C_CONTIGUOUS_)) {
      in.array = py::reinterpret_borrow<Array>(x);
      converted = true;
    }
  }
  if (!converted) {
    Array array = Array::ensure(x);  // a null handle when x cannot be converted
    if (array) in.array = std::move(array), converted = true;
  }
  if (!converted) {
    PyErr_Clear();
    throw InvalidArgument(name + " must be an array of numbers (could not convert " +
                          std::string(py::str(py::type::of(x).attr("__name__"))) + " to float64)");
  }
  const auto shape = [&] {
    std::string s = "(";
    for (py::ssize_t d = 0; d < in.array.ndim(); ++d) s += (d ? ", " : "") + std::to_string(in.array.shape(d));
    return s + (in.array.ndim() == 1 ? ",)" : ")");
  };
  if (in.array.ndim() == 1 && in.array.shape(0) == n) {
    in.batch = -1;
  } else if (allow_batch && in.array.ndim() == 2 && in.array.shape(1) == n) {
    in.batch = in.array.shape(0);
  } else {
    const std::string n_ = std::to_string(n);
    throw InvalidArgument(name + " has shape " + shape() + ", expected (" + n_ + ",)" +
                          (allow_batch ? " or (N, " + n_ + ")" : ""));
  }
  const double* p = in.array.data();
  for (py::ssize_t k = 0; k < in.array.size(); ++k)
    if (!std::isfinite(p[k])) {
      const std::string where = in.batch < 0 ? "[" + std::to_string(k) + "]"
                                             : "[" + std::to_string(k / n) + ", " + std::to_string(k % n) + "]";
      throw InvalidArgument(name + " contains a non-finite value (" + std::to_string(p[k]) + " at " + name + where + ")");
    }
  return in;
}

long batch_size(std::initializer_list<const Input*> inputs) {
  long N = -1;
  std::string first;
  for (const Input* in : inputs) {
    if (in->batch < 0) continue;
    if (N >= 0 && in->batch != N)
      throw InvalidArgument("batched inputs disagree on N: " + first + " has " + std::to_string(N) + " rows, " +
                            in->name + " has " + std::to_string(in->batch));
    if (N < 0) N = in->batch, first = in->name;
  }
  return N;
}

void check_configuration(const Model& model, const Input& q) {
  if (!model.floating_base) return;
  const long N = q.batch < 0 ? 1 : q.batch;
  for (long i = 0; i < N; ++i)
    if (q.row(i).segment<4>(3).norm() < 1e-12)
      throw InvalidArgument("q: the base quaternion q[3:7] = [qx, qy, qz, qw] is zero" +
                            (q.batch < 0 ? std::string() : " in row " + std::to_string(i)));
}

Eigen::VectorXd to_vector(const py::handle& x, const std::string& name, long n) {
  return to_input(x, name, n, false).row(0);
}

Vec3 to_vec3(const py::handle& x, const std::string& name) { return to_vector(x, name, 3); }

Mat3 to_mat3(const py::handle& x, const std::string& name) {
  const Input in = to_input(x, name, 3, true);
  if (in.batch != 3) throw InvalidArgument(name + " must be a 3x3 matrix");
  Mat3 m;
  for (int r = 0; r < 3; ++r) m.row(r) = in.row(r).transpose();
  return m;
}

Eigen::Matrix4d to_mat4(const py::handle& x, const std::string& name) {
  const Input in = to_input(x, name, 4, true);
  if (in.batch != 4) throw InvalidArgument(name + " must be a 4x4 homogeneous transform");
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) m.row(r) = in.row(r).transpose();
  if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-12)
    throw InvalidArgument(name + ": the last row of a homogeneous transform must be [0, 0, 0, 1]");
  return m;
}

}  // namespace pyoptc::bind
