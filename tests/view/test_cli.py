"""The ``practice`` command: its options, its one-line errors and a headless ride."""

from __future__ import annotations

import argparse
import json

import pytest

from pure_courses.cli.practice import add_parser, parse_size
from pure_courses.errors import PureCoursesError


def parser():
    p = argparse.ArgumentParser(prog="pure-courses")
    add_parser(p.add_subparsers())
    return p


def test_options_parse():
    args = parser().parse_args(
        ["practice", "braking", "--rider", "mwcu-novice", "--scheme", "hacs1", "--nu-p", "0.4",
         "--headless", "--key-script", "k.yaml", "--max-seconds", "3", "--size", "1024x600",
         "--snapshot", "t=1:a.png", "--snapshot", "t=end:b.png"]
    )  # fmt: skip
    assert args.course == "braking" and args.rider == "mwcu-novice"
    assert args.scheme == "hacs1" and args.nu_p == 0.4 and args.headless
    assert args.max_seconds == 3.0 and args.size == (1024, 600)
    assert args.snapshot == ["t=1:a.png", "t=end:b.png"]
    assert args.func.__name__ == "run_practice"


@pytest.mark.parametrize("argv", [["--nu-p", "1.5"], ["--max-seconds", "0"], ["--size", "10x10"]])
def test_bad_values_are_usage_errors(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        parser().parse_args(["practice", "braking", *argv])
    assert exc.value.code == 2


def test_parse_size():
    assert parse_size("1280x720") == (1280, 720)
    with pytest.raises(argparse.ArgumentTypeError):
        parse_size("wide")


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["--headless"], "--key-script"),
        (["--headless", "--key-script", "missing.yaml"], "no such file"),
    ],
)
def test_user_errors_are_one_line(argv, match, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    args = parser().parse_args(["practice", "hallway-forward", *argv])
    with pytest.raises(PureCoursesError, match=match) as err:
        args.func(args)
    assert "\n" not in str(err.value)


def test_bad_snapshot_is_refused_before_riding(tmp_path):
    script = tmp_path / "keys.yaml"
    script.write_text("[{t: 0.5, down: w}]\n")
    args = parser().parse_args(
        ["practice", "hallway-forward", "--headless", "--key-script", str(script),
         "--snapshot", "t=soon:x.png"]
    )  # fmt: skip
    with pytest.raises(PureCoursesError, match="--snapshot"):
        args.func(args)


def write_script(tmp_path, text="[{t: 0.5, down: w}, {t: 2.5, up: w}]\n"):
    path = tmp_path / "keys.yaml"
    path.write_text(text)
    return path


def test_headless_ride_prints_and_saves_the_card(tmp_path, capsys):
    script = write_script(tmp_path)
    out = tmp_path / "card.json"
    end = tmp_path / "end.png"
    args = parser().parse_args(
        ["practice", "hallway-forward", "--headless", "--key-script", str(script),
         "--max-seconds", "4", "--json", str(out), "--snapshot", f"t=end:{end}"]
    )  # fmt: skip
    assert args.func(args) == 0
    card = json.loads(out.read_text())
    assert card["reason"] == "max-time" and card["time_s"] == pytest.approx(4.0, abs=0.01)
    assert card["status"] == "timeout"
    assert card["metrics"]["path_length_m"] > 1.0
    assert card["policy"] == "keyboard" and card["course"] == "hallway-forward"
    assert "path_length_m" in capsys.readouterr().out
    assert end.is_file()


def test_a_bad_key_script_is_one_line(tmp_path):
    script = write_script(tmp_path, "[{t: 0.5, down: x}]\n")
    args = parser().parse_args(
        ["practice", "hallway-forward", "--headless", "--key-script", str(script)]
    )
    with pytest.raises(PureCoursesError, match=r"keys\.yaml") as err:
        args.func(args)
    assert "\n" not in str(err.value)


def test_record_writes_the_ride(tmp_path):
    script = write_script(tmp_path)
    rec = tmp_path / "ride.json"
    args = parser().parse_args(
        ["practice", "hallway-forward", "--headless", "--key-script", str(script),
         "--max-seconds", "3", "--record", str(rec)]
    )  # fmt: skip
    assert args.func(args) == 0
    data = json.loads(rec.read_text())
    assert data["policy"] == "keyboard"


def test_rerun_saves_an_rrd(tmp_path):
    script = write_script(tmp_path)
    rrd = tmp_path / "ride.rrd"
    args = parser().parse_args(
        ["practice", "hallway-forward", "--headless", "--key-script", str(script),
         "--max-seconds", "2", "--rerun", str(rrd)]
    )  # fmt: skip
    assert args.func(args) == 0
    assert rrd.is_file() and rrd.stat().st_size > 1000


@pytest.mark.slow
def test_no_display_is_one_line_and_exit_2(tmp_path):
    import os
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    proc = subprocess.run(
        [sys.executable, "-m", "pure_courses.cli", "practice", "hallway-forward"],
        cwd=tmp_path, capture_output=True, text=True, timeout=120, env=env,
    )  # fmt: skip
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines()[-1] == "no display: use --headless --key-script FILE"
    assert "Traceback" not in proc.stderr


def _wait_for_cpu(pid: int, seconds: float) -> None:
    """Wait until process ``pid`` has used ``seconds`` of CPU (a point in its work, whatever
    the machine's load)."""
    import os
    import time

    tick = os.sysconf("SC_CLK_TCK")
    deadline = time.time() + 60
    while time.time() < deadline:
        fields = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()
        if (int(fields[11]) + int(fields[12])) / tick >= seconds:
            return
        time.sleep(0.02)


@pytest.mark.slow
def test_ctrl_c_in_practice_exits_130_and_keeps_the_card(tmp_path):
    import os
    import signal
    import subprocess
    import sys

    script = write_script(tmp_path, "[{t: 0.5, down: w}, {t: 1.0, up: w}]\n")  # then stand
    out = tmp_path / "card.json"
    rec = tmp_path / "ride.json"
    (tmp_path / "slow.yaml").write_text(  # a long course, so the ride is still going at SIGINT
        "name: long\narena: {min: [0, 0], max: [4, 400]}\nstart: {x: 2, y: 1}\n"
        "time_limit_s: 600\nroute: [[2, 1], [2, 399]]\ngoal: {center: [2, 399], radius: 0.3}\n"
    )
    proc = subprocess.Popen(
        [sys.executable, "-m", "pure_courses.cli", "practice", "slow.yaml", "--headless",
         "--key-script", str(script), "--json", str(out), "--record", str(rec)],
        cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env=dict(os.environ),
    )  # fmt: skip
    _wait_for_cpu(proc.pid, 1.5)  # past start-up (~0.7 s); 600 s simulated take ~3 s more
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    card = json.loads(out.read_text())
    assert card["status"] == "quit" and card["time_s"] > 0.5
    assert json.loads(rec.read_text())["result"]["reason"] == "request"


def test_json_dash_writes_the_card_to_stdout(tmp_path, capsys):
    script = write_script(tmp_path)
    args = parser().parse_args(
        ["practice", "hallway-forward", "--headless", "--key-script", str(script),
         "--max-seconds", "2", "--json", "-"]
    )  # fmt: skip
    assert args.func(args) == 0
    captured = capsys.readouterr()
    card = json.loads(captured.out)  # only the JSON on stdout
    assert card["status"] == "timeout" and card["reason"] == "max-time"
    assert not (tmp_path / "-").exists() and not __import__("pathlib").Path("-").exists()


def test_a_key_script_switching_the_scheme_replays_to_the_same_card(tmp_path, capsys):
    """practice --key-script with `c` --record, then replay --json: the same card."""
    from pure_courses.cli import main

    script = write_script(
        tmp_path,
        "[{t: 0.3, down: w}, {t: 1.5, down: c}, {t: 1.6, up: c}, {t: 2.4, down: c}, {t: 3, up: w}]\n",
    )
    rec, card_out, again_out = (
        tmp_path / "ride.json",
        tmp_path / "card.json",
        tmp_path / "again.json",
    )
    argv = ["practice", "hallway-forward", "--headless", "--key-script", str(script),
            "--scheme", "hics2", "--max-seconds", "4", "--record", str(rec),
            "--json", str(card_out)]  # fmt: skip
    assert main(argv) == 0
    card = json.loads(card_out.read_text())
    assert card["scheme"] == "hacs2"  # hics2 -> hacs1 -> hacs2
    assert [c["scheme"] for c in card["scheme_changes"]] == ["hacs1", "hacs2"]
    t1, t2 = (c["t"] for c in card["scheme_changes"])
    assert t1 == pytest.approx(1.5, abs=0.011) and t2 == pytest.approx(2.4, abs=0.011)
    printed = capsys.readouterr().out
    assert f"scheme switched to hacs1 at {t1:.2f} s, hacs2 at {t2:.2f} s" in printed
    assert main(["replay", str(rec), "--json", str(again_out)]) == 0
    again = json.loads(again_out.read_text())
    for key in ("status", "score", "terms", "metrics", "infractions", "scheme", "scheme_changes"):
        assert again[key] == card[key], key
