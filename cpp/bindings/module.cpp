#include <pybind11/pybind11.h>

#include "pyoptc/errors.hpp"

namespace py = pybind11;

namespace pyoptc::bind {
void expose_model(py::module_& m);
void expose_algorithms(py::module_& m);
void expose_simulation(py::module_& m);
void expose_pickle(py::module_& m);
void expose_analysis(py::module_& m);
void expose_derivatives(py::module_& m);
void expose_contact(py::module_& m);
void expose_motion(py::module_& m);
void expose_optimization(py::module_& m);
}  // namespace pyoptc::bind

PYBIND11_MODULE(_core, m) {
  m.doc() = "pyoptc C++ core: kinematic-tree model and rigid-body dynamics algorithms.";
  py::register_exception<pyoptc::ModelError>(m, "URDFError", PyExc_ValueError);
  pyoptc::bind::expose_model(m);
  pyoptc::bind::expose_algorithms(m);
  pyoptc::bind::expose_simulation(m);
  pyoptc::bind::expose_pickle(m);
  pyoptc::bind::expose_analysis(m);
  pyoptc::bind::expose_derivatives(m);
  pyoptc::bind::expose_contact(m);
  pyoptc::bind::expose_motion(m);
  pyoptc::bind::expose_optimization(m);
}
