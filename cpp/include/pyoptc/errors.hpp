#pragma once
#include <stdexcept>
#include <string>

namespace pyoptc {

// Bad arguments (sizes, NaN, unknown names): ValueError in Python.
struct InvalidArgument : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// A URDF or model description that cannot describe a physical robot: pyoptc.URDFError.
struct ModelError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace pyoptc
