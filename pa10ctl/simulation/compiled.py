"""The compiled simulation loop (:mod:`pa10ctl.native`) behind :func:`pa10ctl.simulation.simulate`.

``simulate`` validates every argument, allocates the log and resets the controller and the sensor,
then hands the run to the compiled loop when everything in it is shipped code:

* the controller is None (a passive arm) or a shipped controller with its native twin
  (:attr:`~pa10ctl.control.base.Controller.native`);
* the environment is None, or one of :mod:`pa10ctl.simulation.environment`: ``NoContact``,
  ``PrescribedForce``, ``ElasticWall``, or a ``HumanPartner`` with a constant stiffness and a
  :class:`~pa10ctl.trajectory.CartesianLine` goal;
* the sensor is None or a :class:`~pa10ctl.simulation.environment.ForceSensor`.

Otherwise (a user's own controller, environment or sensor) the Python loop runs, with the same
numbers. The compiled loop makes the same operations in the same order as the Python one (sample,
control, saturation, log, divergence checks, ``sub`` integration steps with the torque held) and
writes straight into the log's arrays. The sensor noise is drawn in Python from the sensor's own
NumPy generator before the run (one ``standard_normal`` row of 6 per control step, the stream the
Python loop draws step by step), so both paths see the same noise. The native models of the plant
and of the controller are brought to the Python models' current values first
(:func:`pa10ctl.native.native_model`, ``NativeSource.sync``), and a model changed during the run
(by the progress callback, the only user code that runs then) stops it with an InputError.
Ctrl-C is checked every ``check_every`` control steps and raises ``KeyboardInterrupt`` as in the
Python loop.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from pa10ctl.errors import ControllerFailed, InputError, SimulationDiverged, SingularityError
from pa10ctl.native import available, core, native_model, native_source, unsupported_joints
from pa10ctl.native.twins import cartesian_line
from pa10ctl.simulation.environment import (
    ElasticWall,
    ForceSensor,
    HumanPartner,
    NoContact,
    PrescribedForce,
)

__all__ = ["native_environment", "run", "supported"]

#: control steps between two checks for Ctrl-C in the compiled loop
CHECK_EVERY = 200


def native_environment(environment: Any) -> tuple[bool, Any]:
    """``(representable, native environment or None)`` for a simulator environment."""
    c = core()
    kind = type(environment)
    if environment is None:
        return True, None
    if kind is NoContact:
        return True, c.Environment.prescribed(np.zeros(6), 0.0, 1.0)
    if kind is PrescribedForce:
        return True, c.Environment.prescribed(environment.full, environment.t_start,
                                              environment.t_full)
    if kind is ElasticWall:
        return True, c.Environment.wall(environment.point, environment.normal,
                                        environment.stiffness, environment.damping)
    if kind is HumanPartner and environment.stiffness_constant is not None:
        goal = cartesian_line(environment.goal)
        if goal is not None:
            return True, c.Environment.human(goal, environment.stiffness_constant,
                                             environment.damping)
    return False, None


def supported(robot: Any, controller: Any, environment: Any, sensor: Any) -> bool:
    """True when the run can go through the compiled loop (see the module docstring)."""
    if not available() or unsupported_joints(robot.model):
        return False
    if controller is not None and not controller.native:
        return False
    if sensor is not None and type(sensor) is not ForceSensor:
        return False
    return native_environment(environment)[0]


def _guarded(progress: Callable[[float], None] | None,
             sources: list[Any]) -> Callable[[float], None] | None:
    """``progress``, refusing a model changed while the compiled run holds its copy (a progress
    callback is the one user code that runs during it)."""
    if progress is None:
        return None

    def call(fraction: float) -> None:
        progress(fraction)
        if any(source.changed() for source in sources):
            raise InputError("robot.model", "the same values for the whole of a compiled run "
                             "(change the model between runs)",
                             "a model changed by the progress callback")

    return call


def run(robot: Any, controller: Any, environment: Any, sensor: Any, q: Any, v: Any,
        n_ctrl: int, sub: int, dt: float, control_dt: float, integrator: str,
        limits: Any, max_kinetic_energy: float, progress: Callable[[float], None] | None,
        log: Any, diverged: Callable[[int, float, int | None, str, int], SimulationDiverged],
        ) -> Any:
    """Run the compiled loop into ``log`` (allocated by ``simulate``); returns ``log``.

    Raises:
        SimulationDiverged: as the Python loop (``diverged`` builds it, with the log so far).
        ControllerFailed: the controller's law failed (a singular ZYZ rate matrix).
    """
    rows = n_ctrl + 1
    has_sensor = sensor is not None
    noise = np.zeros((rows, 6))
    has_filter = False
    filter_a = 0.0
    if sensor is not None:
        if np.any(sensor.noise_std > 0.0):
            noise = sensor.noise_std * sensor._rng.standard_normal((rows, 6))
        if sensor.cutoff is not None:
            has_filter = True
            filter_a = control_dt / (control_dt + 1.0 / (2.0 * np.pi * sensor.cutoff))
    env = native_environment(environment)[1]
    nat = controller._native if controller is not None else None
    sources = [native_source(robot)]
    if nat is not None:
        controller._source.sync()  # the controller's native model equals its model now
        sources.append(controller._source)
    saturate = limits is not None
    lim = np.asarray(limits, dtype=float) if saturate else np.zeros(robot.nv)
    result = core().run(
        native_model(robot), nat, env, int(robot.tool_frame_id), np.array(q, dtype=float),
        np.array(v, dtype=float), n_ctrl, sub, dt, control_dt, integrator == "rk4", has_sensor,
        noise, has_filter, filter_a, saturate, lim, float(max_kinetic_energy), log.t, log.q,
        log.v, log.q_des, log.v_des, log.tau, log.tau_command, log.tool_position,
        log.tool_position_des, log.tool_velocity, log.tool_velocity_des, log.tool_rotation,
        log.wrench, log.wrench_measured, log.energy, log.monitor, log.saturated,
        _guarded(progress, sources), CHECK_EVERY)
    status = result.status
    if status == 0:
        return log
    k, t, rows_done = result.step, result.time, result.rows
    joint = None if result.joint < 0 else int(result.joint)
    if status == 1:
        raise diverged(k, t, None, "the force sensor returned a non-finite wrench "
                       f"{np.array(result.wrench_measured).tolist()} (sensor fault); the torque "
                       "was not computed", rows_done)
    if status == 2:
        cause = SingularityError("the ZYZ rate matrix T(phi)", 0.0, 1e-12,
                                 "theta = 0 or pi; use orientation='log'")
        raise ControllerFailed(k, t, type(controller).__name__,
                               f"{type(cause).__name__}: {cause}", log.head(rows_done)) from cause
    if status == 3:
        raise diverged(k, t, joint, "the controller returned a non-finite torque", rows_done)
    if status == 4:
        ke = result.kinetic_energy
        raise diverged(k, t, joint,
                       f"kinetic energy {ke:.3g} J exceeds {max_kinetic_energy:.3g} J", rows_done)
    raise diverged(k, t, joint, "the state became non-finite", rows_done)
