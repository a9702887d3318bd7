"""The controller protocol and the helpers every controller shares.

A controller is built once for a robot (the *model* it believes in; the simulator may integrate a
different, "true" robot), then called at its own rate by the simulator::

    controller.reset(q0, v0)                       # once, before the run
    controller.compute(t, q, v, wrench, out_tau)   # every control step, writes out_tau [N m]

``wrench`` is the measured 6-vector ``h = [f; mu]`` [N, N m] that the tool exerts *on the
environment*, expressed in the world frame at the tool point (thesis eq. 2.37); the robot feels
``-h``, i.e. the joint torque ``-J^T h``. :func:`wrench_to_joint_torque` is the one place where a
controller maps a wrench to joint torques (the simulated plant gives ``-h`` to ABA as the external
force on the tool's joint instead: the same dynamics, without a Jacobian per integration stage).

Each controller owns its own ``pin.Data`` (so it never clobbers the simulator's), preallocates its
work arrays, and exposes what the log should record: ``reference_position`` (the desired tool
position [m], NaN when the controller has none) and ``monitor`` values named by
``monitor_names`` (for example ``sigma_min``, the smallest singular value of the Jacobian).

The parameters of a shipped controller (its gains, reference, options: the names in its class's
``parameters``) are fixed at construction: they are validated there and the compiled law is built
from them, so assigning one afterwards raises :class:`~pa10ctl.errors.InputError` and the gain
arrays (and the arrays of its trajectory) are read-only; build a new controller instead. The
model is followed instead: a ``pin.Model`` changed in place (``robot.model.gravity``, inertias,
armature, ...) is what the Python law reads at its next step, and the native model copies it
again before its next step (see :mod:`pa10ctl.native`), so the compiled law and the Python law
never differ.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from pa10ctl.errors import InputError
from pa10ctl.model import Robot
from pa10ctl.native import check_step_arrays, check_step_time

__all__ = ["Controller", "apply_gain", "gain_diagonal", "gain_matrix", "wrench_to_joint_torque"]

Array = npt.NDArray[np.float64]


def gain_matrix(value: object, n: int, name: str, allow_zero: bool = False) -> Array:
    """A gain given as a scalar, a vector (diagonal) or an (n, n) matrix, as an (n, n) array.

    Args:
        value: the gain (units depend on the gain: [1/s^2] for K_P in the acceleration-level
            laws, [N/m] for an impedance stiffness, ...).
        n: size.
        name: argument name for error messages.
        allow_zero: accept a positive semidefinite gain (else positive definite is required).

    Raises:
        InputError: wrong shape, non-finite, not symmetric or not positive (semi)definite.
    """
    arr = np.array(value, dtype=float)
    if arr.ndim == 0:
        arr = arr * np.eye(n)
    elif arr.shape == (n,):
        arr = np.diag(arr)
    if arr.shape != (n, n):
        raise InputError(name, f"a scalar, {n} diagonal values or a {n}x{n} matrix",
                         f"shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError(name, "finite numbers", arr.tolist())
    if not np.allclose(arr, arr.T, rtol=1e-12, atol=1e-12):
        raise InputError(name, "a symmetric matrix", arr.tolist())
    eig = np.linalg.eigvalsh(arr)
    if (eig.min() < 0.0) if allow_zero else (eig.min() <= 0.0):
        kind = "positive semidefinite" if allow_zero else "positive definite"
        raise InputError(name, f"a {kind} gain", f"smallest eigenvalue {eig.min():.6g}")
    return arr


def gain_diagonal(gain: Array) -> Array | None:
    """The diagonal of a gain matrix when it is diagonal (a scalar or vector gain), else None.

    A diagonal gain is applied per step as ``np.multiply(k, x, out=...)`` instead of an (n, n)
    matrix product: the same numbers (the off-diagonal zeros add nothing), at a fraction of the
    cost.
    """
    diag = np.diag(gain).copy()
    return diag if np.array_equal(gain, np.diag(diag)) else None


def apply_gain(gain: Array, diagonal: Array | None, x: Array, out: Array) -> None:
    """``out = K x`` with ``K = gain`` (``diagonal``: its diagonal from :func:`gain_diagonal`)."""
    if diagonal is not None:
        np.multiply(diagonal, x, out=out)
    else:
        np.dot(gain, x, out=out)


def wrench_to_joint_torque(jacobian: Array, wrench: Array, out: Array) -> None:
    """``out = J^T h``: the joint torque that makes the tool exert ``h`` (thesis eq. 3.10).

    The plant of thesis eq. 2.37 feels ``-J^T h``; the force-compensating impedance law
    (eq. 2.48) adds ``+J^T h``.

    Args:
        jacobian: (6, nv) geometric Jacobian at the tool point, world-aligned (linear first).
        wrench: h [N, N m], the wrench the tool exerts on the environment, world frame.
        out: (nv,) array written in place [N m].
    """
    np.dot(jacobian.T, wrench, out=out)


_LOGGED = ("monitor", "reference_position", "reference_velocity", "reference_q", "reference_v")


def check_joint_trajectory(trajectory: object, robot: Robot) -> None:
    """A joint trajectory must have one entry per configuration coordinate of ``robot``.

    Raises:
        InputError: naming the sizes (a trajectory built for another robot).
    """
    size = getattr(trajectory, "size", None)
    if size != robot.nq:
        raise InputError("trajectory", f"a joint trajectory of {robot.nq} joints for robot "
                         f"'{robot.name}' ({', '.join(robot.joint_names)})",
                         f"{size} joints")


class Controller(ABC):
    """Base class of all controllers.

    Args:
        robot: the model the controller uses (may differ from the simulated robot).

    Attributes:
        robot: that model; ``model`` and ``data`` are its Pinocchio model and a private data.
        reference_position: desired tool position [m] at the last step (NaN if none);
            reference_velocity: its rate [m/s].
        reference_q, reference_v: joint reference [rad, rad/s] (NaN if none).
        monitor_names: names of the values in ``monitor`` (logged by the simulator).
        monitor: values updated by :meth:`compute` (e.g. ``sigma_min``).
    """

    monitor_names: tuple[str, ...] = ()
    #: the attributes the law is built from, fixed at construction (see the module docstring)
    parameters: tuple[str, ...] = ("robot", "model")
    _native: Any = None  # the native twin (see _native_twin); None: the Python law
    _source: Any = None  # the native model's NativeSource (pa10ctl.native), kept in sync
    _fixed = False  # True once a shipped controller is built: its parameters are fixed

    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        self.model = robot.model
        self.data = robot.model.createData()
        self.nq = int(robot.model.nq)
        self.nv = int(robot.model.nv)
        self.reference_position = np.full(3, np.nan)
        self.reference_velocity = np.full(3, np.nan)
        self.reference_q = np.full(self.nq, np.nan)
        self.reference_v = np.full(self.nv, np.nan)
        self.monitor = np.zeros(len(self.monitor_names))
        # continuous joints or quaternions: each step's q is checked by robot.check_q too
        self._unit_q = bool(robot.unit_blocks())

    def __setattr__(self, name: str, value: object) -> None:
        """Refuse to change a parameter of a built shipped controller (module docstring)."""
        if self._fixed and name in self.parameters:
            raise InputError(f"{type(self).__name__}.{name}",
                             "a new controller built with the new value (the parameters are "
                             "validated at construction and the compiled law is built from "
                             "them)", "an assignment after construction")
        super().__setattr__(name, value)

    @property
    def native(self) -> bool:
        """True when :meth:`compute` runs the compiled law (see :mod:`pa10ctl.native`)."""
        return self._native is not None

    def _attach_native(self) -> None:
        """Build the native twin (shipped classes only) and let the log read its values."""
        from pa10ctl import native

        if "_native_law" not in vars(type(self)):  # a user's subclass may override the Python
            return                                 # law, so only a shipped class gets a twin
        self._fix_parameters()
        if not native.available() or native.unsupported_joints(self.model):
            return
        try:
            twin = self._native_twin()
        except InputError:  # not representable natively: the Python law runs
            return
        if twin is None:
            return
        self._python_views = {name: getattr(self, name) for name in _LOGGED}
        self._native = twin
        self._source = native.native_source(self.robot)
        for name in _LOGGED:
            setattr(self, name, getattr(twin, name))

    def _fix_parameters(self) -> None:
        """Make the parameters' arrays read-only (the trajectory's too: the compiled law holds
        a copy of its points) and refuse their assignment from now on."""
        for name in self.parameters:
            value = getattr(self, name, None)
            if name == "trajectory" and value is not None:
                arrays = list(vars(value).values())
            else:
                arrays = [value]
            for array in arrays:
                if isinstance(array, np.ndarray):
                    array.flags.writeable = False
        self._fixed = True

    def _native_step(self, t: float, q: Array, v: Array, wrench: Array, out: Array) -> None:
        """The compiled step, on a native model equal to ``self.model`` now (its values copied
        in again if the model changed in place)."""
        check_step_time(t)
        self._source.sync()
        if self._unit_q:
            self.robot.check_q(q)
        self._native.compute(t, q, v, wrench, out)

    def _check_step(self, t: float, q: Array, v: Array, wrench: Array, out: Array) -> None:
        """The time and arrays of a Python step follow the native step's rule
        (:func:`pa10ctl.native.check_step_time`, :func:`pa10ctl.native.check_step_arrays`); on
        a robot with continuous joints, ``q`` follows :meth:`~pa10ctl.model.Robot.check_q`
        (unit pairs) at every step, native or not."""
        check_step_time(t)
        check_step_arrays(self.nq, self.nv, q, v, wrench, out)
        if self._unit_q:
            self.robot.check_q(q)

    def _native_twin(self) -> Any:
        """The compiled law of a shipped controller, built by the ``_native_law`` its class
        defines (None: this class has none, or the core cannot represent its reference)."""
        return None

    def python_oracle(self) -> Controller:
        """Switch this controller to its Python law (the test oracle of the native one).

        Returns:
            the controller itself.
        """
        if self._native is not None:
            for name, array in self._python_views.items():
                setattr(self, name, array)
            self._native = None
        return self

    def reset(self, q: Array, v: Array) -> None:
        """Reset internal states (filters, integrators) before a run starting at ``(q, v)``;
        a native twin's model takes the model's current values first."""
        if self._native is not None:
            self._source.sync()
            self._native.reset(q, v)

    @abstractmethod
    def compute(self, t: float, q: Array, v: Array, wrench: Array, out: Array) -> None:
        """Write the joint torque command [N m] for time ``t`` [s] into ``out`` (size nv).

        Args:
            t: time [s].
            q: configuration (size nq); trusted (validated by the caller).
            v: joint velocity (size nv).
            wrench: measured tool wrench h [N, N m] (see the module docstring).
            out: preallocated torque array (size nv), written in place.
        """

    def difference(self, q: Array, q_des: Array, out: Array) -> None:
        """``out = q_des - q`` on the configuration manifold (size nv)."""
        if self.nq == self.nv:
            np.subtract(q_des, q, out=out)
        else:
            out[:] = pin.difference(self.model, q, q_des)
