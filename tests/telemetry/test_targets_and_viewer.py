"""``--rerun`` targets and the viewer command: a viewer started here listens on 127.0.0.1 only.

No viewer is started: the process launcher is replaced by a fake that records the command.
"""

from __future__ import annotations

from pathlib import Path
from typing import ClassVar

import pytest

from pure_courses.errors import PureCoursesError
from pure_courses.telemetry import viewer
from pure_courses.telemetry.viewer import DEFAULT_PORT, parse_target, viewer_command


@pytest.mark.parametrize(
    ("value", "kind", "url"),
    [
        ("spawn", "spawn", "rerun+http://127.0.0.1:9876/proxy"),
        ("spawn=9100", "spawn", "rerun+http://127.0.0.1:9100/proxy"),
        ("connect", "connect", "rerun+http://127.0.0.1:9876/proxy"),
        ("connect=9001", "connect", "rerun+http://127.0.0.1:9001/proxy"),
        ("connect=10.1.2.3:9001", "connect", "rerun+http://10.1.2.3:9001/proxy"),
        ("connect=viewer.lab", "connect", "rerun+http://viewer.lab:9876/proxy"),
        ("connect=rerun+http://h:1/proxy", "connect", "rerun+http://h:1/proxy"),
    ],
)
def test_viewer_targets(value, kind, url):
    target = parse_target(value)
    assert (target.kind, target.url, target.path) == (kind, url, None)
    assert target.live


def test_file_target(tmp_path):
    target = parse_target(str(tmp_path / "run.RRD"))
    assert (target.kind, target.path, target.live) == ("file", tmp_path / "run.RRD", False)


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ("run.txt", r"--rerun run.txt: expected PATH\.rrd, spawn or connect"),
        ("spawn=abc", "port 'abc' is not a number"),
        ("spawn=70000", "outside 1..65535"),
        ("connect=http://h:1/proxy", "URL scheme must be one of"),
        ("connect=rerun+http://h:1/x", "ends in /proxy"),
        ("no/such/dir/run.rrd", "directory no/such/dir does not exist"),
    ],
)
def test_bad_targets(value, message):
    with pytest.raises(PureCoursesError, match=message):
        parse_target(value)


def test_viewer_command_binds_loopback():
    cmd = viewer_command(("run.rrd",))
    assert cmd[1:3] == ["--bind", "127.0.0.1"]
    assert cmd[-1] == "run.rrd"
    assert "0.0.0.0" not in cmd and "::" not in cmd


def test_rerun_executable_prefers_the_override(monkeypatch):
    monkeypatch.setenv("RERUN_CLI_PATH", "/opt/rerun/bin/rerun")
    assert viewer.rerun_executable() == "/opt/rerun/bin/rerun"
    monkeypatch.delenv("RERUN_CLI_PATH")
    found = Path(viewer.rerun_executable())
    assert found.name.startswith("rerun") and found.exists()


class _FakePopen:
    """Records the command instead of starting a process."""

    commands: ClassVar[list[list[str]]] = []

    def __init__(self, cmd, **kwargs):
        _FakePopen.commands.append(list(cmd))
        self.kwargs = kwargs
        self.pid = 4242
        self.returncode = None

    def poll(self):
        return self.returncode


def test_spawned_viewer_listens_on_loopback_only(monkeypatch):
    _FakePopen.commands = []
    answers = iter([False, False, True])  # nothing there; then, after the start, it listens
    monkeypatch.setattr(viewer.subprocess, "Popen", _FakePopen)
    monkeypatch.setattr(viewer, "_listening", lambda port, host="127.0.0.1": next(answers))
    assert viewer.spawn_viewer(9123, timeout_s=5.0) == 4242
    (cmd,) = _FakePopen.commands
    assert cmd[cmd.index("--bind") + 1] == "127.0.0.1"
    assert cmd[cmd.index("--port") + 1] == "9123"
    assert "--expect-data-soon" in cmd


def test_a_viewer_already_listening_is_reused(monkeypatch):
    _FakePopen.commands = []
    monkeypatch.setattr(viewer.subprocess, "Popen", _FakePopen)
    monkeypatch.setattr(viewer, "_listening", lambda port, host="127.0.0.1": True)
    assert viewer.spawn_viewer(DEFAULT_PORT) is None
    assert _FakePopen.commands == []


def test_a_viewer_that_cannot_start_is_a_one_line_error(monkeypatch):
    class Dead(_FakePopen):
        def poll(self):
            self.returncode = 1
            return 1

    monkeypatch.setattr(viewer.subprocess, "Popen", Dead)
    monkeypatch.setattr(viewer, "_listening", lambda port, host="127.0.0.1": False)
    with pytest.raises(
        PureCoursesError, match=r"viewer exited with code 1 .* use --rerun PATH\.rrd"
    ):
        viewer.spawn_viewer(9124, timeout_s=5.0)


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.filterwarnings("ignore:RRD file has no footer")  # the receiver writes none
@pytest.mark.slow
def test_a_run_streams_to_a_listening_rerun(tmp_path, rerun_cli_env):
    """``connect=PORT`` streams the run over gRPC: the SDK's headless receiver (``rerun --save``,
    no viewer, bound to 127.0.0.1) gets the same recording a file would hold."""
    import signal
    import subprocess
    import time

    from pure_courses.telemetry import attach_rerun

    from .conftest import braking_simulation, read_rrd, rerun_binary

    port, received = _free_port(), tmp_path / "received.rrd"
    receiver = subprocess.Popen(
        [rerun_binary(), "--bind", "127.0.0.1", "--port", str(port), "--save", str(received)],
        env=rerun_cli_env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 30
        while True:  # until it listens
            try:
                viewer.require_viewer(f"rerun+http://127.0.0.1:{port}/proxy")
                break
            except PureCoursesError:
                if time.monotonic() > deadline or receiver.poll() is not None:
                    raise
                time.sleep(0.1)
        live = braking_simulation()
        sink = attach_rerun(live, f"connect={port}")
        result = live.run()
        sink.close()
        size, still = -1, 0
        while still < 5 and time.monotonic() < deadline + 30:  # the file stops growing
            time.sleep(0.1)
            now = received.stat().st_size if received.exists() else -1
            size, still = now, (still + 1 if now == size and now > 0 else 0)
    finally:
        receiver.send_signal(signal.SIGINT)
        receiver.wait(timeout=30)
    saved = braking_simulation()
    sink = attach_rerun(saved, str(tmp_path / "saved.rrd"))
    assert saved.run().t == result.t
    sink.close()
    got, want = read_rrd(received), read_rrd(tmp_path / "saved.rrd")
    for c in (got, want):
        c.static.pop("/__properties")  # start times
    assert got.static == want.static
    assert set(got.temporal) == set(want.temporal)
    for entity in ("/plots/speed_mps", "/map/device"):
        for component in want.temporal[entity]:
            assert got.rows(entity, component)[1] == want.rows(entity, component)[1], entity
