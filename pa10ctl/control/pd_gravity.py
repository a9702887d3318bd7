"""PD control with gravity compensation: ``u = K_P (q_d - q) + K_D (qdot_d - qdot) + g(q)``.

For a constant ``q_d`` the closed loop is asymptotically stable for any positive definite gains
(Lyapunov function ``1/2 qdot^T B qdot + 1/2 e^T K_P e``; Sciavicco–Siciliano §6.3). Gains here
are torques: K_P [N m/rad], K_D [N m s/rad].
"""

from __future__ import annotations

from typing import Any

import pinocchio as pin

from pa10ctl.control.base import Array, gain_matrix
from pa10ctl.control.joint_space import JointSpaceController, JointTarget
from pa10ctl.model import Robot

__all__ = ["PDGravity"]


class PDGravity(JointSpaceController):
    """PD plus gravity compensation.

    Args:
        robot: the model used for ``g(q)``.
        target: a constant configuration, or a joint trajectory.
        kp: K_P [N m/rad].
        kd: K_D [N m s/rad].
    """

    def __init__(self, robot: Robot, target: JointTarget, kp: object, kd: object) -> None:
        super().__init__(robot, target)
        self.kp = gain_matrix(kp, self.nv, "kp")
        self.kd = gain_matrix(kd, self.nv, "kd")
        self._attach_native()

    def _native_law(self, core: Any, model: Any, ref: Any) -> Any:
        return core.PDGravity(model, ref, self.kp, self.kd)

    def python_step(self, t: float, q: Array, v: Array, wrench: Array, out: Array) -> None:
        """PD + g(q) for time ``t`` [s]."""
        self.track(t, q, v)
        g = pin.computeGeneralizedGravity(self.model, self.data, q)
        out[:] = g + self.kp @ self._e + self.kd @ self._de
