// pa10ctl native core: the simulation loop (run), the fixed-step loop of
// pa10ctl.simulation.simulate: sample (kinematics, environment, sensor) -> control -> saturation
// -> log -> divergence check -> integrate the control period with the torque held (ZOH). Log:
// the NumPy arrays it writes; RunResult: where it stopped.

#pragma once

#include <algorithm>
#include <cmath>
#include <string>

#include "pinocchio/algorithm/energy.hpp"
#include "pinocchio/algorithm/frames.hpp"

#include <nanobind/ndarray.h>

#include <Python.h>

#include "pa10ctl/controller.hpp"
#include "pa10ctl/environment.hpp"
#include "pa10ctl/fwd.hpp"
#include "pa10ctl/model.hpp"
#include "pa10ctl/plant.hpp"

namespace pa10ctl {

// Where a run stopped (status 0: it ran to the end).
struct RunResult {
  int status = 0;  // 0 done, 1 sensor fault, 2 controller raised, 3 non-finite torque,
                   // 4 kinetic energy, 5 non-finite state
  int step = 0, joint = -1, rows = 0;
  double time = 0.0, kinetic_energy = 0.0;
  std::string message;
  Vec6 wrench_measured = Vec6::Zero();
};

template <typename T>
using Out = nb::ndarray<T, nb::c_contig, nb::device::cpu>;

struct Log {
  Out<double> t, q, v, q_des, v_des, tau, tau_command, tool_position, tool_position_des,
      tool_velocity, tool_velocity_des, tool_rotation, wrench, wrench_measured, energy, monitor;
  Out<bool> saturated;
};

inline int first_non_finite(const Vec& x) {
  for (Eigen::Index i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i])) return static_cast<int>(i);
  return -1;
}

// The fixed-step loop of pa10ctl.simulation.simulate, with the same order of operations:
// sample (kinematics, environment, sensor) -> control -> saturation -> log -> divergence check
// -> integrate the control period in `sub` steps of `dt` with the torque held (ZOH).
inline RunResult run(const NativeModel& robot, Controller* controller, EnvironmentPtr environment,
                     int frame, Vec q, Vec v, int n_ctrl, int sub, double dt, double control_dt,
                     bool rk4, bool has_sensor, const RowMat& noise, bool has_filter,
                     double filter_a, bool saturate, const Vec& limits,
                     double max_kinetic_energy, Log log, nb::object progress, int check_every) {
  const Model& m = robot.model;
  const int nq = m.nq, nv = m.nv;
  Environment* env = environment ? environment.get() : nullptr;
  Plant plant(m, frame, env);
  Data d_log(m);
  const auto fid = static_cast<pinocchio::FrameIndex>(frame);
  Vec tau_cmd = Vec::Zero(nv), tau = Vec::Zero(nv);
  Vec6 h = Vec6::Zero(), h_meas = Vec6::Zero(), y = Vec6::Zero();
  bool filter_started = false;
  const int n_monitor = controller ? static_cast<int>(controller->monitor.size()) : 0;
  const int every = std::max(1, n_ctrl / 100);
  RunResult r;
  double* const log_t = log.t.data();
  double *log_q = log.q.data(), *log_v = log.v.data(), *log_qd = log.q_des.data(),
         *log_vd = log.v_des.data(), *log_tau = log.tau.data(), *log_tc = log.tau_command.data(),
         *log_p = log.tool_position.data(), *log_pd = log.tool_position_des.data(),
         *log_vel = log.tool_velocity.data(), *log_veld = log.tool_velocity_des.data(),
         *log_R = log.tool_rotation.data(), *log_h = log.wrench.data(),
         *log_hm = log.wrench_measured.data(), *log_e = log.energy.data(),
         *log_mon = log.monitor.data();
  bool* log_sat = log.saturated.data();
  auto put = [](double* dst, const auto& x) {
    for (Eigen::Index i = 0; i < x.size(); ++i) dst[i] = x[i];
  };

  for (int k = 0; k <= n_ctrl; ++k) {
    const double t = k * control_dt;
    if (check_every > 0 && k % check_every == 0 && PyErr_CheckSignals() != 0)
      throw nb::python_error();  // Ctrl-C: KeyboardInterrupt, as in the Python loop
    // sample: kinematics, environment, sensor
    forward_kinematics(m, d_log, q, v);
    const SE3& oMf = pinocchio::updateFramePlacement(m, d_log, fid);
    const Vec3 vel = pinocchio::getFrameVelocity(m, d_log, fid, LWA).linear();
    if (env != nullptr) env->wrench(t, oMf.translation(), vel, h);
    if (has_sensor) {
      h_meas = h + noise.row(k).transpose();  // the noise stream is drawn in Python
      if (has_filter) {
        if (!filter_started) {
          y = h_meas;
          filter_started = true;
        } else {
          y += filter_a * (h_meas - y);  // first-order low-pass
        }
        h_meas = y;
      }
    } else {
      h_meas = h;
    }
    if (!std::isfinite(h_meas.sum())) {
      r.status = 1; r.step = k; r.time = t; r.rows = k; r.wrench_measured = h_meas;
      return r;
    }
    if (controller != nullptr) {
      try {
        controller->compute(t, q, v, h_meas, tau_cmd);
      } catch (const std::exception& exc) {
        r.status = 2; r.step = k; r.time = t; r.rows = k; r.message = exc.what();
        return r;
      }
    }
    if (!std::isfinite(tau_cmd.sum())) {
      r.status = 3; r.step = k; r.time = t; r.rows = k; r.joint = first_non_finite(tau_cmd);
      return r;
    }
    if (saturate) {
      tau = tau_cmd.cwiseMax(-limits).cwiseMin(limits);
      for (int i = 0; i < nv; ++i) log_sat[k * nv + i] = tau[i] != tau_cmd[i];
    } else {
      tau = tau_cmd;
    }
    log_t[k] = t;
    put(log_q + k * nq, q);
    put(log_v + k * nv, v);
    put(log_tau + k * nv, tau);
    put(log_tc + k * nv, tau_cmd);
    put(log_p + k * 3, oMf.translation());
    const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> R = oMf.rotation();
    put(log_R + k * 9, Eigen::Map<const Eigen::Matrix<double, 9, 1>>(R.data()));
    put(log_vel + k * 3, vel);
    if (controller != nullptr) {
      put(log_pd + k * 3, controller->reference_position);
      put(log_veld + k * 3, controller->reference_velocity);
      put(log_qd + k * nq, controller->reference_q);
      put(log_vd + k * nv, controller->reference_v);
      put(log_mon + k * n_monitor, controller->monitor);
    }
    put(log_h + k * 6, h);
    put(log_hm + k * 6, h_meas);
    // kinetic (rotors/armature included) + potential energy, on the kinematics sampled above
    log_e[k] = pinocchio::computeMechanicalEnergy(m, d_log);
    const double ke = d_log.kinetic_energy;
    if (ke > max_kinetic_energy) {
      Eigen::Index j;
      v.cwiseAbs().maxCoeff(&j);
      r.status = 4; r.step = k; r.time = t; r.rows = k + 1; r.joint = static_cast<int>(j);
      r.kinetic_energy = ke;
      return r;
    }
    if (!progress.is_none() && k % every == 0) progress(static_cast<double>(k) / n_ctrl);
    if (k == n_ctrl) break;
    for (int j = 0; j < sub; ++j) {
      if (rk4) plant.rk4(t + j * dt, dt, q, v, tau);
      else plant.euler(t + j * dt, dt, q, v, tau);
    }
    if (!std::isfinite(q.sum() + v.sum())) {
      int joint = first_non_finite(v);
      if (joint < 0 && nq == nv) joint = first_non_finite(q);
      r.status = 5; r.step = k + 1; r.time = t + control_dt; r.rows = k + 1; r.joint = joint;
      return r;
    }
  }
  r.rows = n_ctrl + 1;
  return r;
}

}  // namespace pa10ctl
