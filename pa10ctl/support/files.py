"""Files in and out: the one input reader and the one output writer of the toolbox.

Inputs (descriptions, URDFs, programs, ``extends``) are read with :func:`read_input`: only a
regular file is read, at most ``max_bytes`` of it, in one go (:func:`open_input` makes the same
checks for a reader that goes through a long file in pieces). A FIFO, a device or a folder is
refused at once (a FIFO is opened non-blocking, so it cannot hang the reader).

Outputs go through :func:`write_output` (one file), :func:`write_outputs` and
:func:`staged_outputs` (several files at their own paths, all or none; the latter written piece
by piece, for outputs too long to hold in memory) or :func:`output_folder` (several files that
belong together in one folder):

* a regular file is written atomically: the bytes go to a temporary file created exclusively,
  under an unpredictable name, in the target folder, and are renamed over the target, so a
  reader sees the old file or the new one, never a part;
* a symbolic link is written through (its target is replaced), never replaced by a file;
* a target that exists but is not a regular file (a character device such as ``/dev/null``, a
  FIFO) is written directly, without the rename; a folder is refused;
* an empty path is refused.

:func:`output_folder` writes into a hidden scratch folder beside the target and moves the
finished files in only when every file has been written. A new output folder appears in one
rename, complete; into an existing folder the files are moved one by one. SIGTERM during the
write phase becomes an exception, so the scratch folder is removed; after a SIGKILL the scratch
folder of the dead process is removed by the next run that writes beside it.
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import secrets
import shutil
import signal
import stat
import tempfile
import threading
from collections.abc import Iterator, Sequence
from pathlib import Path
from types import FrameType
from typing import BinaryIO

from pa10ctl.errors import InputError, InputFileError

__all__ = [
    "DEFAULT_MAX_INPUT_BYTES",
    "Terminated",
    "open_input",
    "output_folder",
    "read_input",
    "read_text_input",
    "staged_outputs",
    "write_output",
    "write_outputs",
]

DEFAULT_MAX_INPUT_BYTES = 64 * 1024 * 1024
"""Largest input file read by default [bytes] (64 MiB: far above any robot file or program)."""

_SCRATCH = re.compile(r"^\.(?P<name>.+)\.(?P<pid>\d+)\.[0-9a-f]{16}\.partial$")


class Terminated(BaseException):
    """SIGTERM arrived while an output folder was being written (the scratch is removed)."""


def _check_path(path: str | os.PathLike[str], argument: str) -> Path:
    if isinstance(path, str) and path.strip() == "":
        raise InputError(argument, "a file path", "an empty path")
    if not isinstance(path, (str, os.PathLike)):
        raise InputError(argument, "a file path", repr(path)[:80])
    if "\x00" in os.fspath(path):
        raise InputError(argument, "a file path without NUL characters", repr(os.fspath(path)))
    return Path(path)


# -- inputs -------------------------------------------------------------------------------------
def open_input(path: str | os.PathLike[str], argument: str = "input", *,
               max_bytes: int = DEFAULT_MAX_INPUT_BYTES) -> BinaryIO:
    """A regular file opened for reading in binary mode, for a caller that reads it in pieces.

    The checks of :func:`read_input` are made at once (a FIFO is opened non-blocking, so it
    cannot hang); the caller stops reading after ``max_bytes`` (the file may grow meanwhile).

    Raises:
        InputError: ``path`` is empty.
        InputFileError: ``path`` is missing, not a regular file, unreadable or larger than
            ``max_bytes``.
    """
    p = _check_path(path, argument)
    name = str(p)
    try:
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise InputFileError(argument, name, "file not found", "an existing file") from None
    except IsADirectoryError:
        raise InputFileError(argument, name, "a folder", "a regular file") from None
    except OSError as exc:
        raise InputFileError(argument, name, f"cannot be read ({exc.strerror})",
                             "a readable file") from None
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise InputFileError(argument, name, "a folder", "a regular file")
        if not stat.S_ISREG(info.st_mode):
            raise InputFileError(argument, name, "a FIFO, device or socket", "a regular file")
        if info.st_size > max_bytes:
            raise InputFileError(argument, name, f"{info.st_size} bytes",
                                 f"a regular file of at most {max_bytes} bytes")
        return os.fdopen(os.dup(fd), "rb")
    except OSError as exc:
        raise InputFileError(argument, name, f"cannot be read ({exc.strerror})",
                             "a readable file") from None
    finally:
        os.close(fd)


def read_input(path: str | os.PathLike[str], argument: str = "input", *,
               max_bytes: int = DEFAULT_MAX_INPUT_BYTES) -> bytes:
    """The bytes of a regular file, read once.

    Args:
        path: the file.
        argument: the argument's name, for the error message.
        max_bytes: the size cap [bytes]; a larger file is refused (the error states the cap).

    Raises:
        InputError: ``path`` is empty.
        InputFileError: ``path`` is missing, not a regular file, unreadable or too large.
    """
    with open_input(path, argument, max_bytes=max_bytes) as f:
        try:  # read(max_bytes + 1) would allocate max_bytes whatever the file's size
            size = os.fstat(f.fileno()).st_size
            data = f.read(size + 1)
            if len(data) > size:  # grew meanwhile
                data += f.read(max_bytes + 1 - len(data))
        except OSError as exc:
            raise InputFileError(argument, str(path), f"cannot be read ({exc.strerror})",
                                 "a readable file") from None
    if len(data) > max_bytes:  # grew while we read it
        raise InputFileError(argument, str(path), f"more than {max_bytes} bytes",
                             f"a regular file of at most {max_bytes} bytes")
    return data


def read_text_input(path: str | os.PathLike[str], argument: str = "input", *,
                    max_bytes: int = DEFAULT_MAX_INPUT_BYTES) -> str:
    """A regular file as UTF-8 text (see :func:`read_input`); a non-UTF-8 byte is refused with
    its line number."""
    data = read_input(path, argument, max_bytes=max_bytes)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        bad = f"line {line}: byte 0x{data[exc.start]:02x} is not UTF-8"
        raise InputFileError(argument, str(path), bad, "UTF-8 text") from None


# -- outputs ------------------------------------------------------------------------------------
def _resolve_target(path: Path, argument: str) -> Path:
    """Follow a symbolic link to the file it names (the link itself is never replaced)."""
    if path.is_symlink():
        target = Path(os.path.realpath(path))
        if target.is_symlink():  # a loop
            raise InputError(argument, "a path that does not loop through links", str(path))
        return target
    return path


def write_output(path: str | os.PathLike[str], payload: bytes | str,
                 argument: str = "output") -> Path:
    """Write ``payload`` (text is written as UTF-8) to ``path``; see the module docstring.

    Returns:
        The path as given.

    Raises:
        InputError: the path is empty, is a folder, or its folder does not exist.
        OSError: the disk refused the write (the target is left as it was).
    """
    out = _check_path(path, argument)
    data = payload.encode("utf-8") if isinstance(payload, str) else bytes(payload)
    target = _resolve_target(out, argument)
    try:
        mode = os.stat(target).st_mode
    except FileNotFoundError:
        mode = None
    if mode is not None and stat.S_ISDIR(mode):
        raise InputError(argument, "a file path", f"{out} is a folder")
    if mode is not None and not stat.S_ISREG(mode):  # /dev/null, a FIFO: write, never rename
        with open(target, "wb", buffering=0) as f:
            f.write(data)
        return out
    folder = target.parent
    if not folder.is_dir():
        raise InputError(argument, "a path in an existing folder", str(out))
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        if mode is not None:
            os.chmod(tmp, stat.S_IMODE(mode))
        else:
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    return out


def write_outputs(files: dict[Path, bytes | str], argument: str = "output") -> list[Path]:
    """Write several files at their own paths, all or none (as far as a file system allows);
    see :func:`staged_outputs`.

    Returns:
        The paths, in the order given.
    """
    with staged_outputs(list(files), argument) as streams:
        for stream, payload in zip(streams, files.values(), strict=True):
            stream.write(payload.encode("utf-8") if isinstance(payload, str) else bytes(payload))
    return [Path(p) for p in files]


@contextlib.contextmanager
def staged_outputs(paths: Sequence[str | os.PathLike[str]], argument: str = "output"
                   ) -> Iterator[list[BinaryIO]]:
    """Several output files written piece by piece, that appear complete or not at all.

    Usage::

        with staged_outputs([csv_path, report_path]) as (csv, report):
            for chunk in chunks:
                csv.write(...)
        # both files are in place now

    Each regular target gets a temporary file created exclusively, under an unpredictable name
    (``.NAME.PID.XXXXXXXX.tmp``), in its own folder; only when the block ends without an
    exception are they all flushed to disk and renamed over their targets, one after the other.
    An exception, or SIGTERM (raised as :class:`Terminated` in the main thread), removes them and
    leaves every target as it was; the temporary files of a process that was killed are removed
    by the next run that writes the same target. A target that exists but is not a regular file
    (a device, a FIFO) is staged in an anonymous temporary file and copied to it at the end.

    Yields:
        One binary stream per path, in order.

    Raises:
        InputError: a path is empty, is a folder, or its folder does not exist (nothing is
            created).
    """
    targets: list[tuple[Path, int | None]] = []
    for path in paths:
        out = _check_path(path, argument)
        target = _resolve_target(out, argument)
        try:
            mode: int | None = os.stat(target).st_mode
        except FileNotFoundError:
            mode = None
        if mode is not None and stat.S_ISDIR(mode):
            raise InputError(argument, "a file path", f"{out} is a folder")
        if (mode is None or stat.S_ISREG(mode)) and not target.parent.is_dir():
            raise InputError(argument, "a path in an existing folder", str(out))
        targets.append((target, mode))
    staged: list[tuple[BinaryIO, str | None, Path, int | None]] = []
    try:
        with _sigterm_raises():
            for target, mode in targets:
                if mode is not None and not stat.S_ISREG(mode):
                    staged.append((tempfile.TemporaryFile(), None, target, mode))
                    continue
                _remove_stale_temporaries(target)
                fd, name = tempfile.mkstemp(prefix=f".{target.name}.{os.getpid()}.",
                                            suffix=".tmp", dir=target.parent)
                staged.append((os.fdopen(fd, "w+b"), name, target, mode))
            yield [stream for stream, *_ in staged]
            for stream, tmp, _target, mode in staged:
                stream.flush()
                if tmp is not None:
                    os.fsync(stream.fileno())
                    os.chmod(tmp, stat.S_IMODE(mode) if mode is not None else 0o666 & ~_umask())
            for stream, tmp, target, _mode in staged:
                if tmp is not None:
                    stream.close()
                    os.replace(tmp, target)
            for stream, tmp, target, _mode in staged:
                if tmp is None:  # /dev/null, a FIFO: written directly, never renamed
                    stream.seek(0)
                    with open(target, "wb", buffering=0) as f:
                        shutil.copyfileobj(stream, f)
    finally:
        for stream, tmp, _target, _mode in staged:
            stream.close()
            if tmp is not None:
                with contextlib.suppress(OSError):
                    os.unlink(tmp)


_TEMPORARY = re.compile(r"^\.(?P<name>.+)\.(?P<pid>\d+)\.[A-Za-z0-9_]{8}\.tmp$")


def _remove_stale_temporaries(target: Path) -> None:
    """Remove the temporary files of ``target`` left by processes that were killed."""
    with contextlib.suppress(OSError):
        for entry in target.parent.iterdir():
            m = _TEMPORARY.match(entry.name)
            if m and m["name"] == target.name and entry.is_file() and not entry.is_symlink() \
                    and not _pid_alive(int(m["pid"])):
                entry.unlink()


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _remove_stale_scratch(folder: Path) -> None:
    """Remove scratch folders left beside ``folder``'s entries by processes that were killed."""
    with contextlib.suppress(OSError):
        for entry in folder.iterdir():
            m = _SCRATCH.match(entry.name)
            if m and entry.is_dir() and not entry.is_symlink() and not _pid_alive(int(m["pid"])):
                shutil.rmtree(entry, ignore_errors=True)


@contextlib.contextmanager
def _sigterm_raises() -> Iterator[None]:
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum: int, frame: FrameType | None) -> None:
        raise Terminated(f"signal {signum}")

    previous = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


@contextlib.contextmanager
def output_folder(path: str | os.PathLike[str], argument: str = "--out") -> Iterator[Path]:
    """Write several files that belong together: complete, or not at all.

    Usage::

        with output_folder(out) as scratch:
            (scratch / "log.npz").write_bytes(...)
            (scratch / "summary.json").write_text(...)
        # now out/ holds both files

    Yields:
        The scratch folder to write into (hidden, beside ``path``).

    Raises:
        InputError: the path is empty or is an existing file, or its parent folder is missing.
    """
    out = _resolve_target(_check_path(path, argument), argument)
    if out.exists() and not out.is_dir():
        raise InputError(argument, "a folder path", f"{out} is a file")
    parent = out.parent
    if not parent.is_dir():
        raise InputError(argument, "a path in an existing folder", str(out))
    _remove_stale_scratch(parent)
    scratch = parent / f".{out.name}.{os.getpid()}.{secrets.token_hex(8)}.partial"
    scratch.mkdir(mode=0o700)
    try:
        with _sigterm_raises():
            yield scratch
            os.chmod(scratch, 0o777 & ~_umask())
            if out.exists():
                _merge_into(scratch, out)
            else:
                try:
                    os.rename(scratch, out)  # the folder appears complete, in one step
                except OSError as exc:  # created meanwhile by someone else
                    if exc.errno not in (errno.ENOTEMPTY, errno.EEXIST):
                        raise
                    _merge_into(scratch, out)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def _merge_into(scratch: Path, out: Path) -> None:
    """Move the finished files of ``scratch`` into the existing folder ``out``, one by one."""
    if not any(out.iterdir()):
        out.rmdir()
        os.rename(scratch, out)
        return
    for entry in sorted(scratch.iterdir()):
        target = out / entry.name
        if target.is_dir() and not target.is_symlink():
            shutil.rmtree(target)
        os.replace(entry, target)


def _umask() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return umask
