"""Output paths checked before any work starts, and user-given names made safe to print.

Every command that writes files (``run``, ``practice``, ``replay``, ``batch``, ``study``) checks
its output options here first, so a run is never lost to an output path that cannot be written:
an empty path, a directory where a file is wanted (or the reverse), a path under a regular file,
or a place that cannot be written ends in one line ``--option PATH: message`` (exit code 2).
Missing parent directories are created, the same way for every option, once every check passed.

:func:`printable` is the one function every printer of a user-given name (a course or rider
file, a key, a path) passes it through: line breaks, ANSI escape sequences, other control
characters and lone surrogates become visible escapes, so a name can neither break a one-line
message, recolour the terminal nor crash the printer.
"""

from __future__ import annotations

import os
import stat
import tempfile
import unicodedata
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from pure_courses.errors import PureCoursesError

__all__ = [
    "OutputPath",
    "check_dir",
    "check_file",
    "check_outputs",
    "printable",
    "run_outputs",
    "write_text",
]

_UNSAFE = {"Cc", "Cf", "Cs", "Co", "Cn", "Zl", "Zp"}  # control, format, surrogate, unassigned...


def printable(text: object) -> str:
    """``text`` with every character a terminal would act on shown as an escape.

    >>> printable("a\\nb\\x1b[31mred")
    'a\\\\nb\\\\x1b[31mred'
    >>> printable("caf\\u00e9 \\udcff")
    'café \\\\udcff'
    """
    s = str(text)
    if s.isprintable():
        return s
    out = []
    for ch in s:
        if ch == " " or unicodedata.category(ch) not in _UNSAFE:
            out.append(ch)
        elif ch in "\n\r\t":
            out.append({"\n": "\\n", "\r": "\\r", "\t": "\\t"}[ch])
        elif ord(ch) < 0x100:
            out.append(f"\\x{ord(ch):02x}")
        elif ord(ch) < 0x10000:
            out.append(f"\\u{ord(ch):04x}")
        else:
            out.append(f"\\U{ord(ch):08x}")
    return "".join(out)


@dataclass(frozen=True)
class OutputPath:
    """An output option's value: ``option`` (e.g. ``--json``), the path, a file or a directory."""

    option: str
    path: Path
    directory: bool = False


def _fail(option: str, value: object, message: str) -> PureCoursesError:
    return PureCoursesError(f"{option} {printable(value)}: {message}")


def _parse(option: str, value: str | os.PathLike) -> Path:
    text = os.fspath(value)
    if not str(text).strip():
        raise PureCoursesError(f"{option}: an empty path; give a file or directory name")
    if "\x00" in str(text):
        raise _fail(option, text, "a path cannot contain a NUL byte")
    return Path(os.path.expanduser(text))


def _existing_ancestor(option: str, path: Path) -> Path:
    """The nearest ancestor of ``path`` that exists; it must be a directory."""
    parent = path.parent
    while True:
        try:
            st = parent.stat()
        except FileNotFoundError:
            if parent == parent.parent:
                break
            parent = parent.parent
            continue
        except NotADirectoryError:  # an ancestor further up is a file
            parent = parent.parent
            continue
        except OSError as err:
            raise _fail(option, path, f"cannot use {printable(parent)}: {err.strerror}") from None
        if not stat.S_ISDIR(st.st_mode):
            raise _fail(option, path, f"{printable(parent)} is a file, not a directory")
        break
    return parent


def _probe_dir(option: str, shown: Path, directory: Path) -> None:
    """Create and remove a file in ``directory``: the only sure test (read-only mounts, root)."""
    try:
        fd, name = tempfile.mkstemp(prefix=".pure-courses-probe-", dir=directory)
    except OSError as err:
        raise _fail(
            option, shown, f"cannot write in {printable(directory)}: {err.strerror}"
        ) from None
    os.close(fd)
    os.unlink(name)


def check_file(option: str, value: str | os.PathLike) -> Path:
    """Check that ``value`` names a file that can be written; returns it (parents not made yet)."""
    path = _parse(option, value)
    try:
        st = path.stat()
    except FileNotFoundError:
        st = None
    except NotADirectoryError:
        st = None  # a parent is a file: said below
    except OSError as err:
        raise _fail(option, path, f"cannot use it: {err.strerror}") from None
    if st is not None:
        if stat.S_ISDIR(st.st_mode):
            raise _fail(option, path, "is a directory; give a file name")
        if stat.S_ISREG(st.st_mode):
            try:
                with path.open("ab"):  # appending nothing changes nothing
                    pass
            except OSError as err:
                raise _fail(option, path, f"cannot be written: {err.strerror}") from None
            _probe_dir(option, path, path.parent)  # it is replaced through a new file
        elif not os.access(path, os.W_OK):
            raise _fail(option, path, "cannot be written (permission denied)")
        return path
    ancestor = _existing_ancestor(option, path)
    _probe_dir(option, path, ancestor)
    return path


def check_dir(option: str, value: str | os.PathLike) -> Path:
    """Check that ``value`` names a directory that exists or can be made, and can be written."""
    path = _parse(option, value)
    try:
        st = path.stat()
    except (FileNotFoundError, NotADirectoryError):
        st = None
    except OSError as err:
        raise _fail(option, path, f"cannot use it: {err.strerror}") from None
    if st is not None:
        if not stat.S_ISDIR(st.st_mode):
            raise _fail(option, path, "exists and is not a directory")
        _probe_dir(option, path, path)
        return path
    ancestor = _existing_ancestor(option, path)
    _probe_dir(option, path, ancestor)
    return path


def check_outputs(outputs: Iterable[OutputPath]) -> list[Path]:
    """Check every output, then create the missing directories (a directory output itself, a
    file output's parent). Two options naming the same path are refused."""
    outputs = list(outputs)
    seen: dict[Path, str] = {}
    paths = []
    for out in outputs:
        path = (check_dir if out.directory else check_file)(out.option, out.path)
        key = Path(os.path.abspath(path))
        if key in seen and not out.directory:
            raise _fail(out.option, path, f"is also the path of {seen[key]}; give each its own")
        seen[key] = out.option
        paths.append(path)
    for out, path in zip(outputs, paths, strict=True):
        target = path if out.directory else path.parent
        try:
            target.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise _fail(
                out.option, path, f"cannot create {printable(target)}: {err.strerror}"
            ) from None
    return paths


def run_outputs(args) -> list[OutputPath]:
    """The output files of a ``run``/``practice``/``replay``: ``--json``, ``--record``, a file
    ``--rerun`` and every ``--snapshot`` path (the options a command does not have are skipped)."""
    outs = []
    for option, attr in (("--json", "json"), ("--record", "record"), ("--video", "video")):
        value = getattr(args, attr, None)
        if value is not None and value != "-":
            outs.append(OutputPath(option, value))
    target = getattr(args, "rerun", None)
    if target is not None and getattr(target, "kind", None) == "file":
        outs.append(OutputPath("--rerun", target.path))
    if getattr(args, "snapshot", None):
        from pure_courses.view.snapshot import parse_snapshot_spec

        for spec in args.snapshot:
            outs.append(OutputPath("--snapshot", parse_snapshot_spec(spec).path))
    return outs


def write_text(option: str, path: str | os.PathLike, text: str) -> None:
    """Write a small text output, or one line saying why it could not be (a full disk...)."""
    try:
        Path(path).write_text(text, encoding="utf-8")
    except OSError as err:
        raise _fail(option, path, f"cannot write: {err.strerror or err}") from None
