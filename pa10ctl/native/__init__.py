"""The native core: the shipped control laws and the simulation loop, compiled against Pinocchio.

``pa10ctl.native._core`` is a C++17 extension (nanobind) built by ``pip install -e .`` against the
libpinocchio that the ``pin`` wheel ships. It holds its own ``pinocchio::Model``, rebuilt here from
the Python ``pin.Model`` (joints, placements, inertias, frames, armature, gravity, limits), so the
URDF/TOML path stays in Python.

The shipped controller classes (:mod:`pa10ctl.control`) build their native twin at construction
and call it at every step; :func:`pa10ctl.simulation.simulate` runs the whole loop natively when the
controller and the environment are shipped ones (see :mod:`pa10ctl.simulation.compiled`). The Python
versions of the laws stay as the test oracle (``controller.python_oracle()``).

Everything a user can get wrong is checked in Python before native code runs, with the same typed
errors as the Python path, and the bindings check again every array they are handed (sizes against
the model; a control step's ``q``, ``v``, ``wrench`` and ``out`` must be one-dimensional,
C-contiguous float64 arrays of the controller's sizes, ``out`` writable: anything else raises
:class:`~pa10ctl.errors.InputError` from :func:`check_step_arrays`' rule before a byte is read or
written).

The native model is a copy of the Python ``pin.Model``. :func:`native_model` keeps, next to it, a
``pin.Model`` copy of the values it was built from and compares it with the live model whenever a
compiled path starts (every native control step, :meth:`~pa10ctl.control.base.Controller.reset`,
the compiled simulation loop; ``pin.Model.__eq__``, ~2 us): a model changed in place (gravity,
inertias, placements, armature, limits) is copied again into the same native model, which every
controller built on it shares, so the compiled laws and the plant always use the values the Python
ones use. A model whose structure changed (other joints or frames) is refused.
"""

from __future__ import annotations

import math
from typing import Any, NoReturn

import numpy as np
import numpy.typing as npt
import pinocchio as pin  # loads libpinocchio (the library the extension links) first

from pa10ctl.errors import InputError

try:
    from pa10ctl.native import _core  # type: ignore[attr-defined]
except ImportError as exc:  # pragma: no cover - only without a built extension
    _core = None  # type: ignore[assignment]
    _IMPORT_ERROR: ImportError | None = exc
else:
    _IMPORT_ERROR = None

__all__ = ["SUPPORTED_JOINTS", "available", "check_step_arrays", "check_step_time", "core",
           "native_model", "refuse_step_array"]

Array = npt.NDArray[np.float64]

#: joint types the native model can hold (revolute about x/y/z or any axis, unbounded revolute,
#: prismatic about x/y/z or any axis)
SUPPORTED_JOINTS = (
    "JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned",
    "JointModelRUBX", "JointModelRUBY", "JointModelRUBZ",
    "JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned",
)

_LAWS = {"linear": 0, "cubic": 1, "quintic": 2}

#: False: controllers built from now on get no native twin and ``simulate`` takes the Python loop
#: (the equality tests and the bench's Python timings switch it)
ENABLED = True


def available() -> bool:
    """True when the compiled extension could be imported."""
    return _core is not None and ENABLED


def core() -> Any:
    """The extension module ``pa10ctl.native._core``.

    Raises:
        ImportError: the extension is not built (reinstall with ``pip install -e .``).
    """
    if _core is None:
        raise ImportError("pa10ctl's native core is not built; reinstall with `pip install -e .` "
                          f"(a C++17 compiler is needed): {_IMPORT_ERROR}")
    return _core


def _placement_row(M: pin.SE3) -> Array:
    return np.concatenate([np.asarray(M.rotation).reshape(9), np.asarray(M.translation)])


def _inertia_row(inertia: pin.Inertia) -> Array:
    return np.concatenate([[float(inertia.mass)], np.asarray(inertia.lever),
                           np.asarray(inertia.inertia).reshape(9)])


def _axis(joint: Any) -> Array:
    kind = joint.shortname()
    if kind in ("JointModelRevoluteUnaligned", "JointModelPrismaticUnaligned"):
        return np.array(joint.extract().axis, dtype=float)
    return np.zeros(3)


def unsupported_joints(model: pin.Model) -> list[str]:
    """Names and types of the joints of ``model`` the native core cannot hold."""
    return [f"{model.names[j]} ({model.joints[j].shortname()})" for j in range(1, model.njoints)
            if model.joints[j].shortname() not in SUPPORTED_JOINTS]


def _model_rows(model: pin.Model) -> tuple[Any, ...]:
    """The arguments of the native ``Model`` (and of its ``assign``) for ``model``."""
    joints = range(1, model.njoints)
    frames = range(1, model.nframes)  # frame 0 ("universe") exists in every model
    return (
        [model.joints[j].shortname() for j in joints],
        np.array([_axis(model.joints[j]) for j in joints]).reshape(-1, 3),
        [int(model.parents[j]) for j in joints],
        np.array([_placement_row(model.jointPlacements[j]) for j in joints]).reshape(-1, 12),
        [str(model.names[j]) for j in joints],
        np.array([_inertia_row(model.inertias[j]) for j in joints]).reshape(-1, 13),
        [str(model.frames[f].name) for f in frames],
        [int(model.frames[f].parentJoint) for f in frames],
        [int(model.frames[f].parentFrame) for f in frames],
        [int(model.frames[f].type) for f in frames],
        np.array([_placement_row(model.frames[f].placement) for f in frames]).reshape(-1, 12),
        np.array([_inertia_row(model.frames[f].inertia) for f in frames]).reshape(-1, 13),
        np.array(model.armature, dtype=float),
        np.array(model.gravity.vector, dtype=float),
        np.array(model.effortLimit, dtype=float),
        np.array(model.velocityLimit, dtype=float),
        np.array(model.lowerPositionLimit, dtype=float),
        np.array(model.upperPositionLimit, dtype=float),
    )


def build_model(model: pin.Model) -> Any:
    """A native ``pinocchio::Model`` equal to ``model`` (a new one at each call).

    Raises:
        InputError: ``model`` has joints the native core does not support (mimic, free-flyer,
            spherical, ...); the caller then stays on the Python path.
    """
    bad = unsupported_joints(model)
    if bad:
        raise InputError("robot", f"joints of the types {', '.join(SUPPORTED_JOINTS)} for the "
                         "native core", ", ".join(bad))
    return core().Model(*_model_rows(model))


class NativeSource:
    """A native model and the ``pin.Model`` it copies, kept equal (see the module docstring).

    Attributes:
        model: the live Python model.
        native: the native model built from it (shared by every controller built on it).
    """

    def __init__(self, model: pin.Model) -> None:
        self.model = model
        self.native = build_model(model)
        self._values = pin.Model(model)  # the values the native model holds

    def sync(self) -> Any:
        """The native model, with the live model's values copied in first if they changed.

        Raises:
            InputError: the model's structure changed (other joints or frames).
        """
        if self.changed():
            self.native.assign(build_model(self.model))
            self._values = pin.Model(self.model)
        return self.native

    def changed(self) -> bool:
        """True when the live model's values differ from the native model's (~2 us)."""
        return not self._values == self.model  # pin.Model.__eq__: every field, in C++


def native_source(robot: Any) -> NativeSource:
    """The :class:`NativeSource` of a :class:`~pa10ctl.model.Robot`, built once and kept on the
    robot (keyed by the ``pin.Model`` object: a robot whose model is replaced gets a new one)."""
    cached = robot.__dict__.get("_native_model")
    if cached is not None and cached.model is robot.model:
        return cached  # type: ignore[no-any-return]
    built = NativeSource(robot.model)
    robot.__dict__["_native_model"] = built
    return built


def native_model(robot: Any) -> Any:
    """The native model of a :class:`~pa10ctl.model.Robot`, equal to ``robot.model`` now (its
    values copied in again if they changed since it was built; see the module docstring)."""
    return native_source(robot).sync()


def check_step_time(t: object) -> None:
    """The time of one control step (``Controller.compute``): a finite real number [s].

    Raises:
        InputError: a string, ``None``, a boolean, NaN or an infinity.
    """
    if isinstance(t, (bool, np.bool_)) or not isinstance(t, (int, float, np.integer, np.floating)) \
            or not math.isfinite(t):
        raise InputError("t", "a finite time [s]", repr(t)[:80])


def check_step_arrays(nq: int, nv: int, q: object, v: object, wrench: object,
                      out: object) -> None:
    """The rule for the arrays of one control step (``Controller.compute``): ``q`` (nq,),
    ``v`` (nv,), ``wrench`` (6,) and ``out`` (nv,) one-dimensional C-contiguous float64 NumPy
    arrays, ``out`` writable (it is written in place).

    Raises:
        InputError: naming the first argument that breaks it, what was expected and what was
            received.
    """
    for argument, value, size, writable in (("q", q, nq, False), ("v", v, nv, False),
                                            ("wrench", wrench, 6, False), ("out", out, nv, True)):
        if not (isinstance(value, np.ndarray) and value.dtype == np.float64
                and value.shape == (size,) and value.flags.c_contiguous
                and (value.flags.writeable or not writable)):
            refuse_step_array(argument, value, size, writable)


def refuse_step_array(argument: str, value: object, size: int, writable: bool) -> NoReturn:
    """Raise the :class:`~pa10ctl.errors.InputError` of a control-step array that breaks the
    rule of :func:`check_step_arrays` (the native step calls it for the same rule)."""
    expected = f"a C-contiguous float64 NumPy array of shape ({size},)"
    if writable:
        expected += ", writable (written in place)"
    if isinstance(value, np.ndarray):
        received = f"a {value.dtype} array of shape {value.shape}"
        if not value.flags.c_contiguous:
            received += ", not C-contiguous"
        if writable and not value.flags.writeable:
            received += ", read-only"
    else:
        received = f"a {type(value).__name__}"
    raise InputError(argument, expected, received)


def law_code(law: str) -> int:
    """The native code of a time law name (``"linear"``, ``"cubic"``, ``"quintic"``)."""
    return _LAWS[law]
