"""``pure-courses replay`` and the ``--rerun`` arguments; ``run … --rerun out.rrd`` end to end.

The tests that need the recorder (``pure_courses.recording.record``) or the ``run`` command skip, with
the reason, until those exist; nothing here opens a viewer (the launcher is replaced).
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys

import numpy as np
import pytest

from pure_courses.errors import PureCoursesError
from pure_courses.telemetry import cli as tcli
from pure_courses.telemetry import entities as E
from pure_courses.telemetry import read_properties, viewer
from pure_courses.telemetry.viewer import RerunTarget

from .conftest import read_rrd, rerun_binary

SCORE_KEYS = ("completed", "reason", "time_s", "score", "terms", "infractions", "metrics")


def _replay_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="pure-courses")
    tcli.add_parser(parser.add_subparsers())
    return parser


def _main(argv: list[str]) -> int:
    """The project's command line."""
    from pure_courses.cli import main

    return main(argv)


def _verify(path, env) -> None:
    proc = subprocess.run(
        [rerun_binary(), "rrd", "verify", str(path)],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr


def test_replay_of_an_rrd_opens_a_loopback_viewer(recorded_run, monkeypatch):
    calls = []
    monkeypatch.setattr(viewer.subprocess, "call", lambda cmd, **kw: calls.append((cmd, kw)) or 0)
    args = _replay_parser().parse_args(["replay", str(recorded_run.path)])
    assert args.func(args) == 0
    ((cmd, kw),) = calls
    assert cmd[cmd.index("--bind") + 1] == "127.0.0.1"
    assert cmd[-1] == str(recorded_run.path)
    assert kw["env"]["RERUN_APP_ONLY"] == "true"


def test_a_viewer_that_cannot_open_is_a_one_line_error(recorded_run, monkeypatch):
    monkeypatch.setattr(viewer.subprocess, "call", lambda cmd, **kw: 1)
    args = _replay_parser().parse_args(["replay", str(recorded_run.path)])
    with pytest.raises(PureCoursesError, match=r"viewer exited with code 1 \(no display\?\)"):
        args.func(args)


def test_replay_refuses_what_does_not_apply(recorded_run, tmp_path):
    parser = _replay_parser()
    args = parser.parse_args(["replay", str(recorded_run.path), "--score"])
    with pytest.raises(PureCoursesError, match="apply to recorded-input files"):
        args.func(args)
    args = parser.parse_args(["replay", str(tmp_path / "nothing.rec")])
    with pytest.raises(PureCoursesError, match="no such file"):
        args.func(args)


def test_bad_rerun_value_is_a_usage_error(capsys):
    parser = argparse.ArgumentParser(prog="pure-courses run")
    tcli.add_rerun_argument(parser)
    with pytest.raises(SystemExit) as exc:
        parser.parse_args(["--rerun", "out.txt"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "argument --rerun: out.txt: expected PATH.rrd, spawn or connect" in err
    assert parser.parse_args(["--rerun", "spawn"]).rerun == RerunTarget(
        "spawn", url="rerun+http://127.0.0.1:9876/proxy"
    )
    assert parser.parse_args([]).rerun is None


def test_rerun_setup_attaches_a_sink(tmp_path):
    from .conftest import braking_simulation

    assert tcli.rerun_setup(None) is None
    from pure_courses.telemetry.rerun import RerunSink

    setup = tcli.rerun_setup(str(tmp_path / "x.rrd"), name="test run")
    sim = braking_simulation()
    close = setup(sim)
    (sink,) = sim.observers
    assert isinstance(sink, RerunSink) and close == sink.close  # the hook's "finish"
    sim.run(max_time=0.1)
    close(None)
    assert read_properties(tmp_path / "x.rrd")[""]["RecordingInfo:name"] == "test run"


def test_batch_files_are_named_by_run_key(tmp_path):
    parser = argparse.ArgumentParser()
    tcli.add_rerun_argument(parser, directory=True)
    assert parser.parse_args([]).rerun_dir is None
    folder = parser.parse_args(["--rerun-dir", str(tmp_path / "rrd")]).rerun_dir
    path = tcli.batch_rerun_path(folder, "braking|mwcu-novice|hics1|nu=0.5|seed=2")
    assert path == tmp_path / "rrd" / "braking_mwcu-novice_hics1_nu=0.5_seed=2.rrd"
    assert path.parent.is_dir()
    assert tcli.rrd_file_name("../../etc/x") == "etc_x.rrd"  # stays in its directory


@pytest.mark.slow
def test_the_cli_module_does_not_import_rerun():
    code = (
        "import sys, pure_courses.telemetry.cli, pure_courses.telemetry;"
        "sys.exit(1 if 'rerun' in sys.modules else 0)"
    )
    assert subprocess.run([sys.executable, "-c", code], timeout=60).returncode == 0


def test_is_rrd_reads_the_magic(recorded_run, tmp_path):
    renamed = tmp_path / "run.bin"
    renamed.write_bytes(recorded_run.path.read_bytes()[:64])
    other = tmp_path / "run.rec"
    other.write_text("course: {}\n")
    assert tcli.is_rrd(recorded_run.path) and tcli.is_rrd(renamed) and not tcli.is_rrd(other)


# --- through the `run` command and the recorder --------------------------------------------


@pytest.mark.slow
def test_run_with_rerun_writes_a_verified_self_explaining_file(tmp_path, rerun_cli_env):
    out, card_path = tmp_path / "out.rrd", tmp_path / "card.json"
    assert _main(["run", "braking", "--rerun", str(out), "--json", str(card_path)]) == 0
    _verify(out, rerun_cli_env)
    card = json.loads(card_path.read_text())
    contents = read_rrd(out)
    labels = contents.static[f"/{E.COURSE}"]["LineStrips3D:labels"]
    for part in ("walls[0]", "tape[0]", "gate 0", "goal", "route"):
        assert part in labels
    _, speeds = contents.rows(f"/{E.SPEED}", "Scalars:scalars")
    assert max(s[0] for s in speeds) == card["metrics"]["max_speed_mps"]
    # The footprint ends where the run ended (the end event carries the place).
    _, centers = contents.rows(f"/{E.DEVICE}", "Ellipsoids3D:centers", True)
    _, events = contents.rows(f"/{E.LOG_EVENTS}", "TextLog:text", True)
    end = re.match(r"\w+ at \(([-\d.]+), ([-\d.]+)\) m", events[-1])
    assert end and np.allclose(centers[-1][:2], [float(end[1]), float(end[2])], atol=0.006)
    # The infraction log holds the card's infractions, at their times.
    times, texts = (
        contents.rows(f"/{E.LOG_INFRACTIONS}", "TextLog:text", True)
        if any("infractions" in e for e in contents.temporal)
        else (np.array([]), [])
    )
    renamed = {"tape_enter": "tape_crossing"}
    logged = sorted(
        (renamed.get(s.split()[0], s.split()[0]), round(t * 1e-9, 6))
        for t, s in zip(times, texts, strict=True)
    )
    expected = sorted((i["kind"], round(i["t"], 6)) for i in card["infractions"])
    assert logged == expected
    props = read_properties(out)
    assert props["course"]["name"] == "braking"
    recorded = json.loads(props["score_card"]["json"])
    assert {k: recorded[k] for k in SCORE_KEYS} == {k: card[k] for k in SCORE_KEYS}


@pytest.mark.slow
def test_replay_of_a_recorded_run_reproduces_its_score_card(tmp_path, capsys, rerun_cli_env):
    card_path, rec_path, again = (
        tmp_path / "card.json",
        tmp_path / "run.rec",
        tmp_path / "again.rrd",
    )
    assert _main(["run", "braking", "--json", str(card_path), "--record", str(rec_path)]) == 0
    capsys.readouterr()
    assert _main(["replay", str(rec_path), "--score", "--rerun", str(again)]) == 0
    replayed = json.loads(capsys.readouterr().out)
    original = json.loads(card_path.read_text())
    assert {k: replayed[k] for k in SCORE_KEYS} == {k: original[k] for k in SCORE_KEYS}
    _verify(again, rerun_cli_env)
    recorded = json.loads(read_properties(again)["score_card"]["json"])
    assert {k: recorded[k] for k in SCORE_KEYS} == {k: original[k] for k in SCORE_KEYS}


# --- bad input: one line, exit 2 ------------------------------------------------------------


def _free_port() -> int:
    import socket

    with socket.socket() as s:  # a free port with nobody listening
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_run_to_an_unwritable_rrd_is_refused_before_the_run(tmp_path, capsys):
    taken = tmp_path / "taken.rrd"
    taken.mkdir()  # a directory where the file would go
    card_path = tmp_path / "card.json"
    assert _main(["run", "braking", "--rerun", str(taken), "--json", str(card_path)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and not card_path.exists()  # checked before any work starts
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "--rerun" in err and str(taken) in err and "directory" in err


def test_run_connecting_to_nobody_still_prints_the_card(tmp_path, capsys):
    port = _free_port()
    card_path = tmp_path / "card.json"
    code = _main(["run", "braking", "--rerun", f"connect={port}", "--json", str(card_path)])
    assert code == 2
    out, err = capsys.readouterr()
    assert json.loads(card_path.read_text())["reason"]
    assert "Score" in out or "score" in out
    assert err.count("\n") == 1 and "Traceback" not in err
    assert f"no Rerun viewer listens at 127.0.0.1:{port}" in err
    assert "the run was not recorded" in err


# A file cut short within its first message (rerun-sdk >= 0.46 reads a longer cut file up to its
# last complete message, as the viewer then shows it).
@pytest.mark.parametrize("damage", ["cut", "garbage", "empty"])
def test_replay_of_a_damaged_rrd_is_one_line(recorded_run, tmp_path, capsys, monkeypatch, damage):
    calls = []
    monkeypatch.setattr(viewer.subprocess, "call", lambda cmd, **kw: calls.append(cmd) or 0)
    data = recorded_run.path.read_bytes()
    bad = tmp_path / "bad.rrd"
    bad.write_bytes({"cut": data[:100], "garbage": b"RRF2" + bytes(300), "empty": b""}[damage])
    assert _main(["replay", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(f"{bad}: not a readable Rerun recording (")
    assert calls == []  # no viewer opened on it


def test_a_batch_run_records_its_score_card(tmp_path):
    """``run_once`` hands the card to what the setup hook returned (the sink's close)."""
    from pure_courses.batch import execute
    from pure_courses.runner import RunSpec, course_path

    run = RunSpec(str(course_path("braking")), "nominal", "hacs3", (), 7, "scripted")
    row = execute(run, str(tmp_path / "rrd"))
    assert row["status"] == "ok", row
    (path,) = (tmp_path / "rrd").glob("*.rrd")
    props = read_properties(path)
    assert props["score_card"]["score"] == pytest.approx(float(row["score"]))
    assert props["run"]["seed"] == 7


@pytest.mark.slow  # the SDK gives up on the gone viewer after ~10 s of its own
def test_a_viewer_that_closes_during_the_run_still_gets_the_card_printed(
    tmp_path, capsys, monkeypatch
):
    # A viewer listens when the run starts recording and is gone before the end (closed by its
    # user, crashed): the close is one line, and the card is printed and written all the same.
    import socket

    from pure_courses.telemetry import rerun as sink_module

    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen()
    port = listener.getsockname()[1]

    def viewer_then_gone(url):
        viewer.require_viewer(url)  # it is there ...
        listener.close()  # ... and then it is not

    monkeypatch.setattr(sink_module, "require_viewer", viewer_then_gone)
    monkeypatch.setattr(sink_module, "FLUSH_TIMEOUT_S", 1.0)  # the SDK's retries end sooner
    card_path = tmp_path / "card.json"
    code = _main(["run", "braking", "--rerun", f"connect={port}", "--json", str(card_path)])
    assert code == 2
    out, err = capsys.readouterr()
    assert json.loads(card_path.read_text())["reason"]
    assert "core" in out.lower()
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "--rerun connect: the Rerun viewer did not take the last rows" in err
