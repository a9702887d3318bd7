"""What every task-space controller shares: tool kinematics, pose error, and the map from a
desired task acceleration to joint accelerations.

Task coordinates ``x = [p; o]``: ``p`` the tool position [m] in the world frame and ``o`` either

* ``"zyz"``: the thesis' ZYZ Euler angles ``phi = (phi, theta, psi)`` [rad], with the analytic
  Jacobian ``J_A = T_A^{-1} J`` (eqs. 2.11–2.13) and ``T(phi)`` from
  :func:`pa10ctl.spatial.zyz_rate_matrix`; the orientation error is the (wrapped) difference of
  the angle vectors, as in the thesis (§6.3 of the spec), or
* ``"log"``: the SO(3) log map error ``e_o = log(R_d R^T)`` [rad] (world frame), which has no
  representation singularity; then ``o``-rates are angular velocities.

The acceleration command: given a desired task acceleration ``xdd*``, solve
``J_A alpha = xdd* - Jdot_A qdot`` (thesis eq. 2.35). It is solved in geometric form,
``J alpha = [pdd*; T phidd* + Tdot phidot] - Jdot qdot``, which is the same equation multiplied by
``T_A``; ``Jdot qdot`` is the tool's classical acceleration at zero joint acceleration
(``pin.getFrameClassicalAcceleration`` after ``forwardKinematics(q, qdot, 0)``). The 3x3 ZYZ
algebra (``T``, ``T^{-1}``, ``Tdot phidot``) is written out in closed form on Python floats: it
runs every control step, where a ``numpy.linalg.solve`` of a 3x3 costs more than the whole
Pinocchio kinematics.

Singularities: the smallest singular value ``sigma_min`` of the geometric Jacobian is logged
(monitor ``sigma_min``). With ``damping > 0`` a damped-least-squares solve is used, with the damping
switched on smoothly below ``damping_threshold`` (``lambda^2 = damping^2 (1 - (sigma/eps)^2)``,
Chiaverini 1997), ``alpha = J^T (J J^T + lambda^2 I)^{-1} b`` (the same vector as the damped SVD
solution); ``sigma_min`` is then computed at every step because it sets ``lambda``. Without
damping the square system is solved exactly by an LU factorisation with partial pivoting, as the
thesis did, and ``sigma_min`` (an SVD, the costliest part of the step) is only a monitor: it is
computed every ``sigma_every`` control steps (default 10), and at every step while its last value
is below ``sigma_watch`` (default 0.1), so the approach to a singularity and its minimum are
logged at the full control rate; in between, the monitor holds the last computed value.

Redundant arms (nv > 6, e.g. ``pa10_7c``): ``alpha = Jbar b + (I - Jbar J) alpha_0`` with the
dynamically consistent inverse ``Jbar = B^{-1} J^T (J B^{-1} J^T + lambda^2 I)^{-1}`` (Khatib
1987) and a posture task ``alpha_0 = K_Pn (q_posture - q) - K_Dn qdot``. The posture torque is
``B (I - Jbar J) alpha_0 = N^T tau_0`` with ``tau_0 = B alpha_0`` and ``N = I - Jbar J`` (the
identity ``B Jbar J = J^T Jbar^T B`` gives ``N^T = I - J^T Jbar^T``), and ``J B^{-1} N^T = 0``:
it produces no tool acceleration, so the task is not disturbed.

What the posture converges to: at rest the null-space torque vanishes, ``N^T B K_Pn (q_p - q) =
0``, i.e. ``n^T B K_Pn (q_p - q) = 0`` for every self-motion direction ``n`` (``J n = 0``). The
arm therefore reaches ``q_p`` only when ``q_p`` is compatible with the task (on the task pose's
self-motion manifold); otherwise it stops where the B-weighted posture error has no self-motion
component (asking only S3 to move while the other six joints keep their start values is such an
incompatible request). Along ``n`` the posture stiffness is ``n^T B K_Pn n / n^T B n``: exactly
``K_Pn`` for a scalar gain, but possibly negative for a strongly non-uniform matrix (a gain on S3
alone makes the self-motion of the PA10-7C unstable at the thesis pose), which is why
``posture_kp`` must be positive definite and a scalar is the safe choice.

Pinocchio calls per step: ``forwardKinematics(q, v, 0)``, ``computeJointJacobians``,
``updateFramePlacement``, ``getFrameJacobian``, ``getFrameVelocity``,
``getFrameClassicalAcceleration`` (and ``computeMinverse`` on redundant arms).
"""

from __future__ import annotations

import math
from abc import abstractmethod
from typing import Any, Literal

import eigenpy
import numpy as np
import pinocchio as pin

from pa10ctl import native
from pa10ctl.control.base import Array, Controller, gain_matrix
from pa10ctl.errors import InputError, SingularityError
from pa10ctl.model import Robot
from pa10ctl.native import twins
from pa10ctl.trajectory import CartesianLine, CartesianReference

__all__ = ["Orientation", "TaskSpaceController", "zyz_angles", "zyz_rate_matrix_dot"]

Orientation = Literal["zyz", "log"]
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_TWO_PI = 2.0 * math.pi
_DIAG6 = np.diag_indices(6)
_ZYZ_DEGENERATE = 1e-12  # sin(theta) below which phi is set to 0 (as pa10ctl.spatial does)

Vec3 = tuple[float, float, float]


def zyz_rate_matrix_dot(angles: Array, rates: Array) -> Array:
    """``dT/dt`` for the ZYZ rate matrix ``T(phi)`` at angles ``phi`` [rad], rates [rad/s]."""
    phi, theta = angles[0], angles[1]
    dphi, dtheta = rates[0], rates[1]
    cp, sp = np.cos(phi), np.sin(phi)
    ct, st = np.cos(theta), np.sin(theta)
    return np.array([
        [0.0, -cp * dphi, -sp * st * dphi + cp * ct * dtheta],
        [0.0, -sp * dphi, cp * st * dphi + sp * ct * dtheta],
        [0.0, 0.0, -st * dtheta],
    ])


def _wrap1(a: float) -> float:
    """``a`` wrapped to (-pi, pi] (as :func:`pa10ctl.spatial.wrap_angle`)."""
    return a + _TWO_PI if a <= -math.pi else a


def zyz_angles(R: Array) -> Vec3:
    """ZYZ angles ``(phi, theta, psi)`` [rad] of ``R`` on floats, theta in [0, pi].

    The same values as :func:`pa10ctl.spatial.zyz_from_matrix` (positive-theta branch, angles
    wrapped to (-pi, pi], phi = 0 at the representation singularity), without numpy overhead.
    """
    (r00, _r01, r02), (r10, _r11, r12), (r20, r21, r22) = R.tolist()
    s_theta = math.hypot(r02, r12)
    if s_theta < _ZYZ_DEGENERATE:
        if r22 > 0.0:
            return 0.0, 0.0, _wrap1(math.atan2(r10, r00))
        return 0.0, math.pi, _wrap1(math.atan2(r10, -r00))
    return (_wrap1(math.atan2(r12, r02)), math.atan2(s_theta, r22),
            _wrap1(math.atan2(r21, -r20)))


class _Zyz:
    """``T(phi)`` of thesis eq. 2.11 (corrected, spec §4.5) at fixed angles, on floats."""

    __slots__ = ("ct", "sp", "cp", "st")

    def __init__(self, phi: float, theta: float) -> None:
        self.cp, self.sp = math.cos(phi), math.sin(phi)
        self.ct, self.st = math.cos(theta), math.sin(theta)

    def apply(self, y0: float, y1: float, y2: float) -> Vec3:
        """``T y``."""
        cp, sp, st = self.cp, self.sp, self.st
        return -sp * y1 + cp * st * y2, cp * y1 + sp * st * y2, y0 + self.ct * y2

    def apply_transpose(self, w0: float, w1: float, w2: float) -> Vec3:
        """``T^T w``."""
        cp, sp, st = self.cp, self.sp, self.st
        return w2, -sp * w0 + cp * w1, cp * st * w0 + sp * st * w1 + self.ct * w2

    def solve(self, w0: float, w1: float, w2: float) -> Vec3:
        """``T^{-1} w`` (angle rates from an angular velocity); singular at sin(theta) = 0."""
        cp, sp, st = self.cp, self.sp, self.st
        if st == 0.0:
            raise SingularityError("the ZYZ rate matrix T(phi)", 0.0, _ZYZ_DEGENERATE,
                                   "theta = 0 or pi; use orientation='log'")
        dpsi = (cp * w0 + sp * w1) / st
        return w2 - self.ct * dpsi, -sp * w0 + cp * w1, dpsi

    def dot_rates(self, d0: float, d1: float, d2: float) -> Vec3:
        """``Tdot(phi, phidot) phidot`` with ``phidot = (d0, d1, d2)``."""
        cp, sp, ct, st = self.cp, self.sp, self.ct, self.st
        return (-cp * d0 * d1 + (-sp * st * d0 + cp * ct * d1) * d2,
                -sp * d0 * d1 + (cp * st * d0 + sp * ct * d1) * d2,
                -st * d1 * d2)

    def matrix(self, out: Array) -> None:
        """Write ``T`` into the 3x3 ``out``."""
        cp, sp, st = self.cp, self.sp, self.st
        out[:] = ((0.0, -sp, cp * st), (0.0, cp, sp * st), (1.0, 0.0, self.ct))


class TaskSpaceController(Controller):
    """Base of the operational-space controllers (inverse dynamics, impedance, admittance).

    Args:
        robot: the model used by the controller (nv >= 6).
        trajectory: the tool reference (world frame).
        orientation: ``"zyz"`` (thesis) or ``"log"``.
        damping: maximum DLS damping lambda [dimensionless, like sigma]; 0 = exact solve.
        damping_threshold: sigma_min below which damping is switched on.
        posture: null-space posture for redundant arms (default: the configuration at reset).
        posture_kp: null-space stiffness K_Pn [1/s^2] (positive definite; see the module
            docstring for why a scalar is the safe choice).
        posture_kd: null-space damping K_Dn [1/s].
        sigma_every: without damping, compute the ``sigma_min`` monitor every this many control
            steps (1 = every step); see the module docstring.
        sigma_watch: below this ``sigma_min`` the monitor is computed at every step.

    Attributes:
        ref: the current reference; ``e``/``de``: pose error and its rate (6,) in task
        coordinates; ``xdd_ref``: the reference task acceleration (6,).
    """

    monitor_names: tuple[str, ...] = ("sigma_min", "zyz_sin_theta", "damping")

    def __init__(
        self,
        robot: Robot,
        trajectory: CartesianLine,
        orientation: Orientation = "zyz",
        damping: float = 0.0,
        damping_threshold: float = 0.04,
        posture: object | None = None,
        posture_kp: float = 25.0,
        posture_kd: float = 10.0,
        sigma_every: int = 10,
        sigma_watch: float = 0.1,
    ) -> None:
        super().__init__(robot)
        if self.nv < 6:
            raise InputError("robot", "an arm with at least 6 joints for a 6-D task",
                             f"{robot.name} with nv = {self.nv}")
        if orientation not in ("zyz", "log"):
            raise InputError("orientation", "'zyz' or 'log'", repr(orientation))
        if not (np.isfinite(damping) and damping >= 0.0):
            raise InputError("damping", "a finite damping >= 0", damping)
        if not (np.isfinite(damping_threshold) and damping_threshold > 0.0):
            raise InputError("damping_threshold", "a finite positive singular value",
                             damping_threshold)
        if isinstance(sigma_every, bool) or not isinstance(sigma_every, int) or sigma_every < 1:
            raise InputError("sigma_every", "a whole number of control steps >= 1", sigma_every)
        if not (np.isfinite(sigma_watch) and sigma_watch >= 0.0):
            raise InputError("sigma_watch", "a finite singular value >= 0", sigma_watch)
        self.trajectory = trajectory
        self.orientation: Orientation = orientation
        self.sigma_every = int(sigma_every)
        self.sigma_watch = float(sigma_watch)
        self._sigma_countdown = 0  # steps until the next sigma_min (0: at the next step)
        self.damping = float(damping)
        self.damping_threshold = float(damping_threshold)
        self.frame_id = robot.tool_frame_id
        self.redundant = self.nv > 6
        self.posture = None if posture is None else robot.check_q(posture, "posture")
        self.posture_kp = gain_matrix(posture_kp, self.nv, "posture_kp")
        self.posture_kd = gain_matrix(posture_kd, self.nv, "posture_kd")
        self.ref = CartesianReference()
        # the log reads the reference through these (evaluated in place, no copy per step)
        self.reference_position = self.ref.position
        self.reference_velocity = self.ref.velocity
        # a trajectory at constant orientation: the reference ZYZ angles are computed once
        self._constant_orientation = bool(getattr(trajectory, "constant_orientation", False))
        self._zyz_ref: Vec3 | None = None
        self._lu = eigenpy.PartialPivLU(6)
        self.e = np.zeros(6)
        self.de = np.zeros(6)
        self.xdd_ref = np.zeros(6)
        self.J = np.zeros((6, self.nv))
        self.drift = np.zeros(6)
        self.position = np.zeros(3)
        self.velocity = np.zeros(3)
        self.rotation = np.eye(3)
        self._zyz = _Zyz(0.0, 0.5 * math.pi)
        self._zyz_drift: Vec3 = (0.0, 0.0, 0.0)
        self._zero = np.zeros(self.nv)
        self._b = np.zeros(6)
        self._h_task = np.zeros(6)
        self._e_null = np.zeros(self.nv)
        self._a0 = np.zeros(self.nv)
        self._r6 = np.zeros(6)

    def _native_twin(self) -> Any:
        """:meth:`_native_law` on the native line (None: the core cannot represent the
        trajectory)."""
        line = twins.cartesian_line(self.trajectory)
        if line is None:
            return None
        return self._native_law(native.core(), twins.task_arguments(self, line))

    def _native_law(self, core: Any, task: tuple[Any, ...]) -> Any:
        """The native twin built from the compiled ``core`` and the task-space arguments
        ``task`` (the last arguments of every native task-space law); None: no twin."""
        return None

    def compute(self, t: float, q: Array, v: Array, wrench: Array, out: Array) -> None:
        """The torque [N m] for time ``t`` [s]: the native law, or :meth:`python_step`.

        Raises:
            SingularityError: the ZYZ rate matrix is singular (theta = 0 or pi).
        """
        if self._native is None:
            self.python_step(t, q, v, wrench, out)
            return
        try:
            self._native.compute(t, q, v, wrench, out)
        except ArithmeticError as exc:
            raise SingularityError("the ZYZ rate matrix T(phi)", 0.0, _ZYZ_DEGENERATE,
                                   "theta = 0 or pi; use orientation='log'") from exc

    @abstractmethod
    def python_step(self, t: float, q: Array, v: Array, wrench: Array, out: Array) -> None:
        """The law in Python (the oracle of the native one); arguments as :meth:`compute`."""

    # -- per-step kinematics ------------------------------------------------------------------
    def reset(self, q: Array, v: Array) -> None:
        """Take the posture from the start configuration if none was given; the next step
        computes ``sigma_min``."""
        if self.posture is None:
            self.posture = np.array(q, dtype=float)
        self._sigma_countdown = 0
        if self._native is not None:
            self._native.reset(q, v)

    def update(self, t: float, q: Array, v: Array) -> None:
        """Reference, tool kinematics, pose error and error rate at ``(t, q, v)``."""
        m, d, fid = self.model, self.data, self.frame_id
        ref, e, de = self.ref, self.e, self.de
        self.trajectory.evaluate(t, ref)
        pin.forwardKinematics(m, d, q, v, self._zero)
        pin.computeJointJacobians(m, d)
        oMf = pin.updateFramePlacement(m, d, fid)  # = d.oMf[fid], without a second lookup
        self.J = pin.getFrameJacobian(m, d, fid, _LWA)
        twist = pin.getFrameVelocity(m, d, fid, _LWA).vector  # [v; omega]
        self.drift = pin.getFrameClassicalAcceleration(m, d, fid, _LWA).vector
        self.position = position = oMf.translation
        self.rotation = oMf.rotation
        self.velocity = velocity = twist[:3]
        omega = twist[3:]
        np.subtract(ref.position, position, out=e[:3])
        np.subtract(ref.velocity, velocity, out=de[:3])
        xdd_ref = self.xdd_ref
        xdd_ref[:3] = ref.acceleration
        if self.orientation == "zyz":
            self._update_zyz(omega)
        else:
            self.monitor[1] = np.nan
            e[3:] = pin.log3(ref.rotation @ self.rotation.T)
            np.subtract(ref.angular_velocity, omega, out=de[3:])
            xdd_ref[3:] = ref.angular_acceleration

    def _update_zyz(self, omega: Array) -> None:
        """The ZYZ rows of ``e``, ``de``, ``xdd_ref`` (thesis eqs. 2.11–2.13, spec §6.3)."""
        ref = self.ref
        phi, theta, psi = zyz_angles(self.rotation)
        T = _Zyz(phi, theta)
        w0, w1, w2 = omega.tolist()
        dphi, dtheta, dpsi = T.solve(w0, w1, w2)
        self._zyz = T
        self._zyz_drift = T.dot_rates(dphi, dtheta, dpsi)
        self.monitor[1] = T.st
        if self._constant_orientation:
            # constant reference orientation: phidot_d = phidd_d = 0, angles computed once
            if self._zyz_ref is None:
                self._zyz_ref = zyz_angles(ref.rotation)
            phi_d, theta_d, psi_d = self._zyz_ref
            if math.sin(theta_d) == 0.0:  # as _Zyz.solve: T_d is singular
                _Zyz(phi_d, theta_d).solve(0.0, 0.0, 0.0)
            r0 = r1 = r2 = 0.0
            self.xdd_ref[3:].fill(0.0)
        else:
            # phidot_d = T_d^-1 omega_d, phidd_d = T_d^-1 (omegadot_d - Tdot_d phidot_d)
            phi_d, theta_d, psi_d = zyz_angles(ref.rotation)
            Td = _Zyz(phi_d, theta_d)
            u0, u1, u2 = ref.angular_velocity.tolist()
            r0, r1, r2 = Td.solve(u0, u1, u2)
            c0, c1, c2 = Td.dot_rates(r0, r1, r2)
            a0, a1, a2 = ref.angular_acceleration.tolist()
            self.xdd_ref[3:] = Td.solve(a0 - c0, a1 - c1, a2 - c2)
        e0, e1, e2 = phi_d - phi, theta_d - theta, psi_d - psi
        self.e[3:] = (e0 - _TWO_PI * round(e0 / _TWO_PI), e1 - _TWO_PI * round(e1 / _TWO_PI),
                      e2 - _TWO_PI * round(e2 / _TWO_PI))
        self.de[3:] = (r0 - dphi, r1 - dtheta, r2 - dpsi)

    def task_wrench(self, wrench: Array) -> Array:
        """``h_A = T_A^T h`` (thesis eq. 2.45): the wrench in task coordinates.

        Returns a controller-owned array (overwritten at the next call).
        """
        if self.orientation == "log":
            return wrench
        out = self._h_task
        f0, f1, f2, m0, m1, m2 = wrench.tolist()
        out[:] = (f0, f1, f2, *self._zyz.apply_transpose(m0, m1, m2))
        return out

    def joint_acceleration(self, q: Array, v: Array, xdd: Array, out: Array) -> None:
        """Solve ``J_A alpha = xdd - Jdot_A qdot`` for ``alpha`` (thesis eq. 2.35) into ``out``.

        Args:
            q, v: the state passed to :meth:`update` (already evaluated).
            xdd: desired task acceleration (6,) in task coordinates.
            out: (nv,) joint acceleration [rad/s^2].
        """
        b = self._b
        if self.orientation == "zyz":
            x0, x1, x2, y0, y1, y2 = xdd.tolist()
            d0, d1, d2, d3, d4, d5 = self.drift.tolist()
            t0, t1, t2 = self._zyz.apply(y0, y1, y2)
            c0, c1, c2 = self._zyz_drift
            b[:] = (x0 - d0, x1 - d1, x2 - d2, (t0 + c0) - d3, (t1 + c1) - d4, (t2 + c2) - d5)
        else:
            np.subtract(xdd, self.drift, out=b)
        J = self.J
        if not self.redundant:
            lam2 = self._lambda2(J)
            lu = self._lu
            if lam2 > 0.0:
                # damped least squares: alpha = J^T (J J^T + lambda^2 I)^{-1} b
                A = J @ J.T
                A[_DIAG6] += lam2
                lu.compute(A)
                np.dot(J.T, lu.solve(b), out=out)
            else:
                lu.compute(J)
                out[:] = lu.solve(b)
            return
        lam2 = self._lambda2(J)
        Minv = pin.computeMinverse(self.model, self.data, q)
        Minv = np.triu(Minv) + np.triu(Minv, 1).T
        MJt = Minv @ J.T
        Lambda_inv = J @ MJt
        Lambda_inv[_DIAG6] += lam2
        if self.posture is None:
            self.posture = np.array(q, dtype=float)
        self.difference(q, self.posture, self._e_null)
        a0 = self._a0
        np.dot(self.posture_kp, self._e_null, out=a0)
        a0 -= self.posture_kd @ v
        # alpha = Jbar b + (I - Jbar J) a0 = a0 + Jbar (b - J a0)
        np.dot(J, a0, out=self._r6)
        np.subtract(b, self._r6, out=self._r6)
        np.dot(MJt, np.linalg.solve(Lambda_inv, self._r6), out=out)
        out += a0

    def _lambda2(self, J: Array) -> float:
        """The DLS damping ``lambda^2`` at this step; refreshes the sigma_min monitor when due
        (every step with damping, else on the schedule of the module docstring)."""
        monitor = self.monitor
        if self.damping == 0.0:
            self._sigma_countdown -= 1
            if self._sigma_countdown < 0 or monitor[0] < self.sigma_watch:
                monitor[0] = _sigma_min(J)
                self._sigma_countdown = self.sigma_every - 1
            monitor[2] = 0.0
            return 0.0
        sigma_min = _sigma_min(J)
        monitor[0] = sigma_min
        lam2 = 0.0
        if sigma_min < self.damping_threshold:
            lam2 = self.damping**2 * (1.0 - (sigma_min / self.damping_threshold) ** 2)
        monitor[2] = math.sqrt(lam2)
        return lam2


def _sigma_min(J: Array) -> float:
    """Smallest singular value of ``J`` (6 x nv, nv >= 6)."""
    return float(eigenpy.BDCSVD(J).singularValues()[-1])
