#include "arrays.hpp"

#include <cstdio>

namespace pyoptc::bind {

namespace {

// What a dtype kind holds when it is not a real number (nullptr: convertible to float64).
const char* not_real(char kind) {
  switch (kind) {
    case 'c': return "complex numbers (the imaginary part would be dropped; pass x.real if that is meant)";
    case 'M': return "datetimes";
    case 'm': return "time deltas";
    case 'U': case 'S': return "strings";
    case 'V': return "structured records";
    default: return nullptr;
  }
}

// Native byte order, aligned, C-contiguous float64: the only layout read in place.
bool native_float64(const py::handle& array) {
  const auto& api = py::detail::npy_api::get();
  const auto* arr = py::detail::array_proxy(array.ptr());
  const auto* descr = py::detail::array_descriptor_proxy(arr->descr);
  const int need = api.NPY_ARRAY_C_CONTIGUOUS_ | api.NPY_ARRAY_ALIGNED_;
  const uint16_t probe = 1;
  const char native = *reinterpret_cast<const char*>(&probe) == 1 ? '<' : '>';
  return descr->type_num == api.NPY_DOUBLE_ && (arr->flags & need) == need &&
         (descr->byteorder == '=' || descr->byteorder == '|' || descr->byteorder == native);
}

}  // namespace

Input to_input(const py::handle& x, const std::string& name, long n, bool allow_batch) {
  if (x.is_none()) throw InvalidArgument(name + " is None; expected an array of " + std::to_string(n) + " numbers");
  if (py::isinstance<py::str>(x) || py::isinstance<py::bytes>(x))
    throw InvalidArgument(name + " must be an array of numbers, got a string");
  Input in;
  in.name = name;
  in.n = n;
  const auto& api = py::detail::npy_api::get();
  const auto cannot_convert = [&] {
    PyErr_Clear();
    return InvalidArgument(name + " must be an array of numbers (could not convert " +
                           std::string(py::str(py::type::of(x).attr("__name__"))) + " to float64)");
  };
  // Any input as an ndarray of its own dtype first, so that its kind can be checked.
  py::object array = api.PyArray_Check_(x.ptr())
                         ? py::reinterpret_borrow<py::object>(x)
                         : py::reinterpret_steal<py::object>(api.PyArray_FromAny_(x.ptr(), nullptr, 0, 0, 0, nullptr));
  if (!array) throw cannot_convert();
  const char kind = py::detail::array_descriptor_proxy(py::detail::array_proxy(array.ptr())->descr)->kind;
  if (const char* what = not_real(kind))
    throw InvalidArgument(name + " must be real numbers, got " + what);
  if (native_float64(array)) {
    in.array = py::reinterpret_borrow<Array>(array);  // used in place, no copy
  } else {
    // Byte-swapped, unaligned, strided or another dtype: a native, aligned, C-contiguous copy.
    const int flags = api.NPY_ARRAY_C_CONTIGUOUS_ | api.NPY_ARRAY_ALIGNED_ | api.NPY_ARRAY_FORCECAST_ |
                      api.NPY_ARRAY_ENSUREARRAY_;
    auto converted = py::reinterpret_steal<py::object>(
        api.PyArray_FromAny_(array.ptr(), py::dtype::of<double>().release().ptr(), 0, 0, flags, nullptr));
    if (!converted || !native_float64(converted)) throw cannot_convert();
    in.array = py::reinterpret_steal<Array>(converted.release());
  }
  const auto shape = [&] {
    std::string s = "(";
    for (py::ssize_t d = 0; d < in.array.ndim(); ++d) s += (d ? ", " : "") + std::to_string(in.array.shape(d));
    return s + (in.array.ndim() == 1 ? ",)" : ")");
  };
  if (in.array.ndim() == 0)
    throw InvalidArgument(name + " must be an array of " + std::to_string(n) + " numbers, got a single number");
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
  if (all_finite(p, in.array.size())) return in;
  for (py::ssize_t k = 0; k < in.array.size(); ++k)
    if (!std::isfinite(p[k])) {
      const std::string where = in.batch < 0 ? "[" + std::to_string(k) + "]"
                                             : "[" + std::to_string(k / n) + ", " + std::to_string(k % n) + "]";
      throw InvalidArgument(name + " contains a non-finite value (" + std::to_string(p[k]) + " at " + name + where + ")");
    }
  return in;
}

long batch_size(const std::vector<const Input*>& inputs) {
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
  const long N = q.batch < 0 ? 1 : q.batch;
  for (const int k : model.quaternion_q)
    for (long i = 0; i < N; ++i)
      if (q.row(i).segment<4>(k).stableNorm() < 1e-12) {  // stableNorm: no overflow for entries > 1e154
        const std::string which = model.floating_base && k == 3 ? "the base quaternion" : "a ball joint's quaternion";
        throw InvalidArgument("q: " + which + " q[" + std::to_string(k) + ":" + std::to_string(k + 4) +
                              "] = [qx, qy, qz, qw] is zero (norm below 1e-12)" +
                              (q.batch < 0 ? std::string() : " in row " + std::to_string(i)));
      }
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

namespace {

std::string shape_string(const py::ssize_t* shape, py::ssize_t ndim) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < ndim; ++d) s += (d ? ", " : "") + std::to_string(shape[d]);
  return s + (ndim == 1 ? ",)" : ")");
}

// Whether the byte ranges of two C-contiguous arrays overlap.
bool overlap(const py::array& a, const py::array& b) {
  const auto* pa = static_cast<const char*>(a.data());
  const auto* pb = static_cast<const char*>(b.data());
  return a.nbytes() > 0 && b.nbytes() > 0 && pa < pb + b.nbytes() && pb < pa + a.nbytes();
}

}  // namespace

void check_finite_result(const double* p, py::ssize_t size, long rows, const std::vector<const Input*>& inputs) {
  if (all_finite(p, size * rows)) return;
  long row = 0;
  while (all_finite(p + row * size, size)) ++row;
  std::string largest = "none";
  double magnitude = -1.0;
  for (const Input* in : inputs) {
    const auto x = in->row(row);
    for (long k = 0; k < in->n; ++k)
      if (std::abs(x[k]) > magnitude) {
        char value[32];
        std::snprintf(value, sizeof value, "%.6g", x[k]);
        magnitude = std::abs(x[k]), largest = in->name + "[" + std::to_string(k) + "] = " + value;
      }
  }
  throw InvalidArgument("the result" + (rows > 1 ? " of row " + std::to_string(row) : std::string()) +
                        " is not finite although every input is: the numbers overflow double precision. The largest "
                        "input entry is " + largest + "; give values of physical size (SI units)");
}

py::array_t<double> output(const py::handle& out, const std::vector<py::ssize_t>& shape, const std::string& name,
                           const std::vector<const Input*>& inputs, const std::vector<py::array_t<double>>& taken) {
  if (out.is_none()) return py::array_t<double>(shape);
  const std::string expected = shape_string(shape.data(), static_cast<py::ssize_t>(shape.size()));
  const auto& api = py::detail::npy_api::get();
  if (!api.PyArray_Check_(out.ptr()))
    throw InvalidArgument(name + " must be a numpy array of shape " + expected + " (np.empty" + expected + "), got " +
                          std::string(py::str(py::type::of(out).attr("__name__"))));
  const auto array = py::reinterpret_borrow<py::array>(out);
  const auto* descr = py::detail::array_descriptor_proxy(py::detail::array_proxy(array.ptr())->descr);
  if (descr->type_num != api.NPY_DOUBLE_)
    throw InvalidArgument(name + " has dtype " + std::string(py::str(array.dtype())) + ", expected float64");
  const std::vector<py::ssize_t> got(array.shape(), array.shape() + array.ndim());
  if (got != shape)
    throw InvalidArgument(name + " has shape " + shape_string(array.shape(), array.ndim()) + ", expected " + expected +
                          " (the result's shape)");
  if (!native_float64(array)) {
    const int c = api.NPY_ARRAY_C_CONTIGUOUS_;
    throw InvalidArgument(name + ((py::detail::array_proxy(array.ptr())->flags & c) != c
                                      ? " is not C-contiguous (a view with strides); pass np.empty" + expected
                                      : " is byte-swapped or unaligned; pass np.empty" + expected));
  }
  if (!array.writeable()) throw InvalidArgument(name + " is read-only (its WRITEABLE flag is off)");
  for (const Input* in : inputs)
    if (overlap(array, in->array))
      throw InvalidArgument(name + " shares memory with " + in->name +
                            ": it would be overwritten while it is read; pass a separate array");
  for (size_t j = 0; j < taken.size(); ++j)
    if (overlap(array, taken[j]))
      throw InvalidArgument(name + " shares memory with out[" + std::to_string(j) + "]; pass separate arrays");
  return py::reinterpret_borrow<py::array_t<double>>(out);
}

}  // namespace pyoptc::bind
