// pa10ctl native core: the errors. Singular (a control law met a point where it is undefined:
// pa10ctl.errors.SingularityError) and the argument checks of the bindings and constructors,
// which raise pa10ctl.errors.InputError(argument, expected, received).

#pragma once

#include <stdexcept>
#include <string>

#include <Eigen/Core>

#include <nanobind/nanobind.h>
#include <nanobind/stl/string.h>

#include <Python.h>

namespace nb = nanobind;

namespace pa10ctl {

// A control law met a point where it is undefined (raised as pa10ctl.errors.SingularityError).
struct Singular : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A refused argument: raises pa10ctl.errors.InputError(argument, expected, received) (the
// package's one error for bad input) from the binding that was handed it.
[[noreturn]] inline void refuse(const std::string& argument, const std::string& expected,
                                const std::string& received) {
  nb::object error = nb::module_::import_("pa10ctl.errors")
                         .attr("InputError")(argument, expected, received);
  PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(error.ptr())), error.ptr());
  throw nb::python_error();
}

// `value` must have `expected` entries (`what`: what they are, for the message).
inline void check_size(const std::string& argument, Eigen::Index size, Eigen::Index expected,
                       const std::string& what) {
  if (size != expected)
    refuse(argument, "a vector of " + std::to_string(expected) + " " + what,
           "size " + std::to_string(size));
}

// `m` must be rows x cols.
template <typename M>
inline void check_shape(const std::string& argument, const M& m, Eigen::Index rows,
                        Eigen::Index cols) {
  if (m.rows() != rows || m.cols() != cols)
    refuse(argument, "a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix",
           "shape (" + std::to_string(m.rows()) + ", " + std::to_string(m.cols()) + ")");
}

// A time law code of pa10ctl.native.law_code.
inline void check_law(int law) {
  if (law < 0 || law > 2) refuse("law", "0 (linear), 1 (cubic) or 2 (quintic)", std::to_string(law));
}

// 0 <= index < count.
inline void check_index(const std::string& argument, long long index, long long count) {
  if (index < 0 || index >= count)
    refuse(argument, "an index from 0 to " + std::to_string(count - 1),
           std::to_string(index));
}

}  // namespace pa10ctl
