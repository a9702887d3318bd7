"""The ``pa10ctl`` command line.

Each subcommand is a plain function that calls the library and prints text (every quantity with
its unit, every pose with its frames) or JSON. ``main(argv)`` returns the exit status: 0 on
success, 1 on a pa10ctl error (one line naming the file or argument and what was expected, no
traceback unless ``--debug``), 2 on bad arguments: wrong count or type of values, a value out of
its range (a usage line and one error line), 130 on Ctrl-C.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import sys
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from pa10ctl.errors import InputError, InputFileError, Pa10ctlError, Pa10ctlWarning
from pa10ctl.support.arrays import DEG
from pa10ctl.support.text import terminal_text

__all__ = ["get_argument_parser", "main", "run"]


def _jsonable(x: Any) -> Any:
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    return x


def _print_json(data: dict[str, Any]) -> None:
    print(json.dumps(_jsonable(data), indent=2))


# -- argument types: a bad value is a usage error (exit 2) that says what was expected -------
class _Usage(Exception):
    """A bad argument value found after parsing (wrong count of joint values, ...): exit 2."""


_T = TypeVar("_T")


def _received(text: str) -> str:
    return terminal_text(repr(text))


def _convert(text: str, convert: Callable[[str], _T], what: str) -> _T:
    """``convert(text)`` with ``_`` allowed as digit separator; an argparse error naming
    ``what`` was expected when ``convert`` refuses the text."""
    try:
        return convert(text.replace("_", ""))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {what}, received {_received(text)}") from None


def _number(text: str) -> float:
    """A finite number (``_`` allowed as digit separator)."""
    value = _convert(text, float, "a number")
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(
            f"expected a finite number, received {_received(text)}")
    return value


def _bounded(low: float | None, high: float | None = None, *, open_low: bool = False,
             unit: str = "") -> Callable[[str], float]:
    """A finite number in ``[low, high]`` (``(low, high]`` with ``open_low``)."""
    what = "a number"
    if low is not None and high is not None:
        what = f"a number in {'(' if open_low else '['}{low:g}, {high:g}]"
    elif low is not None:
        what = f"a number {'>' if open_low else '>='} {low:g}"
    what += f" {unit}" if unit else ""

    def parse(text: str) -> float:
        value = _number(text)
        if ((low is not None and (value < low or (open_low and value == low)))
                or (high is not None and value > high)):
            raise argparse.ArgumentTypeError(f"expected {what}, received {_received(text)}")
        return value

    parse.__name__ = what  # argparse names the type in its messages
    return parse


def _integer(low: int, high: int) -> Callable[[str], int]:
    """An integer in ``[low, high]`` (digits only: ``1e20`` is refused, not rounded)."""
    what = f"an integer in [{low}, {high}]" if high < 2**32 else f"an integer >= {low} " \
        f"(below 2^{high.bit_length()})"

    def parse(text: str) -> int:
        value = _convert(text, int, what)
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"expected {what}, received {_received(text)}")
        return value

    parse.__name__ = "integer"
    return parse


def _path(text: str) -> str:
    """A non-empty path without NUL characters."""
    if not text.strip() or "\x00" in text:
        raise argparse.ArgumentTypeError(
            f"expected a file or folder path, received {_received(text)}")
    return text


_SCHEDULER = re.compile(r"^(?:(?:tcp|tls|ucx|ws|wss)://)?(?:[A-Za-z0-9_.-]+|\[[0-9A-Fa-f:]+\])"
                        r":[0-9]{1,5}$")


def _scheduler(text: str) -> str:
    """A Dask scheduler address, ``tcp://HOST:PORT`` (or ``HOST:PORT``)."""
    if not _SCHEDULER.match(text) or not 0 < int(text.rsplit(":", 1)[1]) < 65536:
        raise argparse.ArgumentTypeError(
            f"expected a Dask scheduler address such as tcp://HOST:8786, received "
            f"{_received(text)}")
    return text


ROBOT_HELP = "pa10, pa10_7c, ux150, bx100l, a .toml/.urdf path, or an example-robot-data name"
"""What a ``robot`` argument accepts (the robot commands and ``view``)."""
MAX_SKEW_SAMPLES = 100_000
"""``skew --samples`` bound (about 1 ms per state for the PA10)."""
MAX_SEED = 2**64 - 1
MAX_LOG_ROWS = 1_000_000
"""``simulate``: at most this many logged control steps (~0.66 kB each, so ~0.66 GB)."""
MAX_INTEGRATION_STEPS = 10_000_000
"""``simulate``: at most this many integration steps (a few minutes of RK4)."""
LOG_ROW_BYTES = 8 * (1 + 2 * 7 + 4 * 7 + 4 * 3 + 9 + 2 * 6 + 1 + 4) + 7
"""Bytes of one SimLog row of a 7-joint arm: t, q, q_des, v, v_des, tau, tau_command, four
3-vectors, the rotation, two wrenches, energy, four monitors and the saturation flags."""


# -- text output for people ------------------------------------------------------------------
def _num(x: float, digits: int = 6) -> str:
    """Fixed-point text without "-0"."""
    x = float(x)
    if abs(x) < 0.5 * 10.0 ** -digits:
        x = 0.0
    return f"{x:.{digits}f}"


def _sci(x: float) -> str:
    return f"{float(x):.3g}"


def _table(header: Sequence[str], rows: Sequence[Sequence[str]], indent: str = "  ",
           text_last: bool = False) -> str:
    """Columns right-aligned to their widest cell; the first column (and with ``text_last`` the
    last) left-aligned."""
    cells = [list(header), *[list(r) for r in rows]]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    left = {0, len(header) - 1} if text_last else {0}
    lines = []
    for r in cells:
        parts = [c.ljust(w) if i in left else c.rjust(w)
                 for i, (c, w) in enumerate(zip(r, widths, strict=True))]
        lines.append((indent + "  ".join(parts)).rstrip())
    return "\n".join(lines)


def _labelled(names: Sequence[str], values: Any, digits: int = 6) -> str:
    return ", ".join(f"{n} {_num(v, digits)}" for n, v in zip(names, values, strict=True))


def _joint_units(robot: Any) -> tuple[list[str], list[bool]]:
    """Moving joint names (terminal-safe) in velocity order and whether each is revolute."""
    names, revolute = [], []
    for jid in range(1, robot.model.njoints):
        joint = robot.model.joints[jid]
        for _ in range(joint.nv):
            names.append(terminal_text(str(robot.model.names[jid])))
            revolute.append("P" not in joint.shortname())
    return names, revolute


def _q_unit(revolute: Sequence[bool], deg: bool) -> str:
    angle = "deg" if deg else "rad"
    if all(revolute):
        return angle
    return "m" if not any(revolute) else f"{angle} or m"


# -- subcommands -----------------------------------------------------------------------------
def cmd_urdf(args: argparse.Namespace) -> int:
    from pa10ctl.description.urdf import write_urdf
    from pa10ctl.tools.generate import check_urdfs, write_urdfs

    if (args.check or args.write) and (args.description or args.output):
        raise _Usage("--check and --write take no DESCRIPTION or -o")
    if args.check:
        result = check_urdfs()
        if result.ok:
            print("urdf/ is up to date")
            return 0
        for name in result.differing:
            print(f"urdf/{name} differs from its description; run `pa10ctl urdf --write`")
        for name in result.missing:
            print(f"urdf/{name} is missing; run `pa10ctl urdf --write`")
        return 1
    if args.write:
        written = write_urdfs()
        print("wrote " + ", ".join(str(p) for p in written) if written else "wrote nothing")
        return 0
    if args.description is None:
        raise _Usage("DESCRIPTION (a .toml file) is required, or --check / --write")
    out = Path(args.output) if args.output else Path(args.description).with_suffix(".urdf")
    if not out.parent.exists():
        raise InputError("-o", "a path in an existing folder", str(out))
    write_urdf(args.description, out)
    print(f"wrote {out}")
    return 0


def cmd_mjcf(args: argparse.Namespace) -> int:
    from pa10ctl.engines.mjcf import write_mjcf

    out = write_mjcf(args.robot, args.output)
    print(f"wrote {out}")
    return 0


def _robot(args: argparse.Namespace) -> Any:
    from pa10ctl.model import load

    return load(args.robot)


def _warn_outside_limits(robot: Any, q: np.ndarray) -> None:
    """FK and dynamics are defined beyond the joint limits: evaluate, but say so."""
    from pa10ctl.errors import JointLimitError

    try:
        robot.check_limits(robot.check_q(q, "Q"))
    except JointLimitError as exc:
        warnings.warn(f"{exc} (evaluated anyway)", Pa10ctlWarning, stacklevel=2)


def _joint_values(robot: Any, values: Sequence[float], what: str, size: int,
                  names: Sequence[str]) -> np.ndarray:
    """``values`` as a vector of ``size``, or a usage error naming the joints."""
    if len(values) != size:
        raise _Usage(f"{what}: expected {size} values for robot '{terminal_text(robot.name)}' "
                     f"({', '.join(names)}), received {len(values)}")
    return np.array(values, dtype=float)


_THESIS_JOINTS = [f"theta{i}" for i in range(1, 7)]


def _pose_text(robot: Any, pose: Any, thesis: bool, deg: bool) -> str:
    k, unit = (1.0 / DEG, "deg") if deg else (1.0, "rad")
    if thesis:
        frames = ("thesis frame {6}", "thesis frame {0}")
    else:
        frames = (f"tool frame '{terminal_text(robot.tool_frame)}'",
                  "the base frame (the model's world frame)")
    short = ("{6}", "{0}") if thesis else ("tool", "base")
    R = np.asarray(pose.rotation)
    rows = [[f"{axis}", *(_num(R[i, j]) for j in range(3))] for i, axis in enumerate("xyz")]
    return "\n".join([
        f"robot {terminal_text(robot.name)}: pose of {frames[0]} in {frames[1]}",
        f"  position [m]: x {_num(pose.position[0])}, y {_num(pose.position[1])}, "
        f"z {_num(pose.position[2])}",
        f"  ZYZ Euler angles [{unit}]: phi {_num(pose.zyz[0] * k)}, theta {_num(pose.zyz[1] * k)},"
        f" psi {_num(pose.zyz[2] * k)}",
        f"  rotation matrix (columns: the {short[0]} frame's axes in the {short[1]} frame):",
        _table(["", "x", "y", "z"], rows, indent="    ")])


def cmd_fk(args: argparse.Namespace) -> int:
    from pa10ctl import kinematics

    robot = _robot(args)
    names, revolute = _joint_units(robot)
    scale = DEG if args.deg else 1.0
    if args.thesis:
        from pa10ctl.robots import pa10 as pa10_thesis

        q = _joint_values(robot, args.q, "Q", 6, _THESIS_JOINTS) * scale
        pose = pa10_thesis.fk_thesis_pose(robot, q)
        _warn_outside_limits(robot, pa10_thesis.thesis_to_native(q))
    else:
        if robot.nq != robot.nv:
            names = [f"q{i + 1}" for i in range(robot.nq)]
        q = _joint_values(robot, args.q, "Q", robot.nq, names)
        q = q * np.where(revolute, scale, 1.0) if robot.nq == robot.nv else q * scale
        pose = kinematics.fk(robot, q)
        _warn_outside_limits(robot, q)
    if args.json:
        k = 1.0 / DEG if args.deg else 1.0
        _print_json({"position": pose.position, "rotation": pose.rotation, "zyz": pose.zyz * k})
    else:
        print(_pose_text(robot, pose, args.thesis, args.deg))
    return 0


def cmd_ik(args: argparse.Namespace) -> int:
    from pa10ctl.robots import pa10 as pa10_thesis

    robot = _robot(args)
    xyz = np.array(args.xyz, dtype=float)
    zyz = np.array(args.zyz, dtype=float) * (DEG if args.deg else 1.0)
    result = pa10_thesis.ik_all(robot, xyz, zyz, thesis=args.thesis)
    k, unit = (1.0 / DEG, "deg") if args.deg else (1.0, "rad")
    if args.json:
        _print_json({"solutions": [np.asarray(s.q) * k for s in result],
                     "branches": [s.branch for s in result],
                     "near_singular": [s.near_singular for s in result]})
        return 0
    names = _THESIS_JOINTS if args.thesis else _joint_units(robot)[0]
    frames = ("thesis frame {6}", "thesis frame {0}") if args.thesis else (
        f"tool frame '{terminal_text(robot.tool_frame)}'", "the base frame")
    print(f"robot {terminal_text(robot.name)}: {len(result)} IK solution"
          f"{'' if len(result) == 1 else 's'} for {frames[0]} in {frames[1]} at position [m] "
          f"({', '.join(_num(x) for x in xyz)}), ZYZ [{unit}] "
          f"({', '.join(_num(a * k) for a in zyz)})")
    header = ["#", *(f"{n} [{unit}]" for n in names), "sigma_min", "branch"]
    rows = [[str(i + 1), *(_num(x * k, 4) for x in s.q), _sci(s.sigma_min),
             s.branch + (" (near singular)" if s.near_singular else "")]
            for i, s in enumerate(result)]
    print(_table(header, rows, text_last=True))
    return 0


def cmd_dynamics(args: argparse.Namespace) -> int:
    from pa10ctl import dynamics

    robot = _robot(args)
    names, revolute = _joint_units(robot)
    if robot.nq != robot.nv:
        raise InputError("ROBOT", "a robot with one configuration value per velocity "
                         "(no continuous or free joints)", f"nq {robot.nq}, nv {robot.nv}")
    scale = np.where(revolute, DEG if args.deg else 1.0, 1.0)
    q = _joint_values(robot, args.q, "Q", robot.nq, names) * scale
    v = np.zeros(robot.nv) if args.v is None else _joint_values(
        robot, args.v, "--v", robot.nv, names) * scale
    q = robot.check_q(q, "Q")
    _warn_outside_limits(robot, q)
    terms = dynamics.terms(robot, q, v)
    if args.json:
        _print_json({"M": terms.M, "C": terms.C, "g": terms.g, "nle": terms.nle})
        return 0
    unit_q = _q_unit(revolute, args.deg)
    tau = "N m" if all(revolute) else ("N" if not any(revolute) else "N m or N")
    mixed = "" if all(revolute) else " (rows/columns of prismatic joints in kg m or kg)"
    qs = np.asarray(args.q, dtype=float)
    vs = np.zeros(robot.nv) if args.v is None else np.asarray(args.v, dtype=float)
    print(f"robot {terminal_text(robot.name)} at q [{unit_q}]: {_labelled(names, qs, 4)}")
    print(f"  v [{unit_q}/s]: {_labelled(names, vs, 4)}")
    print(f"M(q), joint-space mass matrix [kg m^2]{mixed}:")
    print(_table(["", *names], [[n, *(_num(x) for x in row)] for n, row in zip(
        names, terms.M, strict=True)], indent="    "))
    print(f"C(q, v), Coriolis and centrifugal matrix [kg m^2/s]{mixed}:")
    print(_table(["", *names], [[n, *(_num(x) for x in row)] for n, row in zip(
        names, terms.C, strict=True)], indent="    "))
    print(f"g(q), gravity torques [{tau}]: {_labelled(names, terms.g)}")
    print(f"nle = C(q, v) v + g(q) [{tau}]: {_labelled(names, terms.nle)}")
    return 0


def cmd_skew(args: argparse.Namespace) -> int:
    from pa10ctl import dynamics

    robot = _robot(args)
    result = dynamics.skew_check(robot, samples=args.samples, seed=args.seed)
    if args.json:
        _print_json({"max_residual": result.max_residual, "samples": result.samples,
                     "relative": result.relative})
        return 0
    print(f"robot {terminal_text(robot.name)}: N = Mdot - 2C over {result.samples} random "
          f"states (seed {args.seed})")
    print(f"  max |N + N^T|: {result.max_residual:.3g} kg m^2/s")
    print(f"  relative to max |Mdot| + 2 max |C|: {result.relative:.3g}")
    return 0


def _pose_option(values: Sequence[float] | None) -> np.ndarray | None:
    """``X Y Z R P Y`` [mm, deg] (thesis RPY) -> ``[m, rad]``, or None."""
    if values is None:
        return None
    pose = np.array(values, dtype=float)
    return np.concatenate([pose[:3] / 1000.0, pose[3:] * DEG])


def _torque_options(args: argparse.Namespace) -> Any:
    """``replace --torques``: the payload, timing and plot of the torque comparison."""
    from pa10ctl.dynamics.closed_chain import Payload
    from pa10ctl.replacement import TorqueOptions

    if not args.torques:
        if (args.payload_mass, args.payload_com, args.payload_inertia, args.step_time,
                args.torques_plot) != (None,) * 5:
            raise _Usage("--payload-*/--step-time/--torques-plot: expected --torques with them")
        return None
    if args.report is None:
        raise _Usage("--torques: expected --report REPORT.md (the torque section goes into the "
                     "report)")
    com = np.zeros(3) if args.payload_com is None else np.array(args.payload_com) / 1000.0
    inertia = np.zeros(6) if args.payload_inertia is None else np.array(args.payload_inertia)
    c, i = com.tolist(), inertia.tolist()
    payload = Payload(0.0 if args.payload_mass is None else args.payload_mass,
                      (c[0], c[1], c[2]), (i[0], i[1], i[2], i[3], i[4], i[5]))
    report = Path(args.report)
    plot = Path(args.torques_plot) if args.torques_plot else report.with_name(
        f"{report.stem}_torques.png")
    return TorqueOptions(payload, 1.0 if args.step_time is None else args.step_time,
                         args.profile, plot=plot)


def _replace_as(args: argparse.Namespace, options: dict[str, Any]) -> int:
    """``replace PROGRAM.as``: AS save file in and out, segments checked."""
    from pa10ctl.replacement.as_report import pick_segment, replace_as, write_segment_html

    if args.torques:
        raise InputError("--torques", "a CSV program (not yet for AS files)", args.program)
    options["samples"] = args.samples
    options["tolerance"] = args.segment_tolerance / 1000.0
    res = replace_as(args.program, args.output, args.source, args.target, args.mode,
                     report_path=args.report, **options)
    pages = []
    if args.html:
        check = pick_segment(res, args.segment)
        overlay = write_segment_html(res, check, args.html)
        pages.append(f"wrote {args.html}: {check.label} with both robots (largest TCP distance "
                     f"{overlay.max_deviation * 1000:.4g} mm)")
    summary = {"output": str(args.output), "report": args.report, "header": list(res.header),
               "segments_failed": [f"{c.label}: {c.reason}" for c in res.failed],
               "html": pages}
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    for h in res.header:
        print(h)
    print(f"wrote {args.output}" + (f" and {args.report}" if args.report else ""))
    for line in pages:
        print(line)
    return 0


def cmd_replace(args: argparse.Namespace) -> int:
    from dataclasses import asdict

    from pa10ctl.replacement import replace_program

    options: dict[str, Any] = {
        "branch": args.branch, "base_offset": _pose_option(args.base_offset),
        "tool": _pose_option(args.tool), "check_limits": not args.no_limits}
    if Path(args.program).suffix.lower() == ".as":
        return _replace_as(args, options)
    torque_options = _torque_options(args)
    done = replace_program(args.program, args.output, args.source, args.target, args.mode,
                           args.report, torques=torque_options, html_path=args.html, **options)
    conv, s, cmp = done.conversion, done.summary, done.torques
    summary: dict[str, Any] = {"output": str(args.output), "report": args.report,
                               **asdict(s), "flagged": list(s.flagged)}
    if cmp is not None and torque_options is not None:
        summary["torques"] = {"plot": str(torque_options.plot), "flags": list(cmp.flags), **{
            m.robot: {"peak_tau_Nm": m.peak_tau, "peak_qd_deg_s": m.peak_qd / DEG,
                      "tau_ratio": m.tau_ratio, "qd_ratio": m.qd_ratio}
            for m in cmp.robots}}
    if args.json:
        print(json.dumps(_jsonable(summary), indent=2))
        return 0
    t = terminal_text
    print(f"converted {s.steps} steps, {s.ok} ok ({t(conv.source)} -> {t(conv.target)}, "
          f"mode {conv.mode}, frame {t(conv.frame)})")
    if s.max_position_deviation_mm is not None:
        print(f"max deviation: {s.max_position_deviation_mm:.6g} mm, "
              f"{s.max_rotation_deviation_deg:.6g} deg")
    for line in s.flagged:
        print(f"  {t(line)}")
    if cmp is not None:
        for m in cmp.robots:
            print(f"{t(m.robot)} peak |tau| [N m]: "
                  + ", ".join(f"{t(n)} {x:.4g}" for n, x in zip(m.joints, m.peak_tau, strict=True)))
        for line in cmp.flags:
            print(f"  {t(line)}")
    if done.overlay_max_deviation is not None:
        print(f"overlay: max TCP distance {done.overlay_max_deviation * 1000:.6g} mm")
    print("wrote " + ", ".join(t(str(p)) for p in done.written))
    return 0


def cmd_place(args: argparse.Namespace) -> int:
    from pa10ctl.replacement import placement as pl

    mm = [np.asarray(v, dtype=float) / 1000.0 for v in (args.x_range, args.y_range, args.height)]
    yaw = np.asarray(args.yaw_range, dtype=float) * DEG
    bounds = pl.Bounds((mm[0][0], mm[0][1]), (mm[1][0], mm[1][1]), (yaw[0], yaw[1]),
                       (mm[2][0], mm[2][1]))
    for path, what in ((args.report, "--report"), (args.plot, "--plot")):
        if path is not None and not Path(path).parent.exists():
            raise InputError(what, "a path in an existing folder", path)
    res = pl.search_placement(args.program, args.source, args.target, bounds, args.criteria,
                              seed=args.seed, candidates=args.candidates, top=args.top)
    png = None
    if args.plot:
        from pa10ctl.plots import figure_png

        png = figure_png(pl.placement_figure(res))
    files: dict[Path, bytes | str] = {}
    if args.report:
        files[Path(args.report)] = pl.placement_report(res)
    if png is not None:
        files[Path(args.plot)] = png
    if files:
        from pa10ctl.support.files import write_outputs

        write_outputs(files, "--report/--plot")
    if args.json:
        print(json.dumps([{"x_mm": p.x * 1000, "y_mm": p.y * 1000, "yaw_deg": p.yaw / DEG,
                           "z_mm": p.z * 1000, "margin": p.margin, "margins": p.margins,
                           "failing": list(p.failing), "worst": p.worst} for p in res.best],
                         indent=2))
    else:
        print(pl.placement_report(res), end="")
    return 0


def _wrote(paths: Sequence[Path]) -> str:
    return "wrote " + ", ".join(terminal_text(str(p)) for p in paths)


def _interactive(args: argparse.Namespace) -> bool:
    """A progress bar is drawn: stdout and stderr are terminals and no --quiet."""
    return not getattr(args, "quiet", False) and sys.stderr.isatty() and sys.stdout.isatty()


def _bar(args: argparse.Namespace, total: float | None, desc: str, unit: str) -> Any:
    """A tqdm bar on stderr that appears after 2 s (short runs stay quiet), or None."""
    if not _interactive(args):
        return None
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is a dependency
        return None
    import shutil

    # shutil falls back to 80 x 24 where the terminal reports no size (tqdm would draw nothing)
    size = shutil.get_terminal_size()
    fmt = "{desc}: running, {elapsed} elapsed" if total is None and unit == "s" else None
    return tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, delay=_progress_delay(),
                leave=False, bar_format=fmt,
                ncols=min(size.columns, 120), nrows=size.lines)


def _progress_delay() -> float:
    """Seconds before a bar appears: 2, or ``PA10CTL_PROGRESS_DELAY`` (a number >= 0)."""
    try:
        delay = float(os.environ.get("PA10CTL_PROGRESS_DELAY", "2"))
    except ValueError:
        return 2.0
    return delay if math.isfinite(delay) and delay >= 0.0 else 2.0


def _fraction_progress(bar: Any) -> Callable[[float], None] | None:
    """A ``progress(fraction)`` callback driving a bar of 100 %."""
    if bar is None:
        return None

    def show(fraction: float) -> None:
        bar.update(round(100.0 * fraction, 1) - bar.n)

    return show


class _Ticker:
    """A bar of elapsed time for work that reports no progress of its own (fuzz)."""

    def __init__(self, bar: Any) -> None:
        import threading

        self.bar = bar
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)

    def _run(self) -> None:
        import time

        t0 = time.monotonic()
        while not self.stop.wait(0.5):
            elapsed = int(time.monotonic() - t0)
            total = self.bar.total
            if elapsed > self.bar.n:
                self.bar.update((min(elapsed, total) if total else elapsed) - self.bar.n)

    def __enter__(self) -> _Ticker:
        if self.bar is not None:
            self.thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        if self.bar is not None:
            self.stop.set()
            self.thread.join()
            self.bar.close()


def _check_run_size(args: argparse.Namespace, duration: float, control_dt: float,
                    dt: float) -> None:
    """Refuse a simulation whose log or step count is beyond the stated bounds, before any
    memory is allocated."""
    rows = duration / control_dt + 1.0
    steps = duration / dt
    if rows <= MAX_LOG_ROWS and steps <= MAX_INTEGRATION_STEPS:
        return
    raise _Usage(
        f"--duration/--control-dt/--dt: expected at most {MAX_LOG_ROWS} logged control steps "
        f"(~{MAX_LOG_ROWS * LOG_ROW_BYTES / 1e9:.2g} GB) and {MAX_INTEGRATION_STEPS} integration "
        f"steps, received duration {duration:g} s, control_dt {control_dt:g} s, dt {dt:g} s: "
        f"{rows:.3g} logged steps (~{_bytes(rows * LOG_ROW_BYTES)}) and {steps:.3g} integration "
        "steps")


def _bytes(n: float) -> str:
    for unit in ("B", "kB", "MB", "GB", "TB", "PB"):
        if n < 1000.0:
            return f"{n:.3g} {unit}"
        n /= 1000.0
    return f"{n:.3g} EB"


def cmd_demo(args: argparse.Namespace) -> int:
    from pa10ctl import experiments

    bar = _bar(args, 100.0, "demo (impedance)", "%")
    try:
        result = experiments.EXPERIMENTS["impedance"](progress=_fraction_progress(bar))
    finally:
        if bar is not None:
            bar.close()
    paths = experiments.write_result(result, args.out)
    print(experiments.format_summary(result))
    print(_wrote(paths))
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    from pa10ctl.tools import bench

    bar = _bar(args, None, "bench", "step")  # its total is known at the first report

    def progress(done: int, total: int) -> None:
        if bar is not None:
            bar.total = total
            bar.update(done - bar.n)

    try:
        result = bench.run_bench(quick=args.quick, progress=progress)
    finally:
        if bar is not None:
            bar.close()
    if args.json:
        print(json.dumps(_jsonable(result), indent=2))
    else:
        print(bench.format_bench(result))
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    from pa10ctl.tools import sweep

    grid = sweep.parse_grid(args.grid)
    bar: Any = None

    def progress(done: int, total: int) -> None:
        nonlocal bar
        if bar is None:  # made at the first finished run: after the cluster's own messages
            bar = _bar(args, total, f"sweep {args.experiment}", "run") or False
        if bar:
            bar.update(done - bar.n)

    try:
        result = sweep.run_sweep(
            args.experiment, grid, args.out, samples=args.samples,
            param_error=args.param_error / 100.0, seed=args.seed, workers=args.workers,
            scheduler=args.scheduler, progress=progress)
    finally:
        if bar:
            bar.close()
    print(f"{result.runs} runs on {result.workers} workers in {result.wall_s:.1f} s")
    print(_wrote([result.csv] + ([result.png] if result.png is not None else [])))
    return 0


def cmd_fuzz(args: argparse.Namespace) -> int:
    import contextlib
    import io

    from pa10ctl.tools.fuzz import run_from_args

    total = None if args.minutes is None else round(60.0 * args.minutes)
    report = io.StringIO()  # printed after the bar is gone
    try:
        with _Ticker(_bar(args, total, "fuzz", "s")), contextlib.redirect_stdout(report):
            status = run_from_args(args)
    finally:
        sys.stdout.write(report.getvalue())
    return status


def cmd_view(args: argparse.Namespace) -> int:
    import signal
    import time

    from pa10ctl.viz import Viewer

    robot = _robot(args)
    if args.q:
        names, revolute = _joint_units(robot)
        q = _joint_values(robot, args.q, "Q", robot.nq, names)
        if robot.nq == robot.nv:
            q = q * np.where(revolute, DEG if args.deg else 1.0, 1.0)
        q = robot.check_q(q, "Q")
    else:
        q = robot.neutral()
    if args.html is not None:
        viewer = Viewer(robot, title=f"pa10ctl view {robot.name}")
        viewer.display(q)
        print(_wrote([viewer.save_html(args.html)]))
        return 0

    def stop(signum: int, frame: object) -> None:
        raise KeyboardInterrupt

    # Ctrl-C (SIGINT, even where a shell started us with it ignored) and SIGTERM stop cleanly.
    previous = {s: signal.signal(s, stop) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        with Viewer(robot, live=True, port=args.port) as viewer:
            viewer.display(q)
            if viewer.port != viewer.requested_port:
                print(f"port {viewer.requested_port} is in use; using port {viewer.port}")
            print(f"Meshcat viewer of {terminal_text(robot.name)} at {viewer.url} "
                  "(Ctrl-C stops it)", flush=True)
            try:
                while True:
                    time.sleep(0.5)
            except KeyboardInterrupt:
                print("viewer stopped", flush=True)
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
    return 0


def _simulate_stability(args: argparse.Namespace, out: str) -> int:
    from pa10ctl import experiments

    duration = 0.5 if args.duration is None else args.duration
    _check_run_size(args, duration, args.control_dt, args.control_dt)
    smap = experiments.stability_map(
        robot=args.robot, cutoff=args.cutoff, control_dt=args.control_dt,
        validate=experiments.DEFAULT_STABILITY_CHECKS, validation_duration=duration)
    paths = experiments.write_stability(smap, out)
    print(experiments.format_stability(smap))
    print(_wrote(paths))
    return 0


def cmd_simulate(args: argparse.Namespace) -> int:
    import inspect

    from pa10ctl import experiments

    out = args.out if args.out is not None else f"pa10ctl-{args.experiment}"
    if args.experiment == "stability":
        if args.plant != "pinocchio":
            raise InputError("--plant", "pinocchio for the stability map (a linearised loop)",
                             repr(args.plant))
        return _simulate_stability(args, out)
    fn = experiments.EXPERIMENTS[args.experiment]
    duration = args.duration if args.duration is not None else float(
        inspect.signature(fn).parameters["duration"].default)
    _check_run_size(args, duration, args.control_dt, args.dt)
    kwargs: dict[str, Any] = {"integrator": args.integrator, "dt": args.dt,
                              "control_dt": args.control_dt, "robot": args.robot,
                              "duration": duration, "plant": args.plant}
    if args.experiment in ("joint", "cartesian", "impedance"):
        for key in ("kp", "kd"):
            if getattr(args, key) is not None:
                kwargs[key] = getattr(args, key)
    if args.experiment in ("cartesian", "impedance"):
        kwargs["damping"] = args.damping
        kwargs["orientation"] = args.orientation
        if args.law is not None:
            kwargs["law"] = args.law
    if args.experiment == "joint" and args.law is not None:
        kwargs["law"] = args.law
    if args.experiment == "impedance":
        kwargs["force"] = args.force
        kwargs["md"] = args.md
        kwargs["force_measurement"] = not args.no_force_measurement
        kwargs["noise"] = args.noise
    if args.experiment == "cooperative":
        kwargs["variable"] = args.variable
    if args.torque_limit and args.experiment != "cooperative":
        kwargs["torque_limit"] = True
    bar = _bar(args, 100.0, args.experiment, "%")
    try:
        result = fn(progress=_fraction_progress(bar), **kwargs)
    finally:
        if bar is not None:
            bar.close()
    paths = experiments.write_result(result, out)
    print(experiments.format_summary(result))
    print(_wrote(paths))
    return 0


# -- parser ----------------------------------------------------------------------------------
class _Formatter(argparse.RawDescriptionHelpFormatter):
    """Every option's help ends with its default: ``(default: X)`` unless the help already
    says it, ``(default: off)`` for flags."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if "default" in text or action.default is argparse.SUPPRESS or not action.option_strings:
            return text
        if isinstance(action, (argparse._StoreTrueAction, argparse._StoreFalseAction)):
            return f"{text} (default: {'off' if not action.default else 'on'})"
        if action.default is None:
            return f"{text} (default: not set)"
        return text + " (default: %(default)s)"


def get_argument_parser() -> argparse.ArgumentParser:
    """The argument parser of ``pa10ctl`` (one subparser per subcommand)."""
    parser = argparse.ArgumentParser(
        prog="pa10ctl", description="Model-based control of industrial robot arms on Pinocchio.",
        formatter_class=_Formatter)
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def add(name: str, help: str) -> argparse.ArgumentParser:
        p = sub.add_parser(name, help=help, description=help, formatter_class=_Formatter)
        p.set_defaults(parser=p)
        return p

    number = _number
    positive = _bounded(0.0, open_low=True)
    nonneg = _bounded(0.0)
    seed = _integer(0, MAX_SEED)
    quiet_help = ("no progress bar (there is none when stderr or stdout is not a terminal, or "
                  "for work under ~2 s)")

    p = add("demo", "main job on defaults: thesis experiment C (impedance, 2 N) into --out")
    p.add_argument("--out", type=_path, default="pa10ctl-demo",
                   help="output folder: log.npz, summary.json, plots, viewer.html")
    p.add_argument("--quiet", action="store_true", help=quiet_help)
    p.set_defaults(func=cmd_demo)

    p = add("simulate", "run a thesis experiment: log.npz, summary.json, plots, viewer.html")
    p.add_argument("experiment",
                   choices=["joint", "cartesian", "impedance", "cooperative", "stability"],
                   help="A (joint), B (cartesian), C (impedance), the cooperative task, or the "
                        "stability map of its robot-human loop")
    p.add_argument("--out", type=_path, default=None,
                   help="output folder (default: pa10ctl-EXPERIMENT)")
    p.add_argument("--robot", default="pa10", help="pa10 or pa10_7c")
    p.add_argument("--kp", type=nonneg, help="K_P (joint/cartesian [1/s^2], impedance [N/m]) "
                   "(default: the thesis value of the experiment)")
    p.add_argument("--kd", type=nonneg, help="K_D (joint/cartesian [1/s], impedance [N s/m]) "
                   "(default: the thesis value of the experiment)")
    p.add_argument("--md", type=positive, default=1.0, help="impedance M_d [kg]")
    p.add_argument("--force", type=number, default=2.0, help="impedance: final X force [N]")
    p.add_argument("--no-force-measurement", action="store_true",
                   help="impedance without force measurement (thesis eq. 2.42)")
    p.add_argument("--noise", type=nonneg, default=0.0, help="force-sensor noise std [N]")
    p.add_argument("--cutoff", type=positive, default=None,
                   help="stability: force-sensor low-pass cutoff [Hz] (default: ideal sensor)")
    p.add_argument("--damping", type=nonneg, default=0.0,
                   help="damped least squares: max damping (0 = exact inverse)")
    p.add_argument("--orientation", choices=["zyz", "log"], default="zyz",
                   help="orientation error: thesis ZYZ angles or SO(3) log")
    p.add_argument("--law", choices=["linear", "cubic", "quintic"],
                   help="time law (default: the thesis law of the experiment)")
    p.add_argument("--variable", action="store_true", help="cooperative: variable damping")
    p.add_argument("--duration", type=positive,
                   help="simulated time [s] (default: 5, cooperative 4, stability checks 0.5)")
    p.add_argument("--dt", type=positive, default=1e-3, help="integration step [s]")
    p.add_argument("--control-dt", type=positive, default=1e-3, help="controller period [s]")
    p.add_argument("--integrator", choices=["rk4", "euler"], default="rk4",
                   help="integration scheme")
    p.add_argument("--plant", choices=["pinocchio", "mujoco"], default="pinocchio",
                   help="simulated plant: Pinocchio's ABA or the MuJoCo model (docs/engines.md)")
    p.add_argument("--torque-limit", action="store_true", help="saturate at the effort limits")
    p.add_argument("--quiet", action="store_true", help=quiet_help)
    p.set_defaults(func=cmd_simulate)

    p = add("urdf", "description -> URDF; --check compares urdf/")
    p.add_argument("description", nargs="?", type=_path, help="robot description (.toml)")
    p.add_argument("-o", "--output", type=_path,
                   help="output URDF file (default: beside the description, .urdf)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--check", action="store_true", help="fail if urdf/ is not up to date")
    g.add_argument("--write", action="store_true", help="regenerate urdf/")
    p.set_defaults(func=cmd_urdf)

    p = add("mjcf", "robot or description -> MuJoCo model (MJCF)")
    p.add_argument("robot", help="pa10, pa10_7c, ux150, bx100l or a .toml description")
    p.add_argument("-o", "--output", type=_path, required=True,
                   help="output MJCF file (.xml) (default: none, required)")
    p.set_defaults(func=cmd_mjcf)

    def add_on_robot(name: str, help: str, json_help: str,
                     thesis: bool = False) -> argparse.ArgumentParser:
        """A subcommand on one robot: its ``robot`` argument, ``--deg``, ``--json`` and, for the
        PA10's thesis frames, ``--thesis``."""
        p = add(name, help)
        p.add_argument("robot", help=ROBOT_HELP)
        p.add_argument("--deg", action="store_true", help="angles in degrees")
        if thesis:
            p.add_argument("--thesis", action="store_true",
                           help="thesis angles theta1..theta6 and frames {0} -> {6} (pa10)")
        p.add_argument("--json", action="store_true", help=json_help)
        return p

    p = add_on_robot("fk", "pose of the tool frame (position [m], ZYZ angles, rotation) in the "
                     "base frame", "print JSON (angles as given)", thesis=True)
    p.add_argument("q", nargs="+", type=number, metavar="Q",
                   help="joint values, one per joint [rad or m; deg with --deg]")
    p.set_defaults(func=cmd_fk)

    p = add_on_robot("ik", "all analytic IK solutions (PA10)", "print JSON (angles as given)",
                     thesis=True)
    p.add_argument("--xyz", nargs=3, type=number, required=True, metavar=("X", "Y", "Z"),
                   help="position [m] (default: none, required)")
    p.add_argument("--zyz", nargs=3, type=number, required=True, metavar=("A", "B", "C"),
                   help="ZYZ Euler angles [rad; deg with --deg] (default: none, required)")
    p.set_defaults(func=cmd_ik)

    p = add_on_robot("dynamics", "M, C, g and nle = C v + g at a state", "print JSON (SI units)")
    p.add_argument("q", nargs="+", type=number, metavar="Q",
                   help="joint values [rad or m; deg with --deg]")
    p.add_argument("--v", nargs="+", type=number, metavar="V",
                   help="joint velocities [rad/s or m/s; deg/s with --deg] (default: 0)")
    p.set_defaults(func=cmd_dynamics)

    p = add("skew", "max |N + N^T| with N = Mdot - 2C over random states")
    p.add_argument("robot", help=ROBOT_HELP)
    p.add_argument("--samples", type=_integer(1, MAX_SKEW_SAMPLES), default=100,
                   help="number of random states")
    p.add_argument("--seed", type=seed, default=0, help="random seed (an integer >= 0)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_skew)

    p = add("replace", "convert a taught joint program to another robot")
    p.add_argument("program", type=_path, help="program CSV (header step,j1,...,j6, degrees) or "
                   "a Kawasaki AS save file (.as; then -o is an .as file too)")
    p.add_argument("--from", dest="source", default="ux150", help="old robot")
    p.add_argument("--to", dest="target", default="bx100l", help="new robot")
    p.add_argument("--mode", choices=("thesis", "exact"), default="thesis",
                   help="thesis: the thesis' algorithm (frame 5B, J6 copied); exact: full 6-DOF "
                        "TCP pose")
    p.add_argument("-o", "--output", type=_path, required=True,
                   help="output CSV, or .as for an AS program (default: none, required)")
    p.add_argument("--report", type=_path,
                   help="also write a Markdown deviation report (default: no report)")
    p.add_argument("--html", type=_path,
                   help="also write a Meshcat page overlaying both robots per step; for an "
                        "AS program, playing one segment, see --segment (default: no page)")
    p.add_argument("--branch", help="force an IK branch (thesis: JMV1 or JMV2) "
                   "(default: the branch of the old robot's step)")
    p.add_argument("--base-offset", nargs=6, type=number,
                   metavar=("X", "Y", "Z", "R", "P", "Yw"),
                   help="pose of the new robot's base in the old one's [mm, deg, thesis RPY] "
                        "(default: 0 0 0 0 0 0)")
    p.add_argument("--tool", nargs=6, type=number, metavar=("X", "Y", "Z", "R", "P", "Yw"),
                   help="tool transform flange -> TCP on both robots [mm, deg] (exact mode) "
                        "(default: the flange)")
    p.add_argument("--no-limits", action="store_true", help="do not flag joint-limit violations")
    p.add_argument("--torques", action="store_true",
                   help="add the joint torques and speeds of both robots along the program "
                        "(with a tool payload) to the --report, with a PNG plot")
    p.add_argument("--payload-mass", type=nonneg, metavar="M", help="payload mass [kg] "
                   "(default 0)")
    p.add_argument("--payload-com", nargs=3, type=number, metavar=("X", "Y", "Z"),
                   help="payload centre of mass in the tool frame [mm] (default 0 0 0)")
    p.add_argument("--payload-inertia", nargs=6, type=number,
                   metavar=("IXX", "IYY", "IZZ", "IXY", "IXZ", "IYZ"),
                   help="payload inertia about its COM, tool axes [kg m^2] (default: point mass)")
    p.add_argument("--step-time", type=positive, metavar="S",
                   help="duration of each step's motion [s] on both robots (default 1)")
    p.add_argument("--profile", choices=("stop", "via"), default="stop",
                   help="stop: quintic rest-to-rest per step; via: cubic spline through the "
                        "steps")
    p.add_argument("--torques-plot", type=_path,
                   help="PNG path (default <report stem>_torques.png)")
    p.add_argument("--samples", type=int, default=101,
                   help="AS: samples per segment check, ends included")
    p.add_argument("--segment", type=int, metavar="LINE",
                   help="AS: the motion (its line number) --html plays with both robots "
                        "(default: the worst failed segment)")
    p.add_argument("--segment-tolerance", type=float, default=1.0, metavar="MM",
                   help="AS: largest TCP distance between the robots along a JMOVE [mm]")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=cmd_replace)

    p = add("place", "search the new robot's base pose (x, y, yaw, height) for the largest "
                     "smallest margin over a program")
    p.add_argument("program", type=_path, help="program CSV or Kawasaki AS save file (.as)")
    p.add_argument("--from", dest="source", default="ux150", help="old robot")
    p.add_argument("--to", dest="target", default="bx100l", help="new robot")
    p.add_argument("--x-range", nargs=2, type=number, default=[-1000.0, 1000.0],
                   metavar=("MIN", "MAX"),
                   help="base x in the old robot's frame [mm]")
    p.add_argument("--y-range", nargs=2, type=number, default=[-1000.0, 1000.0],
                   metavar=("MIN", "MAX"),
                   help="base y [mm]")
    p.add_argument("--yaw-range", nargs=2, type=number, default=[-180.0, 180.0],
                   metavar=("MIN", "MAX"),
                   help="base yaw about the vertical [deg]")
    p.add_argument("--height", nargs=2, type=number, default=[0.0, 0.0],
                   metavar=("MIN", "MAX"),
                   help="base height [mm] (0 0: fixed)")
    p.add_argument("--criteria", nargs="+", default=["joint", "singular", "torque"],
                   choices=["joint", "singular", "torque"], help="margins used")
    p.add_argument("--seed", type=seed, default=0, help="random seed (an integer >= 0)")
    p.add_argument("--candidates", type=int, default=200, help="random candidates")
    p.add_argument("--top", type=int, default=5, help="placements reported")
    p.add_argument("--report", type=_path, help="write the Markdown table (default: none)")
    p.add_argument("--plot", type=_path,
                   help="write a PNG of the candidates and the best placements (default: none)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_place)

    p = add("bench", "performance figures (control steps, simulation, scaling)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--quick", action="store_true", help="fewer repetitions (under ~20 s)")
    p.add_argument("--quiet", action="store_true", help=quiet_help)
    p.set_defaults(func=cmd_bench)

    cpus = os.cpu_count() or 1
    p = add("sweep", "gain/stiffness grid and Monte-Carlo runs on Dask")
    p.add_argument("experiment", help="experiment name (see `pa10ctl simulate --help`)")
    p.add_argument("--grid", nargs="+", required=True, metavar="NAME=SPEC",
                   help="NAME=START:STOP:STEP (STOP included) or NAME=V1,V2,..., "
                        "e.g. kp=50:500:10 force=2,5 (default: none, required)")
    p.add_argument("--samples", type=_integer(0, 100_000), default=0,
                   help="Monte-Carlo samples per grid point (0: nominal model)")
    p.add_argument("--param-error", type=_bounded(0.0, 99.999), default=0.0, metavar="PCT",
                   help="+- inertial-parameter error of the controller's model [%%]")
    p.add_argument("--seed", type=seed, default=0, help="base seed of the samples")
    p.add_argument("--workers", type=_integer(1, 1_000_000), default=None,
                   help=f"LocalCluster worker processes, at most the runs and the CPUs "
                        f"(default: the CPUs, {cpus} here, or fewer runs)")
    p.add_argument("--scheduler", type=_scheduler, default=None, metavar="ADDRESS",
                   help="address of a running Dask scheduler, tcp://HOST:PORT "
                        "(default: a LocalCluster)")
    p.add_argument("--out", type=_path, required=True,
                   help="output folder: sweep.csv, sweep.png (default: none, required)")
    p.add_argument("--quiet", action="store_true", help=quiet_help)
    p.set_defaults(func=cmd_sweep)

    p = add("view", "live Meshcat viewer of a robot, or --html FILE for a page")
    p.add_argument("robot", help=ROBOT_HELP)
    p.add_argument("q", nargs="*", type=number, metavar="Q",
                   help="joint values [rad or m; deg with --deg] (default: the neutral "
                        "configuration)")
    p.add_argument("--deg", action="store_true", help="angles in degrees")
    p.add_argument("--html", metavar="FILE", type=_path,
                   help="write a self-contained static page (opens offline) instead of serving "
                        "(default: serve)")
    p.add_argument("--port", type=_integer(1, 65535), default=7000,
                   help="first web port tried by the live server; a busy port moves to the "
                        "next free one")
    p.set_defaults(func=cmd_view)

    from pa10ctl.tools.fuzz import add_arguments as fuzz_arguments

    p = add("fuzz", "fuzz the file inputs (TOML, URDF, program CSV); JSON counts")
    fuzz_arguments(p)
    p.add_argument("--quiet", action="store_true", help=quiet_help)
    p.set_defaults(func=cmd_fuzz)
    return parser


def _show_warning(message: Warning | str, category: type[Warning], filename: str, lineno: int,
                  file: Any = None, line: str | None = None) -> None:
    print(f"pa10ctl: warning: {terminal_text(str(message))}", file=sys.stderr)


def _argument_names(parser: argparse.ArgumentParser) -> set[str]:
    """The value arguments of a subcommand, normalised (``--control-dt`` -> ``control_dt``);
    paths are left out: a path that cannot be read or written is not a usage error."""
    names: set[str] = set()
    for action in parser._actions:
        if action.type is _path or isinstance(action, argparse._HelpAction):
            continue
        metavars = action.metavar if isinstance(action.metavar, tuple) else (action.metavar,)
        for name in (action.dest, *action.option_strings, *(m for m in metavars if m)):
            names.add(_normal(name))
    return names


def _normal(name: str) -> str:
    return name.lstrip("-").replace("-", "_").lower()


def _usage_error(parser: argparse.ArgumentParser, message: str) -> int:
    parser.print_usage(sys.stderr)
    print(f"{parser.prog}: error: {terminal_text(message)}", file=sys.stderr)
    return 2


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (0 ok, 1 error, 2 usage, 130 Ctrl-C)."""
    parser = get_argument_parser()
    args = parser.parse_args(argv)
    sub: argparse.ArgumentParser = args.parser
    name = f"pa10ctl {args.command}"
    try:
        with warnings.catch_warnings():
            if not args.debug:
                # Our own warnings (odd but usable input) as one line each; others silenced.
                warnings.simplefilter("ignore")
                warnings.simplefilter("default", Pa10ctlWarning)
                warnings.showwarning = _show_warning
            return int(args.func(args))
    except _Usage as exc:
        return _usage_error(sub, str(exc))
    except InputError as exc:
        if args.debug:
            raise
        if not isinstance(exc, InputFileError) and _normal(str(exc.argument)) in _argument_names(
                sub):
            return _usage_error(sub, str(exc))
        print(f"{name}: error: {terminal_text(str(exc))}", file=sys.stderr)
        return 1
    except Pa10ctlError as exc:
        if args.debug:
            raise
        print(f"{name}: error: {terminal_text(str(exc))}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{name}: interrupted", file=sys.stderr)
        return 130
    except OSError as exc:
        if args.debug:
            raise
        print(f"{name}: error: {terminal_text(str(exc.strerror or exc))}: "
              f"{terminal_text(str(getattr(exc, 'filename', '') or ''))}", file=sys.stderr)
        return 1
    except (Exception, RecursionError) as exc:  # a bug: one line, the traceback with --debug
        if args.debug:
            raise
        print(f"{name}: internal error: {type(exc).__name__}: "
              f"{terminal_text(str(exc)).splitlines()[0] if str(exc) else ''} "
              "(please report it; --debug shows the traceback)", file=sys.stderr)
        return 1


def run() -> None:
    """Console-script entry point."""
    sys.exit(main())
