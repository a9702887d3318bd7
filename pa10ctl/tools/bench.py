"""Performance figures: control steps against their Pinocchio floor and the Robotics Toolbox.

The library side of ``pa10ctl bench [--json] [--quick]`` (issue "Performance"). :func:`run_bench`
measures, on the 6-DOF ``pa10``:

* ``controllers.{name}``: one control step of each controller [µs], its *floor* (only the
  Pinocchio calls the step needs, timed back to back in the same run), their ratio, and the same
  step written with the Robotics Toolbox for Python (RTB) on the same robot, built from the same DH
  and inertial data by :func:`~pa10ctl.tools.rtb_model.rtb_robot` and shown equal to ours first
  (:func:`~pa10ctl.tools.rtb_model.check_rtb`: the peer model has its own module,
  :mod:`pa10ctl.tools.rtb_model`).
* ``sim``: real-time factors (simulated time / wall time) of experiment C (RK4, 1 kHz) and of a
  passive fall.
* ``replace``: robot-program conversion throughput [steps/s].
* ``scaling``: RNEA, CRBA, ABA and one computed-torque step against the number of DOF (pa10,
  pa10_7c, panda, talos).
* ``startup``: wall time of ``pa10ctl --help``, ``pa10ctl fk`` and (not with ``quick``)
  ``pa10ctl demo`` (:attr:`BenchSettings.startup`) against ``python -c "import pinocchio"``,
  medians of runs taken in turn (:func:`~pa10ctl.tools.startup.startup_ratios`), with the
  target ratios of the first-hour issue.

Every time is the median of many repetitions measured with :func:`time.perf_counter_ns`; each
repetition runs the call ``number`` times back to back and divides, so the clock's own cost is
negligible. The RTB is an optional dependency (``pip install 'pa10ctl[bench]'``): without it the
RTB fields are ``None`` and ``rtb.available`` says why.

Pinocchio calls timed here: ``rnea``, ``crba``, ``nonLinearEffects``, ``aba``,
``forwardKinematics``, ``computeJointJacobians``, ``updateFramePlacements``, ``getFrameJacobian``,
``getFrameClassicalAcceleration`` (and whatever the controllers of :mod:`pa10ctl.control` call).
"""

from __future__ import annotations

import functools
import importlib
import inspect
import math
import os
import platform
import statistics
import time
import warnings
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin

from pa10ctl.errors import InputError
from pa10ctl.model import Robot, load
from pa10ctl.spatial import Array
from pa10ctl.tools.rtb_model import PinocchioCall, check_rtb, rtb_equivalent, rtb_robot, rtb_state
from pa10ctl.tools.startup import StartupRatio, format_startup, startup_ratios

__all__ = [
    "BenchSettings",
    "StepTiming",
    "machine_info",
    "run_bench",
    "time_us",
    "time_us_interleaved",
]

SCALING_ROBOTS = ("pa10", "pa10_7c", "panda", "talos")
BENCH_ROBOT = "pa10"
# Demonstration gains of the generic steps (thesis experiment B/C values, K_P [1/s^2], K_D [1/s]).
_KP = 100.0
_KD = 20.0


@dataclass(frozen=True)
class BenchSettings:
    """How long to measure.

    Attributes:
        repeats: samples per figure; the median is reported.
        number: calls per sample (timed back to back, then divided).
        sim_duration: simulated time of the real-time-factor runs [s].
        passive_duration: simulated time of the passive fall [s].
        replace_steps: program length for the conversion throughput.
        startup: the commands whose start-up is timed (keys of
            :data:`pa10ctl.tools.startup.COMMANDS`); startup_repeats: runs of each.
    """

    repeats: int = 41
    number: int = 500
    sim_duration: float = 5.0
    passive_duration: float = 10.0
    replace_steps: int = 20000
    startup: tuple[str, ...] = ("help", "fk", "demo")
    startup_repeats: int = 5

    @classmethod
    def quick(cls) -> BenchSettings:
        """Settings that keep the whole bench under ~20 s on a small machine."""
        return cls(repeats=11, number=100, sim_duration=0.5, passive_duration=1.0,
                   replace_steps=2000, startup=("help", "fk"), startup_repeats=2)


@dataclass(frozen=True)
class StepTiming:
    """Timing of one controller's step on the bench robot.

    Attributes:
        step_us: one control step [µs].
        floor_us: the Pinocchio calls that step needs, back to back [µs].
        ratio_to_floor: ``step_us / floor_us`` (target <= 1.5).
        rtb_step_us: the same step with the Robotics Toolbox's dynamics [µs], or ``None``.
        speedup_vs_rtb: ``rtb_step_us / step_us`` (target >= 30), or ``None``.
        source: ``"pa10ctl.control.<module>"`` when a real controller was timed, else
            ``"bench (generic)"``.
    """

    step_us: float
    floor_us: float
    ratio_to_floor: float
    rtb_step_us: float | None
    speedup_vs_rtb: float | None
    source: str


# -- timing --------------------------------------------------------------------------------
def time_us(fn: Callable[[], object], repeats: int = 41, number: int = 500) -> float:
    """Median time of one call of ``fn`` [µs].

    Args:
        fn: a callable without arguments (its result is discarded).
        repeats: number of samples (the median is returned).
        number: calls per sample, timed back to back with ``time.perf_counter_ns``.
    """
    if repeats < 1 or number < 1:
        raise InputError("repeats/number", "positive integers", f"{repeats}, {number}")
    fn()  # warm up (first-call allocations, caches)
    samples = []
    clock = time.perf_counter_ns
    for _ in range(repeats):
        t0 = clock()
        for _ in range(number):
            fn()
        samples.append((clock() - t0) / number)
    return statistics.median(samples) / 1e3


def time_us_interleaved(fns: list[Callable[[], object]], repeats: int = 41,
                        number: int = 500) -> list[float]:
    """Median times of several callables [µs], their samples taken in turn.

    Alternating the samples exposes every callable to the same machine load, so their ratios
    (step / floor) stay meaningful on a shared machine even when the absolute times drift.
    """
    if repeats < 1 or number < 1:
        raise InputError("repeats/number", "positive integers", f"{repeats}, {number}")
    for fn in fns:
        fn()
    samples: list[list[float]] = [[] for _ in fns]
    clock = time.perf_counter_ns
    for _ in range(repeats):
        for fn, out in zip(fns, samples, strict=True):
            t0 = clock()
            for _ in range(number):
                fn()
            out.append((clock() - t0) / number)
    return [statistics.median(x) / 1e3 for x in samples]


def machine_info() -> dict[str, Any]:
    """The machine and library versions the figures were measured with."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:  # Linux only; harmless elsewhere
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    info: dict[str, Any] = {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "pinocchio": pin.__version__,
    }
    try:
        info["loadavg_1min"] = os.getloadavg()[0]
    except (AttributeError, OSError):
        pass
    return info


# -- the cases timed -----------------------------------------------------------------------
@dataclass
class _Case:
    """One controller step, its Pinocchio floor and its RTB twin (callables without arguments)."""

    name: str
    step: Callable[[], object]
    floor: Callable[[], object]
    rtb_step: Callable[[], object] | None
    source: str
    calls: list[str] = field(default_factory=list)
    rtb_calls: Callable[[], object] | None = None
    # native twin: step and floor timed inside the extension, ``number`` calls per sample [µs];
    # the Python oracle's step and floor (the recorded Pinocchio calls) for python_step_us and
    # for the RTB step (the oracle's own arithmetic + the RTB calls)
    native_step: Callable[[int], float] | None = None
    native_floor: Callable[[int], float] | None = None
    python_call: Callable[[], object] | None = None


@dataclass
class _State:
    """A random, non-degenerate state and reference of the bench robot."""

    q: Array
    v: Array
    q_des: Array
    v_des: Array
    a_des: Array
    oMdes: pin.SE3
    xd_des: Array
    xdd_des: Array


def _random_state(robot: Robot, seed: int = 0) -> _State:
    rng = np.random.default_rng(seed)
    q = robot.random_configuration(rng, margin=0.2)
    v = rng.uniform(-0.5, 0.5, robot.nv)
    dq = rng.uniform(-0.05, 0.05, robot.nv)
    q_des = q + dq
    pin.framesForwardKinematics(robot.model, robot.data, q_des)
    oMdes = pin.SE3(robot.data.oMf[robot.tool_frame_id])
    return _State(q, v, q_des, v + 0.1, rng.uniform(-1, 1, robot.nv), oMdes,
                  rng.uniform(-0.1, 0.1, 6), rng.uniform(-0.5, 0.5, 6))


def _generic_cases(robot: Robot, twin: Any | None, s: _State) -> list[_Case]:
    """Control steps written in the bench itself (used until :mod:`pa10ctl.control` exists).

    computed_torque: thesis eqs. 4.3/4.4, ``tau = M (q̈d + K_D ė + K_P e) + n``.
    computed_torque_lean: the same with scalar gains, in place, as one ``rnea(q, q̇, alpha)``.
    operational_space: thesis eq. 2.35 with the geometric Jacobian and an SO(3) log-map
    orientation error, ``tau = M J^-1 (ẍd + K_D ẋ~ + K_P x~ - J̇ q̇) + n``.
    """
    m, d, fid = robot.model, robot.data, robot.tool_frame_id
    q, v, zero = s.q, s.v, np.zeros(robot.nv)
    lwa = pin.LOCAL_WORLD_ALIGNED

    def ct_step() -> Array:
        M = pin.crba(m, d, q)
        n = pin.nonLinearEffects(m, d, q, v)
        u = s.a_des + _KD * (s.v_des - v) + _KP * (s.q_des - q)
        return M @ u + n

    def ct_floor() -> None:
        pin.crba(m, d, q)
        pin.nonLinearEffects(m, d, q, v)

    def _os_pin() -> tuple[Array, Array, Array, Array, pin.SE3]:
        M = pin.crba(m, d, q)
        n = pin.nonLinearEffects(m, d, q, v)
        pin.forwardKinematics(m, d, q, v, zero)
        pin.computeJointJacobians(m, d, q)
        pin.updateFramePlacements(m, d)
        J = pin.getFrameJacobian(m, d, fid, lwa)
        jdqd = pin.getFrameClassicalAcceleration(m, d, fid, lwa).vector
        return M, n, J, jdqd, d.oMf[fid]

    def _os_law(M: Array, n: Array, J: Array, jdqd: Array, oMf: pin.SE3) -> Array:
        e = np.empty(6)
        e[:3] = s.oMdes.translation - oMf.translation
        e[3:] = pin.log3(s.oMdes.rotation @ oMf.rotation.T)
        ax = s.xdd_des + _KD * (s.xd_des - J @ v) + _KP * e - jdqd
        return M @ np.linalg.solve(J, ax) + n

    def os_step() -> Array:
        return _os_law(*_os_pin())

    def os_floor() -> None:
        _os_pin()
        pin.log3(s.oMdes.rotation)

    alpha, tmp = np.empty(robot.nv), np.empty(robot.nv)

    def lean_alpha() -> Array:
        # alpha = q̈d + K_D ė + K_P e with scalar gains, in place: the least Python around the
        # one dynamics call that turns it into B alpha + n
        np.subtract(s.q_des, q, out=alpha)
        np.multiply(alpha, _KP, out=alpha)
        np.subtract(s.v_des, v, out=tmp)
        np.multiply(tmp, _KD, out=tmp)
        np.add(alpha, tmp, out=alpha)
        return np.add(alpha, s.a_des, out=alpha)

    def lean_step() -> Array:
        return pin.rnea(m, d, q, v, lean_alpha())

    cases = [
        _Case("computed_torque", ct_step, ct_floor, None, "bench (generic)"),
        _Case("computed_torque_lean", lean_step, lambda: pin.rnea(m, d, q, v, alpha), None,
              "bench (generic)"),
        _Case("operational_space", os_step, os_floor, None, "bench (generic)"),
    ]
    if twin is not None:
        idx, qf, vf = rtb_state(robot, q, v)
        ix = np.ix_(idx, idx)
        zf = np.zeros_like(qf)

        def ct_rtb() -> Array:
            M = np.asarray(twin.inertia(qf))[ix]
            n = np.asarray(twin.rne(qf, vf, zf))[idx]
            u = s.a_des + _KD * (s.v_des - v) + _KP * (s.q_des - q)
            return M @ u + n

        def os_rtb() -> Array:
            M = np.asarray(twin.inertia(qf))[ix]
            n = np.asarray(twin.rne(qf, vf, zf))[idx]
            T = twin.fkine(qf)
            J0 = np.asarray(twin.jacob0(qf))
            jdqd = np.asarray(twin.jacob0_dot(qf, vf, J0=J0)) @ vf
            oMf = pin.SE3(T.R, T.t)
            return _os_law(M, n, J0[:, idx], jdqd, oMf)

        def lean_rtb() -> Array:
            af = np.zeros_like(qf)
            af[idx] = lean_alpha()
            return np.asarray(twin.rne(qf, vf, af))[idx]

        cases[0].rtb_step = ct_rtb
        cases[1].rtb_step = lean_rtb
        cases[2].rtb_step = os_rtb
    return cases


class _PinRecorder:
    """Records the Pinocchio functions called inside a ``with`` block (name, function, args).

    The compiled functions of the ``pinocchio`` module are replaced by recording wrappers for
    the duration of the block (controllers call them as ``pin.<name>``), then restored. A call
    made from inside another recorded call is not recorded twice.
    """

    def __init__(self) -> None:
        self.calls: list[PinocchioCall] = []
        self._saved: dict[str, Any] = {}
        self._depth = 0

    def __enter__(self) -> _PinRecorder:
        for name, fn in list(vars(pin).items()):
            if type(fn).__name__ == "function" and type(fn).__module__ == "Boost.Python":
                self._saved[name] = fn
                setattr(pin, name, self._wrap(name, fn))
        return self

    def __exit__(self, *exc: object) -> None:
        for name, fn in self._saved.items():
            setattr(pin, name, fn)

    def _wrap(self, name: str, fn: Callable[..., Any]) -> Callable[..., Any]:
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            if self._depth == 0:
                self.calls.append((name, fn, args, kwargs))
            self._depth += 1
            try:
                return fn(*args, **kwargs)
            finally:
                self._depth -= 1

        return wrapper

    def replay(self) -> Callable[[], None]:
        """A callable making the recorded calls again, back to back (the *floor*)."""
        calls = [(fn, args, kwargs) for _, fn, args, kwargs in self.calls]

        def floor() -> None:
            for fn, args, kwargs in calls:
                fn(*args, **kwargs)

        return floor

    @property
    def names(self) -> list[str]:
        """Names of the recorded calls, in call order."""
        return [name for name, *_ in self.calls]



def _start_configuration(robot: Robot) -> Array:
    """The thesis' start q0 = [0, 45, 0, 0, 45, 0] deg (spec §1.4) in native joint angles."""
    from pa10ctl.robots.pa10 import thesis_to_native

    return np.asarray(thesis_to_native(np.deg2rad([0.0, 45.0, 0.0, 0.0, 45.0, 0.0])),
                      dtype=float)


def _controller_factories(robot: Robot) -> dict[str, Callable[[], Any]]:
    """One factory per controller class of :mod:`pa10ctl.control` (thesis experiment settings).

    The reference is the thesis' experiment B/C line (start q0 = [0, 45, 0, 0, 45, 0] deg, tool
    +0.5 m along z in 5 s) or the joint motion q0 -> q0 + 0.3 rad in 5 s; gains K_P = 100,
    K_D = 20 (thesis experiments B, C), M_d = 1 (identity), lambda = K_P / K_D (passivity).
    A controller whose required arguments are not known here is left out.
    """
    import pkgutil

    from pa10ctl import control
    from pa10ctl.control.base import Controller
    from pa10ctl.trajectory import CartesianLine, JointPolynomial

    q0 = _start_configuration(robot)
    pin.framesForwardKinematics(robot.model, robot.data, q0)
    oMt = robot.data.oMf[robot.tool_frame_id]
    line = CartesianLine(oMt.translation, oMt.translation + [0.0, 0.0, 0.5], oMt.rotation, 5.0)
    joint = JointPolynomial(q0, q0 + 0.3, 5.0)
    # Admittance: M_a = 5 kg, D_a = 30 N s/m (the cooperative task's defaults).
    values = {"kp": _KP, "kd": _KD, "md": 1.0, "lam": _KP / _KD, "ma": 5.0, "da": 30.0}
    out: dict[str, Callable[[], Any]] = {}
    for info in pkgutil.iter_modules(control.__path__):
        if info.name in ("base", "task_space", "joint_space"):  # shared bases, not controllers
            continue
        module = importlib.import_module(f"pa10ctl.control.{info.name}")
        for cls in vars(module).values():
            if not (isinstance(cls, type) and issubclass(cls, Controller)
                    and cls.__module__ == module.__name__ and not inspect.isabstract(cls)):
                continue
            kwargs: dict[str, Any] = {}
            ok = True
            for pname, par in list(inspect.signature(cls.__init__).parameters.items())[1:]:
                if par.kind in (par.VAR_POSITIONAL, par.VAR_KEYWORD):  # options: defaults
                    continue
                if pname == "robot":
                    kwargs[pname] = robot
                elif pname in ("trajectory", "target", "reference"):
                    kwargs[pname] = line if "Cartesian" in str(par.annotation) else joint
                elif pname in values:
                    kwargs[pname] = values[pname]
                elif par.default is inspect.Parameter.empty:
                    ok = False
            if ok:
                name = info.name if info.name not in out else f"{info.name}.{cls.__name__}"
                out[name] = functools.partial(cls, **kwargs)
    return out


def _controller_cases(robot: Robot, twin: Any | None, s: _State) -> list[_Case] | None:
    """Cases from the real controllers of :mod:`pa10ctl.control`, or ``None`` if absent.

    Each controller is built with :func:`_controller_factories`, reset at a state near its
    reference at t = 2 s. A shipped controller runs its native twin (:mod:`pa10ctl.native`):
    its step and its floor (the same Pinocchio calls, back to back) are timed inside the
    extension, in the same binary. Its Python oracle (``python_oracle()``) is timed too
    (``python_step_us``), with the Pinocchio calls that one oracle step made (recorded by
    :class:`_PinRecorder`). The RTB step is the oracle's own arithmetic (its step minus those
    calls) plus the RTB calls computing the same quantities.
    """
    try:
        importlib.import_module("pa10ctl.control.base")
        factories = _controller_factories(robot)
    except ImportError:
        return None
    if not factories:
        return None
    t = 2.0
    q = s.q_des.copy()
    v = s.v.copy()
    wrench = np.array([2.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    cases: list[_Case] = []
    from pa10ctl.native import core

    for name, make in factories.items():
        try:
            ctrl = make()
            oracle = make().python_oracle()
            for c in (ctrl, oracle):
                c.reset(q, v)
            traj = getattr(ctrl, "trajectory", None)
            if traj is not None and hasattr(traj, "sample") and hasattr(traj, "q0"):
                q = np.array(traj.sample(t).q) + 0.01
            tau = np.zeros(robot.nv)
            ctrl.compute(t, q, v, wrench, tau)
            oracle.compute(t, q, v, wrench, tau)
            with _PinRecorder() as rec:
                oracle.compute(t, q, v, wrench, tau)
        except Exception as exc:  # noqa: BLE001 - a controller that cannot be benched is skipped
            warnings.warn(f"bench: controller {name} skipped: {type(exc).__name__}: {exc}",
                          stacklevel=2)
            continue

        def step(ctrl: Any = oracle, q: Array = q, tau: Array = tau) -> None:
            ctrl.compute(t, q, v, wrench, tau)

        def python_call(ctrl: Any = ctrl, q: Array = q, tau: Array = tau) -> None:
            ctrl.compute(t, q, v, wrench, tau)

        case = _Case(name, step, rec.replay(), None, f"pa10ctl.control.{name}", rec.names,
                     python_call=python_call)
        if ctrl.native:
            nat = ctrl._native

            def native_step(n: int, nat: Any = nat, q: Array = q) -> float:
                return float(core().time_step(nat, t, q, v, wrench, n))

            def native_floor(n: int, nat: Any = nat, q: Array = q) -> float:
                return float(core().time_floor(nat, q, v, n))

            case = _Case(name, step, rec.replay(), None, f"pa10ctl.control.{name} (native)",
                         rec.names, native_step=native_step, native_floor=native_floor,
                         python_call=python_call)
        if twin is not None:
            case.rtb_calls = rtb_equivalent(rec.calls, twin, robot, q, v)
        cases.append(case)
    return cases


# -- simulation, conversion, scaling -------------------------------------------------------
def _rk4_rtf(robot: Robot, duration: float, dt: float, controlled: bool) -> float:
    """Real-time factor of a fixed-step RK4 run on ABA (controller held over each step)."""
    m, d = robot.model, robot.data
    s = _random_state(robot)
    q, v = s.q.copy(), np.zeros(robot.nv)
    tau = np.zeros(robot.nv)
    steps = max(1, int(round(duration / dt)))
    h2, h6 = dt / 2.0, dt / 6.0
    t0 = time.perf_counter_ns()
    for _ in range(steps):
        if controlled:
            M = pin.crba(m, d, q)
            tau = M @ (_KD * (0.0 - v) + _KP * (s.q_des - q)) + pin.nonLinearEffects(m, d, q, v)
        a1 = pin.aba(m, d, q, v, tau).copy()
        q2, v2 = pin.integrate(m, q, v * h2), v + a1 * h2
        a2 = pin.aba(m, d, q2, v2, tau).copy()
        q3, v3 = pin.integrate(m, q, v2 * h2), v + a2 * h2
        a3 = pin.aba(m, d, q3, v3, tau).copy()
        q4, v4 = pin.integrate(m, q, v3 * dt), v + a3 * dt
        a4 = pin.aba(m, d, q4, v4, tau)
        q = pin.integrate(m, q, (v + 2.0 * v2 + 2.0 * v3 + v4) * h6)
        v = v + (a1 + 2.0 * a2 + 2.0 * a3 + a4) * h6
    wall = (time.perf_counter_ns() - t0) * 1e-9
    return steps * dt / wall


def _experiment_c_rtf(robot: Robot, duration: float, dt: float) -> float:
    return _experiment_c_rtfs(robot, duration, dt)[0]


def _experiment_c_rtfs(robot: Robot, duration: float, dt: float) -> tuple[float, float]:
    """Real-time factor of experiment C (thesis §4.3.1, RK4, 1 kHz control).

    The scenario of :func:`pa10ctl.experiments.experiment_c` (same line, start, controller and
    force ramp) simulated for its first ``duration`` seconds (the thesis' 5 s by default); only
    the ``simulate`` call is timed, by the wall clock and by this thread's CPU time.
    """
    from pa10ctl import experiments
    from pa10ctl.control.impedance import Impedance
    from pa10ctl.simulation import simulate
    from pa10ctl.simulation.environment import PrescribedForce

    ctrl = Impedance(robot, experiments.thesis_line(robot), experiments.DEFAULT_MD, _KD, _KP,
                     damping=0.0)  # experiment C's exact inverse
    env = PrescribedForce([2.0, 0.0, 0.0], experiments.THESIS_FORCE_START,
                          experiments.THESIS_FORCE_FULL)
    t0, c0 = time.perf_counter(), time.thread_time()
    simulate(robot, ctrl, duration, experiments.thesis_start(robot), dt=dt, control_dt=dt,
             integrator="rk4", environment=env)
    return duration / (time.perf_counter() - t0), duration / (time.thread_time() - c0)


def _sim_figures(robot: Robot, st: BenchSettings) -> dict[str, Any]:
    """Real-time factors: experiment C and a passive fall from the thesis start (RK4, 1 ms)."""
    dt = 1e-3
    try:
        from pa10ctl.simulation import simulate
    except ImportError:
        return {"rtf_rk4": _rk4_rtf(robot, st.sim_duration, dt, controlled=True),
                "rtf_passive": _rk4_rtf(robot, st.passive_duration, dt, controlled=False),
                "dt": dt, "source": "bench (generic RK4 + computed torque)"}
    import pa10ctl.native as native

    def passive(duration: float) -> tuple[float, float]:
        t0, c0 = time.perf_counter(), time.thread_time()
        simulate(robot, None, duration, _start_configuration(robot), dt=dt, integrator="rk4")
        return duration / (time.perf_counter() - t0), duration / (time.thread_time() - c0)

    # the default (native) path; *_cpu: simulated time / CPU time of this thread (what an
    # unloaded machine would give; the wall-clock figures count the other jobs too)
    rtf_c, rtf_c_cpu = _experiment_c_rtfs(robot, st.sim_duration, dt)
    rtf_p, rtf_p_cpu = passive(st.passive_duration)
    # the Python loop with the Python laws, for comparison (at most 1 s of simulated time)
    short = min(st.sim_duration, 1.0)
    enabled = native.ENABLED
    native.ENABLED = False
    try:
        rtf_c_py = _experiment_c_rtf(robot, short, dt)
        rtf_p_py = passive(min(st.passive_duration, 1.0))[0]
    finally:
        native.ENABLED = enabled
    profile = None
    if native.available():
        # where one control step of experiment C goes (RK4 at dt = control period: 4 ABA)
        nm = native.native_model(robot)
        s = _random_state(robot)
        tau = np.asarray(pin.rnea(robot.model, robot.data, s.q, s.v, s.a_des))
        aba = statistics.median(native.core().time_aba(nm, s.q, s.v, tau, 2000)
                                for _ in range(st.repeats))
        profile = {"control_period_us_cpu": 1e6 * dt / rtf_c_cpu, "aba_us": aba,
                   "rk4_aba_us": 4.0 * aba}
    return {"rtf_rk4": rtf_c, "rtf_passive": rtf_p, "rtf_rk4_cpu": rtf_c_cpu, "profile": profile,
            "rtf_passive_cpu": rtf_p_cpu, "rtf_rk4_python": rtf_c_py,
            "rtf_passive_python": rtf_p_py, "native": native.available(), "dt": dt,
            "sim_duration": st.sim_duration, "passive_duration": st.passive_duration,
            "source": "pa10ctl.simulation.simulate (experiment C, RK4, 1 kHz control; the "
                      "compiled loop of pa10ctl.native when available)"}


def _replace_figures(st: BenchSettings) -> dict[str, Any]:
    """Program conversion UX150 -> BX100L throughput [steps/s] (best of 3, robots preloaded).

    The program: ``replace_steps`` random joint steps, uniform in ±0.5 rad (j3 ±0.3 rad) around
    the zero pose (a few per cent of them are unreachable or flagged; they are timed too).
    """
    try:
        programs = importlib.import_module("pa10ctl.replacement.conversion")
    except ImportError as exc:
        return {"steps_per_s": None,
                "reason": f"pa10ctl.replacement.conversion is not available: {exc}"}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        source, target = load("ux150"), load("bx100l")
    rng = np.random.default_rng(2)
    n = st.replace_steps
    q = rng.uniform(-0.5, 0.5, (n, 6))
    q[:, 2] = rng.uniform(-0.3, 0.3, n)
    out: dict[str, Any] = {"steps": n, "source": "ux150", "target": "bx100l"}
    for mode in ("thesis", "exact"):
        best = math.inf
        ok = 0.0
        for _ in range(3):
            t0 = time.perf_counter()
            conv = programs.convert(q, source, target, mode)
            best = min(best, time.perf_counter() - t0)
            ok = float(np.mean(conv.ok))
        key = "steps_per_s" if mode == "thesis" else f"steps_per_s_{mode}"
        out[key] = n / best
        out[f"ok_fraction_{mode}"] = ok
    return out


def _scaling_state(robot: Robot, rng: np.random.Generator) -> tuple[Array, Array, Array]:
    m = robot.model
    q = pin.integrate(m, pin.neutral(m), rng.uniform(-0.3, 0.3, m.nv))
    return q, rng.uniform(-0.5, 0.5, m.nv), rng.uniform(-1.0, 1.0, m.nv)


def _scaling_row(robot: Robot, st: BenchSettings, rng: np.random.Generator) -> dict[str, Any]:
    """RNEA, CRBA, ABA and a computed-torque step (crba + nle + M u) on one robot [µs]."""
    m, d = robot.model, robot.data
    q, v, a = _scaling_state(robot, rng)
    q_des = pin.integrate(m, q, 0.01 * a)
    err = np.empty(m.nv)

    def step() -> Array:
        M = pin.crba(m, d, q)
        n = pin.nonLinearEffects(m, d, q, v)
        err[:] = pin.difference(m, q, q_des)
        return M @ (a + _KD * (0.0 - v) + _KP * err) + n

    row: dict[str, Any] = {
        "nq": robot.nq,
        "nv": robot.nv,
        "rnea_us": time_us(lambda: pin.rnea(m, d, q, v, a), st.repeats, st.number),
        "crba_us": time_us(lambda: pin.crba(m, d, q), st.repeats, st.number),
        "aba_us": time_us(lambda: pin.aba(m, d, q, v, a), st.repeats, st.number),
        "step_us": time_us(step, st.repeats, st.number),
    }
    row.update(_scaling_controllers(robot, q, v, q_des, st))
    return row


def _scaling_controllers(robot: Robot, q: Array, v: Array, q_des: Array,
                         st: BenchSettings) -> dict[str, float | None]:
    """The real joint-space and operational-space controllers' steps on any robot [µs].

    ``None`` where a controller does not apply (e.g. operational space on a floating base).
    """
    out: dict[str, float | None] = {"joint_inverse_dynamics_us": None,
                                    "operational_space_us": None}
    try:
        from pa10ctl.control.joint_inverse_dynamics import JointInverseDynamics
        from pa10ctl.control.operational_space import OperationalSpaceInverseDynamics
        from pa10ctl.trajectory import CartesianLine, JointPolynomial
    except ImportError:
        return out
    tau, wrench = np.zeros(robot.nv), np.zeros(6)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            jid = JointInverseDynamics(robot, JointPolynomial(q, q_des, 5.0), _KP, _KD)
            jid.reset(q, v)
            out["joint_inverse_dynamics_us"] = time_us(
                lambda: jid.compute(2.0, q, v, wrench, tau), st.repeats, st.number)
        except Exception:  # noqa: BLE001 - not applicable to this robot
            pass
        try:
            if robot.nq != robot.nv:
                raise InputError("robot", "a fixed-base arm", robot.name)
            pin.framesForwardKinematics(robot.model, robot.data, q)
            oMt = robot.data.oMf[robot.tool_frame_id]
            line = CartesianLine(oMt.translation, oMt.translation + [0.0, 0.0, 0.1],
                                 oMt.rotation, 5.0)
            osc = OperationalSpaceInverseDynamics(robot, line, _KP, _KD)
            osc.reset(q, v)
            out["operational_space_us"] = time_us(
                lambda: osc.compute(2.0, q, v, wrench, tau), st.repeats, st.number)
        except Exception:  # noqa: BLE001 - not applicable to this robot
            pass
    return out


def _scaling_figures(st: BenchSettings, names: tuple[str, ...],
                     done: Callable[[], None] = lambda: None) -> dict[str, Any]:
    """The DOF-scaling table, one row per robot (``done()`` after each)."""
    out: dict[str, Any] = {}
    rng = np.random.default_rng(1)
    for name in names:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            robot = load(name)
        out[name] = _scaling_row(robot, st, rng)
        done()
    return out


# -- the whole bench -----------------------------------------------------------------------
def run_bench(quick: bool = False, settings: BenchSettings | None = None,
              scaling_robots: tuple[str, ...] = SCALING_ROBOTS,
              progress: Callable[[int, int], None] | None = None) -> dict[str, Any]:
    """Measure every figure; returns a JSON-ready dict (see the module docstring for keys).

    Args:
        quick: fewer repetitions and shorter simulations (whole bench under ~20 s).
        settings: explicit settings (overrides ``quick``).
        scaling_robots: robots of the DOF-scaling table.
        progress: called as ``progress(done, total)`` after each step of the bench (the RTB
            check and the cases, each timed case, the simulations, the conversion, each
            scaling robot); ``total`` is the same in every call and the last call has
            ``done == total``.
    """
    st = settings or (BenchSettings.quick() if quick else BenchSettings())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        robot = load(BENCH_ROBOT)
    check = check_rtb(robot)
    twin = rtb_robot(robot.description) if check.available and robot.description else None
    s = _random_state(robot)
    generic = _generic_cases(robot, twin, s)
    cases = _controller_cases(robot, twin, s) or generic
    references = generic if cases is not generic else []
    steps = _Steps(1 + len(cases) + len(references) + 3 + len(scaling_robots), progress)
    steps.done()
    controllers = _time_cases(cases, st, steps.done)
    reference = _time_cases(references, st, steps.done)
    sim = _sim_figures(robot, st)
    steps.done()
    replace = _replace_figures(st)
    steps.done()
    startup = startup_ratios(st.startup, repeats=st.startup_repeats)
    steps.done()
    return {
        "machine": machine_info(),
        "settings": {**asdict(st), "quick": quick},
        "robot": BENCH_ROBOT,
        "rtb": asdict(check),
        "controllers": controllers,
        "reference_steps": reference,
        "sim": sim,
        "replace": replace,
        "scaling": _scaling_figures(st, scaling_robots, steps.done),
        "startup": {name: {**asdict(r), "met": r.met} for name, r in startup.items()},
    }


class _Steps:
    """Counts the finished steps of the bench and reports them to a ``progress`` callback."""

    def __init__(self, total: int, progress: Callable[[int, int], None] | None) -> None:
        self.total = total
        self.count = 0
        self.progress = progress

    def done(self) -> None:
        self.count += 1
        if self.progress is not None:
            self.progress(self.count, self.total)


def _time_cases(cases: list[_Case], st: BenchSettings,
                done: Callable[[], None] = lambda: None) -> dict[str, Any]:
    """Step, floor and RTB timings of each case (``done()`` after each)."""
    controllers: dict[str, Any] = {}
    for case in cases:
        step, floor = time_us_interleaved([case.step, case.floor], st.repeats, st.number)
        python_step = python_floor = None
        if case.native_step is not None and case.native_floor is not None:
            python_step, python_floor = step, floor
            step, floor = _native_interleaved(case.native_step, case.native_floor, st)
        rtb_us = None
        rtb_repeats, rtb_number = max(3, st.repeats // 4), max(5, st.number // 20)
        if case.rtb_step is not None:
            rtb_us = time_us(case.rtb_step, rtb_repeats, rtb_number)
        rtb_floor = None
        if case.rtb_step is None and case.rtb_calls is not None:
            # The controller's own arithmetic (step - floor) plus the RTB's dynamics calls.
            rtb_floor = time_us(case.rtb_calls, rtb_repeats, rtb_number)
            # the arithmetic of the Python step (the oracle's, when there is a native twin)
            arithmetic = (python_step - python_floor if python_step is not None
                          and python_floor is not None else step - floor)
            rtb_us = max(arithmetic, 0.0) + rtb_floor
        timing: dict[str, Any] = asdict(StepTiming(
            step_us=step, floor_us=floor, ratio_to_floor=step / floor, rtb_step_us=rtb_us,
            speedup_vs_rtb=None if rtb_us is None else rtb_us / step, source=case.source))
        if python_step is not None:
            timing["python_step_us"] = python_step
            timing["python_floor_us"] = python_floor
            timing["speedup_vs_python"] = python_step / step
        if case.python_call is not None and case.native_step is not None:
            # the native step called from Python (what a user's own loop pays per call)
            timing["python_call_us"] = time_us(case.python_call, st.repeats, st.number)
        if rtb_floor is not None:
            # The best speed-up any arithmetic could give: RTB calls / Pinocchio calls.
            timing["rtb_floor_us"] = rtb_floor
            timing["floor_speedup_vs_rtb"] = rtb_floor / floor
        if case.calls:
            timing["pinocchio_calls"] = case.calls
        controllers[case.name] = timing
        done()
    return controllers


def _native_interleaved(step: Callable[[int], float], floor: Callable[[int], float],
                        st: BenchSettings) -> tuple[float, float]:
    """Medians of the native step and floor [µs], samples taken in turn (``number`` calls each,
    timed inside the extension)."""
    number = max(st.number, 1000)
    step(number)
    floor(number)
    steps, floors = [], []
    for _ in range(st.repeats):
        steps.append(step(number))
        floors.append(floor(number))
    return statistics.median(steps), statistics.median(floors)


# -- text output ---------------------------------------------------------------------------
TARGETS = {"ratio_to_floor": 1.5, "speedup_vs_rtb": 30.0, "speedup_vs_rtb_joint": 15.0,
           "rtf_rk4": 40.0, "rtf_passive": 60.0, "steps_per_s": 1e5}
"""The issue's targets (native core): step <= 1.5x its native floor, >= 30x faster than the RTB
(>= 15x for joint inverse dynamics and PD + gravity, whose RTB step is one compiled ``rne``),
experiment C >= 40x real time with RK4 at 1 ms, the passive fall >= 60x, program conversion
>= 100 000 steps/s."""


def _fmt(x: float | None, spec: str = ".1f") -> str:
    return "n/a" if x is None else format(x, spec)


def format_bench(result: dict[str, Any]) -> str:
    """A plain-text report of :func:`run_bench`'s result, with the targets met or missed."""
    m = result["machine"]
    lines = [f"machine: {m['cpu']}, {m['cores']} cores, Python {m['python']}, "
             f"numpy {m['numpy']}, pinocchio {m['pinocchio']}"]
    rtb = result["rtb"]
    if rtb["available"]:
        lines.append(f"RTB {rtb['version']} model of {rtb['robot']} equal to ours: "
                     f"{rtb['equal']} (max err M {rtb['max_err_M']:.1e}, RNEA "
                     f"{rtb['max_err_rnea']:.1e}, J {rtb['max_err_J']:.1e})")
    else:
        lines.append(f"RTB not available: {rtb['reason']}")
    lines.append(f"\ncontrol step on {result['robot']} [us]{'':18s}step    floor  ratio      RTB"
                 "  speedup   Python")
    rows = list(result["controllers"].items())
    rows += [(f"{k} (reference)", v) for k, v in result.get("reference_steps", {}).items()]
    for name, c in rows:
        lines.append(f"  {name:36s} {c['step_us']:8.1f} {c['floor_us']:8.1f} "
                     f"{c['ratio_to_floor']:6.2f} {_fmt(c['rtb_step_us']):>8s} "
                     f"{_fmt(c['speedup_vs_rtb']):>8s} {_fmt(c.get('python_step_us')):>8s}")
    sim = result["sim"]
    lines.append("")
    for label, key in (("real-time factor: experiment C (RK4, 1 kHz)", ""),
                       ("  per CPU time: experiment C", "_cpu"),
                       ("  Python loop and laws: experiment C", "_python")):
        if f"rtf_rk4{key}" in sim:
            lines.append(f"{label} {sim[f'rtf_rk4{key}']:.1f}x, "
                         f"passive fall {sim[f'rtf_passive{key}']:.1f}x")
    rep = result["replace"]
    lines.append(f"program conversion: {_fmt(rep.get('steps_per_s'), '.0f')} steps/s"
                 + (f" ({rep['reason']})" if rep.get("reason") else ""))
    lines.append("\nscaling [us]   nv    RNEA    CRBA     ABA    step  jointID    opspace")
    for name, r in result["scaling"].items():
        lines.append(f"  {name:10s} {r['nv']:4d} {r['rnea_us']:7.1f} {r['crba_us']:7.1f} "
                     f"{r['aba_us']:7.1f} {r['step_us']:7.1f} "
                     f"{_fmt(r.get('joint_inverse_dynamics_us')):>8s} "
                     f"{_fmt(r.get('operational_space_us')):>10s}")
    startup = {name: StartupRatio(**{k: v for k, v in r.items() if k != "met"})
               for name, r in result.get("startup", {}).items()}
    if startup:
        lines.append("\n" + format_startup(startup).rstrip("\n"))
    return "\n".join(lines)
