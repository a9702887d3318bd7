"""What the joint-space controllers share: the reference and the tracking errors.

A joint-space controller follows a joint trajectory (:class:`~pa10ctl.trajectory.JointPolynomial`,
:class:`~pa10ctl.trajectory.JointViaPoints`) or holds a constant configuration. Each step,
:meth:`JointSpaceController.track` evaluates the reference in place and writes the errors
``e = q_d - q`` [rad] (on the configuration manifold) and ``e' = qdot_d - qdot`` [rad/s] into
preallocated buffers; the concrete controller turns them into a torque. A shipped controller
names its compiled twin in :meth:`JointSpaceController._native_law`. The laws on a stiffness
K_P and a damping K_D share their construction (:class:`JointPDController`).
"""

from __future__ import annotations

from abc import abstractmethod
from typing import Any

import numpy as np

from pa10ctl import native
from pa10ctl.control.base import Array, Controller, check_joint_trajectory, gain_matrix
from pa10ctl.model import Robot
from pa10ctl.native import twins
from pa10ctl.trajectory import JointPolynomial, JointReference, JointViaPoints

__all__ = ["JointPDController", "JointSpaceController", "JointTarget"]

JointTarget = JointPolynomial | JointViaPoints | object  # a trajectory, or a configuration [rad]


class JointSpaceController(Controller):
    """Base of the joint-space controllers (reference, errors ``e``, ``e'``, scratch buffer).

    Args:
        robot: the controller's model.
        target: a joint trajectory, or a constant configuration (size ``nq``) to hold.

    Raises:
        InputError: a trajectory or configuration sized for another robot.
    """

    parameters: tuple[str, ...] = Controller.parameters + ("trajectory", "ref")

    def __init__(self, robot: Robot, target: JointTarget) -> None:
        super().__init__(robot)
        self.trajectory: JointPolynomial | JointViaPoints | None
        self.ref = JointReference.zeros(self.nq)
        if isinstance(target, (JointPolynomial, JointViaPoints)):
            check_joint_trajectory(target, robot)
            self.trajectory = target
        else:
            self.trajectory = None
            self.ref.q[:] = robot.check_q(target, "target")
            self.ref.q.flags.writeable = False  # the held target is a parameter
        # the log reads the reference through these (evaluated in place, no copy per step)
        self.reference_q = self.ref.q
        self.reference_v = self.ref.v
        self._e = np.zeros(self.nv)
        self._de = np.zeros(self.nv)
        self._tmp = np.zeros(self.nv)

    def _native_twin(self) -> Any:
        """:meth:`_native_law` on the native reference (None: the core cannot represent it)."""
        ref = twins.joint_reference(self)
        if ref is None:
            return None
        return self._native_law(native.core(), native.native_model(self.robot), ref)

    def _native_law(self, core: Any, model: Any, ref: Any) -> Any:
        """The native twin built from the compiled ``core``, its ``model`` and reference ``ref``
        (None: no twin; the shipped laws return their class of :mod:`pa10ctl.native`)."""
        return None

    def compute(self, t: float, q: Array, v: Array, wrench: Array, out: Array) -> None:
        """The torque [N m] for time ``t`` [s]: the native law, or :meth:`python_step`."""
        if self._native is not None:
            self._native_step(t, q, v, wrench, out)
        else:
            self._check_step(t, q, v, wrench, out)
            self.python_step(t, q, v, wrench, out)

    @abstractmethod
    def python_step(self, t: float, q: Array, v: Array, wrench: Array, out: Array) -> None:
        """The law in Python (the oracle of the native one); arguments as :meth:`compute`."""

    def track(self, t: float, q: Array, v: Array) -> None:
        """Evaluate the reference at ``t`` [s] and update ``_e`` and ``_de``."""
        if self.trajectory is not None:
            self.trajectory.evaluate(t, self.ref)
        self.difference(q, self.ref.q, self._e)
        np.subtract(self.ref.v, v, out=self._de)


class JointPDController(JointSpaceController):
    """Base of the joint-space laws on a stiffness gain K_P and a damping gain K_D.

    Args:
        robot: the controller's model.
        target: a joint trajectory (evaluated in place each step), or a constant configuration
            (size ``nq``) to hold.
        kp: K_P, a scalar, ``nv`` diagonal values or an ``nv x nv`` matrix (units: the law's).
        kd: K_D, the same way.

    Raises:
        InputError: a trajectory or configuration sized for another robot, or a gain that is
            not positive definite.
    """

    parameters: tuple[str, ...] = JointSpaceController.parameters + ("kp", "kd")

    def __init__(self, robot: Robot, target: JointTarget, kp: object, kd: object) -> None:
        super().__init__(robot, target)
        self.kp = gain_matrix(kp, self.nv, "kp")
        self.kd = gain_matrix(kd, self.nv, "kd")
        self._attach_native()
