// pa10ctl native core, bindings: the module pa10ctl.native._core. Its docstring, the translation
// of Singular to ArithmeticError, and the expose_* function of each concept (expose.hpp).

#include <exception>

#include <nanobind/nanobind.h>

#include <Python.h>

#include "expose.hpp"
#include "pa10ctl/errors.hpp"

using namespace pa10ctl;

NB_MODULE(_core, m) {
  m.doc() = "pa10ctl native core: control laws and simulation loop on Pinocchio";
  nb::register_exception_translator([](const std::exception_ptr& p, void*) {
    try {
      std::rethrow_exception(p);
    } catch (const Singular& e) {
      PyErr_SetString(PyExc_ArithmeticError, e.what());
    }
  });

  expose_model(m);
  expose_references(m);
  expose_controllers(m);
  expose_bench(m);
  expose_simulation(m);
}
