#pragma once
// The arguments of the dynamics calls f(model, q, v, x, fext) (rnea, aba and their derivatives),
// converted and checked once: q a configuration (nq), v and x (nv), 1-D or (N, .) batches; fext a
// dict of wrenches, each (6,) (the same for every row) or (N, 6) (one per row).
#include <utility>
#include <vector>

#include "arrays.hpp"
#include "pyoptc/data.hpp"

namespace pyoptc::bind {

// fext {link name: wrench [fx, fy, fz, tx, ty, tz] in that link's frame, (6,) or (N, 6)} (or None),
// converted and checked once; at(i) puts row i of every wrench on its body (data.fext).
struct ExternalForces {
  std::vector<std::pair<int, Input>> wrenches;  // (frame id, wrench)
  bool given = false;                           // false for None: the calls get nullptr

  ExternalForces(const Model& model, const py::object& fext);
  const Force* at(const Model& model, Data& data, long i) const;
};

struct StateArguments {
  const Model& model;
  Input q, v, x;
  ExternalForces external;
  long batch = -1;  // N, or -1 for single vectors (and wrenches)
  Workspace data;   // borrowed for this call (nested calls get their own)

  StateArguments(const Model& model_, const py::handle& q_, const py::handle& v_, const py::handle& x_,
                 const char* x_name, const py::object& fext_)
      : model(model_), q(to_input(q_, "q", model_.nq, true)), v(to_input(v_, "v", model_.nv, true)),
        x(to_input(x_, x_name, model_.nv, true)), external(model_, fext_), data(model_) {
    check_configuration(model, q);
    batch = batch_size(inputs());
  }

  // q, v, x and the wrenches (for the batch size, the output's overlap checks and an overflow's message)
  std::vector<const Input*> inputs() const {
    std::vector<const Input*> all = {&q, &v, &x};
    for (const auto& w : external.wrenches) all.push_back(&w.second);
    return all;
  }

  // The per-body external forces of row i (in data), or nullptr without fext.
  const Force* fext(long i) { return external.at(model, *data, i); }
};

}  // namespace pyoptc::bind
