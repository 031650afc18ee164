#pragma once
// The arguments of the dynamics calls f(model, q, v, x, fext) (rnea, aba and their derivatives),
// converted and checked once: q a configuration (nq), v and x (nv), 1-D or (N, .) batches.
#include "arrays.hpp"
#include "pyoptc/data.hpp"

namespace pyoptc::bind {

struct StateArguments {
  Input q, v, x;
  long batch = -1;         // N, or -1 for single vectors
  Workspace data;          // borrowed for this call (nested calls get their own)
  const Force* fext;       // per-body forces in data, or nullptr

  StateArguments(const Model& model, const py::handle& q_, const py::handle& v_, const py::handle& x_,
                 const char* x_name, const py::object& fext_)
      : q(to_input(q_, "q", model.nq, true)), v(to_input(v_, "v", model.nv, true)),
        x(to_input(x_, x_name, model.nv, true)), data(model) {
    check_configuration(model, q);
    batch = batch_size({&q, &v, &x});
    fext = external_forces(model, *data, fext_);
  }
};

}  // namespace pyoptc::bind
