// pa10ctl native core, bindings: the simulation. The environments (Environment.prescribed, wall,
// human), RunResult and run, the compiled loop, with its arguments and the log arrays it writes
// checked first.

#include <cstddef>
#include <memory>
#include <string>

#include "common.hpp"
#include "pa10ctl/controller.hpp"
#include "pa10ctl/environment.hpp"
#include "pa10ctl/loop.hpp"
#include "pa10ctl/references.hpp"

using namespace pa10ctl;

namespace {

// an environment of `kind`, its parameters set by `set`
template <typename F>
EnvironmentPtr make_environment(Environment::Kind kind, F&& set) {
  auto e = std::make_shared<Environment>();
  e->kind = kind;
  set(*e);
  return e;
}

// The log arrays of a run: `rows` rows of `width` values each (pa10ctl.simulation.SimLog).
template <typename T>
void check_log(const char* argument, const Out<T>& a, int rows, int width) {
  const auto expected = static_cast<std::size_t>(rows) * static_cast<std::size_t>(width);
  if (a.size() != expected)
    refuse(std::string("log.") + argument, std::to_string(expected) + " values (" +
           std::to_string(rows) + " rows of " + std::to_string(width) + ")",
           std::to_string(a.size()) + " values");
}

}  // namespace

void pa10ctl::expose_simulation(nb::module_& m) {
  nb::class_<Environment>(m, "Environment")
      .def_static("prescribed",
                  [](const Vec6& full, double t_start, double t_full) {
                    return make_environment(Environment::Prescribed, [&](Environment& e) {
                      e.full = full; e.t_start = t_start; e.t_full = t_full;
                    });
                  })
      .def_static("wall",
                  [](const Vec3& point, const Vec3& normal, double stiffness, double damping) {
                    return make_environment(Environment::Wall, [&](Environment& e) {
                      e.point = point; e.normal = normal; e.stiffness = stiffness;
                      e.damping = damping;
                    });
                  })
      .def_static("human",
                  [](CartesianLine goal, double stiffness, double damping) {
                    return make_environment(Environment::Human, [&](Environment& e) {
                      e.goal = goal; e.stiffness = stiffness; e.damping = damping;
                    });
                  })
      .def("wrench", [](Environment& e, double t, const Vec3& p, const Vec3& pdot) {
        Vec6 h;
        e.wrench(t, p, pdot, h);
        return h;
      });

  nb::class_<RunResult>(m, "RunResult")
      .def_ro("status", &RunResult::status)
      .def_ro("step", &RunResult::step)
      .def_ro("joint", &RunResult::joint)
      .def_ro("rows", &RunResult::rows)
      .def_ro("time", &RunResult::time)
      .def_ro("kinetic_energy", &RunResult::kinetic_energy)
      .def_ro("message", &RunResult::message)
      .def_ro("wrench_measured", &RunResult::wrench_measured);

  m.def("run",
        [](const NativeModel& robot, Controller* controller, EnvironmentPtr environment,
           int frame, const Vec& q0, const Vec& v0, int n_ctrl, int sub, double dt,
           double control_dt, bool rk4, bool has_sensor, const RowMat& noise, bool has_filter,
           double filter_a, bool saturate, const Vec& limits, double max_kinetic_energy,
           Out<double> t, Out<double> q, Out<double> v, Out<double> q_des, Out<double> v_des,
           Out<double> tau, Out<double> tau_command, Out<double> tool_position,
           Out<double> tool_position_des, Out<double> tool_velocity,
           Out<double> tool_velocity_des, Out<double> tool_rotation, Out<double> wrench,
           Out<double> wrench_measured, Out<double> energy, Out<double> monitor,
           Out<bool> saturated, nb::object progress, int check_every) {
          const Model& md = robot.model;
          const int nq = md.nq, nv = md.nv;
          if (controller != nullptr && (controller->nq != nq || controller->nv != nv))
            refuse("controller", "a controller of a robot with nq = " + std::to_string(nq) +
                   ", nv = " + std::to_string(nv), "nq = " + std::to_string(controller->nq) +
                   ", nv = " + std::to_string(controller->nv));
          check_index("frame", frame, md.nframes);
          check_state(md, q0, v0);
          if (n_ctrl < 0) refuse("n_ctrl", "a number of control steps >= 0", std::to_string(n_ctrl));
          if (sub < 1) refuse("sub", "integration steps per control step >= 1", std::to_string(sub));
          const int rows = n_ctrl + 1;
          if (has_sensor) check_shape("noise", noise, rows, 6);
          if (saturate) check_size("limits", limits.size(), nv, "torque limits (nv)");
          const int n_monitor = controller ? static_cast<int>(controller->monitor.size()) : 0;
          check_log("t", t, rows, 1);
          check_log("q", q, rows, nq);
          check_log("v", v, rows, nv);
          check_log("q_des", q_des, rows, nq);
          check_log("v_des", v_des, rows, nv);
          check_log("tau", tau, rows, nv);
          check_log("tau_command", tau_command, rows, nv);
          check_log("tool_position", tool_position, rows, 3);
          check_log("tool_position_des", tool_position_des, rows, 3);
          check_log("tool_velocity", tool_velocity, rows, 3);
          check_log("tool_velocity_des", tool_velocity_des, rows, 3);
          check_log("tool_rotation", tool_rotation, rows, 9);
          check_log("wrench", wrench, rows, 6);
          check_log("wrench_measured", wrench_measured, rows, 6);
          check_log("energy", energy, rows, 1);
          if (controller != nullptr) check_log("monitor", monitor, rows, n_monitor);
          check_log("saturated", saturated, rows, nv);
          Log log{t, q, v, q_des, v_des, tau, tau_command, tool_position, tool_position_des,
                  tool_velocity, tool_velocity_des, tool_rotation, wrench, wrench_measured,
                  energy, monitor, saturated};
          return run(robot, controller, environment, frame, q0, v0, n_ctrl, sub, dt,
                     control_dt, rk4, has_sensor, noise, has_filter, filter_a, saturate, limits,
                     max_kinetic_energy, log, progress, check_every);
        },
        "robot"_a, "controller"_a.none(), "environment"_a.none(), "frame"_a, "q0"_a, "v0"_a,
        "n_ctrl"_a, "sub"_a, "dt"_a, "control_dt"_a, "rk4"_a, "has_sensor"_a, "noise"_a,
        "has_filter"_a, "filter_a"_a, "saturate"_a, "limits"_a, "max_kinetic_energy"_a, "t"_a,
        "q"_a, "v"_a, "q_des"_a, "v_des"_a, "tau"_a, "tau_command"_a, "tool_position"_a,
        "tool_position_des"_a, "tool_velocity"_a, "tool_velocity_des"_a, "tool_rotation"_a,
        "wrench"_a, "wrench_measured"_a, "energy"_a, "monitor"_a, "saturated"_a,
        "progress"_a.none(), "check_every"_a);
}
