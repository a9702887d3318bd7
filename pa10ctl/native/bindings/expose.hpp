// pa10ctl native core, bindings: the expose_* function of each bindings/expose-*.cpp, called in
// this order by NB_MODULE in module.cpp (a class after its base).

#pragma once

#include <nanobind/nanobind.h>

namespace pa10ctl {

void expose_model(nanobind::module_& m);        // Model
void expose_references(nanobind::module_& m);   // time_law, JointReference, CartesianLine
void expose_controllers(nanobind::module_& m);  // Controller, the joint- and task-space laws
void expose_bench(nanobind::module_& m);        // time_step, time_floor, time_rnea, time_aba
void expose_simulation(nanobind::module_& m);   // Environment, RunResult, run

}  // namespace pa10ctl
