"""Signals (issue 21, class 7): Ctrl-C or SIGTERM at the start, middle and end of a local or Ray
batch, and Ctrl-C during ``run``: a message and exit 130, no traceback, finished rows kept (the
summary and plot too when every run finished), and no process of the batch left afterwards."""

from __future__ import annotations

import csv
import importlib.util
import json
import os
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest

from .conftest import cli

TAG = "PURE_COURSES_SIGNAL_TEST"


def _tagged() -> list[int]:
    """Pids of live processes whose environment carries this test's tag (all of a batch's
    processes inherit it: pool workers, Ray's servers, agents and workers)."""
    out = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            env = (entry / "environ").read_bytes()
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        if f"{TAG}={os.environ[TAG]}".encode() in env.split(b"\0"):
            if stat.rsplit(")", 1)[1].split()[0] != "Z":  # a zombie is already gone
                out.append(int(entry.name))
    return out


@pytest.fixture
def tag(monkeypatch):
    monkeypatch.setenv(TAG, uuid.uuid4().hex)
    yield
    left = _tagged()
    for pid in left:
        os.kill(pid, signal.SIGKILL)
    assert not left, f"processes of the batch left behind: {left}"


def _rows(path: Path) -> list[dict]:
    if not path.exists():
        return []
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


def _start(args, cwd, pipe=subprocess.PIPE):
    return subprocess.Popen(
        [sys.executable, "-m", "pure_courses.cli", *args],
        cwd=cwd,
        stdout=pipe,
        stderr=pipe,
        text=True,
        start_new_session=True,  # like a terminal's job: its own process group
    )


def _wait_rows(csv_path: Path, n: int, proc, timeout=240.0) -> None:
    deadline = time.time() + timeout
    while time.time() < deadline and proc.poll() is None:
        if len(_rows(csv_path)) >= n:
            return
        time.sleep(0.02)


def _no_leftovers(timeout=20.0) -> None:
    deadline = time.time() + timeout
    while _tagged() and time.time() < deadline:
        time.sleep(0.2)


def _interrupt_batch(batch_dir, executor, when, sig=signal.SIGINT, to_group=True):
    spec = batch_dir / "spec.yaml"
    spec.write_text(spec.read_text().replace("seeds: 1", "seeds: 2"))  # 24 runs
    out = batch_dir / "out"
    args = ["batch", "spec.yaml", "--jobs", "2", "--out", "out", "--no-progress"]
    proc = _start([*args, "--executor", executor], batch_dir)
    if when == "start":
        time.sleep(1.5 if executor == "local" else 6.0)
    elif when == "middle":
        _wait_rows(out / "results.csv", 3, proc)
    else:
        _wait_rows(out / "results.csv", 24, proc, timeout=600)
    for i in range(2 if when == "end-twice" else 1):  # an impatient user presses it twice
        time.sleep(0.4 * i)
        if proc.poll() is not None:
            break
        if to_group:  # a terminal's Ctrl-C reaches the whole foreground job
            os.killpg(proc.pid, sig)
        else:
            proc.send_signal(sig)
    _stdout, stderr = proc.communicate(timeout=180)
    _no_leftovers()
    assert "Traceback" not in stderr and "BrokenPipeError" not in stderr, stderr
    rows = _rows(out / "results.csv")
    keys = [r["key"] for r in rows]
    assert len(keys) == len(set(keys)) and all(r["status"] == "ok" for r in rows)
    if not rows:  # stopped before the first run ended (maybe before the batch began)
        assert proc.returncode == 130 and "interrupted" in stderr, stderr
        return proc, rows, stderr
    # The summary and the plot of what finished are written, interrupted or not.
    assert (out / "summary.txt").exists() and (out / "scores.png").exists(), stderr
    if len(rows) == 24:
        assert proc.returncode in (0, 130), stderr
    else:
        assert proc.returncode == 130, stderr
        assert "interrupted: finished runs are saved; continue with --out out --resume" in stderr
    if proc.returncode == 130 and len(rows) < 24:
        done = cli(*args, "--resume", cwd=batch_dir)  # and resuming completes it exactly
        assert len(_rows(out / "results.csv")) == 24, done.stderr
    return proc, rows, stderr


@pytest.mark.parametrize("when", ["start", "middle", "end"])
@pytest.mark.slow
def test_ctrl_c_on_a_local_batch(batch_dir, tag, when):
    _interrupt_batch(batch_dir, "local", when)


@pytest.mark.parametrize("to_group", [False, True])
@pytest.mark.slow
def test_sigterm_on_a_local_batch_stops_it_without_worker_tracebacks(batch_dir, tag, to_group):
    proc, rows, stderr = _interrupt_batch(
        batch_dir, "local", "middle", sig=signal.SIGTERM, to_group=to_group
    )
    assert proc.returncode == 130 and 3 <= len(rows) < 24, stderr


@pytest.mark.slow
def test_sigkill_of_a_local_batch_leaves_no_workers(batch_dir, tag):
    from .conftest import COURSE

    (batch_dir / "courses" / "long.yaml").write_text(COURSE.format(name="long", limit=600.0))
    (batch_dir / "still.yaml").write_text("name: timeline\npoints: [[0, 0, 0, 0], [1, 0, 0, 0]]\n")
    args = ["batch", "--courses", "courses/long.yaml", "--seeds", "4", "--jobs", "2"]
    args += ["--policy", "still.yaml"]  # standing still until the time limit: long runs
    proc = _start([*args, "--out", "out", "--no-progress"], batch_dir, pipe=subprocess.DEVNULL)
    deadline = time.time() + 60
    while len(_tagged()) < 3 and time.time() < deadline:  # the batch and its two workers
        time.sleep(0.1)
    time.sleep(1.0)
    proc.kill()  # each run takes far longer than this; the workers die with the batch
    proc.wait(timeout=60)
    _no_leftovers(timeout=3.0)


@pytest.mark.slow
@pytest.mark.skipif(importlib.util.find_spec("ray") is None, reason="ray is not installed")
@pytest.mark.parametrize("when", ["start", "middle", "end-twice"])
def test_ctrl_c_on_a_ray_batch_leaves_no_ray_process(batch_dir, tag, when):
    _proc, _done, stderr = _interrupt_batch(batch_dir, "ray", when)
    assert "private network namespace" in stderr or "warning: cannot make" in stderr


@pytest.mark.slow
def test_ctrl_c_during_run_still_writes_json_and_record(tmp_path, tag):
    course = tmp_path / "long.yaml"
    from .conftest import COURSE

    course.write_text(COURSE.format(name="long", limit=600.0))
    (tmp_path / "still.yaml").write_text("name: timeline\npoints: [[0, 0, 0, 0], [1, 0, 0, 0]]\n")
    args = ["run", str(course), "--policy", "still.yaml", "--json", "out/card.json"]
    proc = _start([*args, "--record", "out/run.rec", "--quiet"], tmp_path)
    deadline = time.time() + 60  # the outputs' folder is made once the checks pass, before the run
    while not (tmp_path / "out").exists() and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(0.5)  # standing still for 600 s simulated takes several seconds
    os.killpg(proc.pid, signal.SIGINT)
    _out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "run: interrupted at t = " in err
    assert "--json, --record written" in err
    card = json.loads((tmp_path / "out" / "card.json").read_text())
    assert card["reason"] == "quit" and 0 < card["time_s"] < 600
    again = cli("replay", "out/run.rec", "--score", cwd=tmp_path)
    assert json.loads(again.stdout)["time_s"] == pytest.approx(card["time_s"])
