"""Where a run's telemetry goes (``PATH.rrd``, ``spawn``, ``connect[=ADDR]``) and the Rerun viewer.

The viewer's own default is to listen on every interface (``--bind 0.0.0.0``); a viewer started
here always gets ``--bind 127.0.0.1`` so nothing listens beyond this machine. The Rerun SDK's
``rr.spawn()`` has no bind option (0.41–0.46), which is why the viewer process is started here
(the viewer's documented ``--bind`` and ``--port``) and the recording then connects to it with
``rec.connect_grpc``. Nothing in this module imports ``rerun``.

>>> parse_target("run.rrd").kind
'file'
>>> parse_target("connect=10.0.0.5:9000").url
'rerun+http://10.0.0.5:9000/proxy'
>>> parse_target("spawn").url
'rerun+http://127.0.0.1:9876/proxy'
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import urlsplit

from pure_courses.errors import PureCoursesError

__all__ = [
    "DEFAULT_PORT",
    "LOOPBACK",
    "RerunTarget",
    "open_in_viewer",
    "parse_target",
    "require_viewer",
    "rerun_executable",
    "spawn_viewer",
    "viewer_command",
]

DEFAULT_PORT = 9876  # the Rerun viewer's default gRPC port
LOOPBACK = "127.0.0.1"
SPAWN_TIMEOUT_S = 20.0  # [s] wait for a spawned viewer to accept connections
_URL_SCHEMES = ("rerun://", "rerun+http://", "rerun+https://")
_TARGET_HINT = "expected PATH.rrd, spawn or connect[=HOST:PORT | =URL]"


@dataclass(frozen=True)
class RerunTarget:
    """A parsed ``--rerun`` value.

    Attributes
    ----------
    kind : str
        ``file`` (save to :attr:`path`), ``spawn`` (start a viewer on 127.0.0.1 and stream to
        it) or ``connect`` (stream to a running viewer at :attr:`url`).
    path : Path or None
        The ``.rrd`` file of a ``file`` target.
    url : str or None
        The gRPC proxy URL of a ``spawn`` or ``connect`` target.
    port : int
        The port of a ``spawn`` target's viewer.
    """

    kind: str
    path: Path | None = None
    url: str | None = None
    port: int = DEFAULT_PORT

    @property
    def live(self) -> bool:
        """Whether someone watches while the run goes (a viewer), so chunks should be short."""
        return self.kind != "file"


def _grpc_url(host: str, port: int) -> str:
    return f"rerun+http://{host}:{port}/proxy"


def _port(text: str, where: str) -> int:
    try:
        port = int(text)
    except ValueError:
        raise PureCoursesError(f"{where}: port {text!r} is not a number") from None
    if not 0 < port < 65536:
        raise PureCoursesError(f"{where}: port {port} is outside 1..65535")
    return port


def _connect_url(addr: str, where: str) -> str:
    if addr.startswith(_URL_SCHEMES):
        if not addr.rstrip("/").endswith("/proxy"):
            raise PureCoursesError(f"{where}: a viewer URL ends in /proxy")
        return addr
    if "://" in addr:
        raise PureCoursesError(f"{where}: the URL scheme must be one of {', '.join(_URL_SCHEMES)}")
    host, sep, port = addr.rpartition(":")
    if not sep:  # a bare port, or a bare host
        if addr.isdigit():
            return _grpc_url(LOOPBACK, _port(addr, where))
        return _grpc_url(addr, DEFAULT_PORT)
    return _grpc_url(host or LOOPBACK, _port(port, where))


def parse_target(value: str, option: str = "--rerun") -> RerunTarget:
    """Parse ``PATH.rrd``, ``spawn`` (``spawn=PORT``) or ``connect`` (``connect=HOST:PORT``,
    ``connect=PORT``, ``connect=rerun+http://HOST:PORT/proxy``; default 127.0.0.1:9876).

    Parameters
    ----------
    value : str
        The target.
    option : str
        The option it came from, named in error messages (empty: none).

    Raises
    ------
    PureCoursesError
        A value of none of these forms, or an ``.rrd`` path in a directory that does not exist.
    """
    text = value.strip()
    where = f"{option} {value}" if option else value
    head, sep, arg = text.partition("=")
    if head == "spawn":
        port = _port(arg, where) if sep else DEFAULT_PORT
        return RerunTarget("spawn", url=_grpc_url(LOOPBACK, port), port=port)
    if head == "connect":
        url = _connect_url(arg, where) if sep and arg else _grpc_url(LOOPBACK, DEFAULT_PORT)
        return RerunTarget("connect", url=url)
    if text.lower().endswith(".rrd"):
        path = Path(text).expanduser()
        if not path.parent.is_dir():
            raise PureCoursesError(f"{where}: directory {path.parent} does not exist")
        return RerunTarget("file", path=path)
    raise PureCoursesError(f"{where}: {_TARGET_HINT}")


def rerun_executable() -> str:
    """Path of the ``rerun`` viewer binary: ``$RERUN_CLI_PATH``, the one shipped with the
    ``rerun-sdk`` wheel, or ``rerun`` on ``PATH``."""
    override = os.environ.get("RERUN_CLI_PATH")
    if override:
        return override
    try:
        import rerun_cli  # light: a directory holding the binary

        bundled = Path(rerun_cli.__file__).parent / ("rerun.exe" if os.name == "nt" else "rerun")
        if bundled.exists():
            return str(bundled)
    except ImportError:
        pass
    found = shutil.which("rerun") or shutil.which("rerun", path=str(Path(sys.executable).parent))
    if found is None:
        raise PureCoursesError("the Rerun viewer (rerun) was not found; install rerun-sdk")
    return found


def viewer_command(
    paths: tuple[str | Path, ...] = (), *, port: int | None = None, expect_data: bool = False
) -> list[str]:
    """Command line of a Rerun viewer bound to 127.0.0.1, opening ``paths`` (``.rrd`` files).

    >>> cmd = viewer_command(("run.rrd",), port=9000)
    >>> cmd[1:5], cmd[-1]
    (['--bind', '127.0.0.1', '--port', '9000'], 'run.rrd')
    """
    cmd = [rerun_executable(), "--bind", LOOPBACK]
    if port is not None:
        cmd += ["--port", str(port)]
    if expect_data:
        cmd.append("--expect-data-soon")
    return cmd + [str(p) for p in paths]


def _listening(port: int, host: str = LOOPBACK, timeout_s: float = 0.5) -> bool:
    try:
        with socket.create_connection((host, port), timeout=timeout_s):
            return True
    except OSError:
        return False


def require_viewer(url: str) -> None:
    """Check that something accepts connections at the viewer ``url`` (a ``connect`` target).

    Raises
    ------
    PureCoursesError
        Nothing listens there (the SDK would otherwise retry silently and drop the data).
    """
    parts = urlsplit(url.replace("rerun+", "", 1).replace("rerun://", "http://", 1))
    host = parts.hostname or LOOPBACK
    port = parts.port or (443 if parts.scheme == "https" else DEFAULT_PORT)
    if not _listening(port, host):
        raise PureCoursesError(
            f"--rerun connect: no Rerun viewer listens at {host}:{port}; start one "
            f"(rerun --bind {LOOPBACK} --port {port}) or use --rerun spawn"
        )


def _viewer_env() -> dict[str, str]:
    # As rr.spawn() does: the spawned process is only an app (no first-run opt-in prompt).
    return {**os.environ, "RERUN_APP_ONLY": "true"}


def spawn_viewer(port: int = DEFAULT_PORT, timeout_s: float = SPAWN_TIMEOUT_S) -> int | None:
    """Start a Rerun viewer listening on 127.0.0.1:``port`` and wait until it accepts connections.

    Returns the viewer's process id, or ``None`` when a viewer already listens there (it is
    reused, as ``rr.spawn()`` does). The viewer runs in its own session and outlives this process.

    Raises
    ------
    PureCoursesError
        The viewer exited or did not open its port within ``timeout_s`` [s] (e.g. no display).
    """
    if _listening(port):
        return None
    proc = subprocess.Popen(
        viewer_command(port=port, expect_data=True),
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=_viewer_env(),
        start_new_session=True,
    )
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if _listening(port):
            return proc.pid
        if proc.poll() is not None:
            raise PureCoursesError(
                f"the Rerun viewer exited with code {proc.returncode} (no display?); "
                "use --rerun PATH.rrd and open the file later"
            )
        time.sleep(0.05)
    raise PureCoursesError(
        f"the Rerun viewer did not open port {port} within {timeout_s:g} s; "
        "use --rerun PATH.rrd and open the file later"
    )


def open_in_viewer(path: str | Path) -> int:
    """Open an ``.rrd`` file in a new viewer bound to 127.0.0.1; returns 0 when it is closed.

    Raises
    ------
    PureCoursesError
        The viewer could not run (e.g. no display).
    """
    code = subprocess.call(viewer_command((path,)), env=_viewer_env())
    if code != 0:
        raise PureCoursesError(f"{path}: the Rerun viewer exited with code {code} (no display?)")
    return 0
