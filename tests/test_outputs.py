"""Output paths (issue 21, class 3) and small hostile values (class 8): every output option of
every command is checked before any work starts (one line, exit 2), missing parents are made
the same way for each, and user-given names are printed safely."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from pure_courses.cli import main
from pure_courses.errors import PureCoursesError
from pure_courses.outputs import OutputPath, check_dir, check_file, check_outputs, printable

COURSE = """\
name: tiny
arena: {min: [0, 0], max: [8, 4]}
start: {x: 1.0, y: 2.0, heading_deg: 0}
time_limit_s: 2.0
walls:
  - [[0, 0], [8, 0], [8, 4], [0, 4], [0, 0]]
route: [[1.0, 2.0], [6.0, 2.0]]
goal: {center: [6.0, 2.0], radius: 0.4}
"""

BAD_PLACES = {
    "empty": ("", "an empty path"),
    "blank": ("  ", "an empty path"),
    "a directory": ("{tmp}", "is a directory"),
    "under a file": ("{tmp}/afile/x.{ext}", "afile is a file, not a directory"),
    "deep under a file": ("{tmp}/afile/a/b/x.{ext}", "afile is a file, not a directory"),
    "read-only place": ("/proc/pure-courses/x.{ext}", "cannot write in /proc"),
}


@pytest.fixture
def place(tmp_path):
    (tmp_path / "afile").write_text("not a directory\n")
    (tmp_path / "tiny.yaml").write_text(COURSE)
    return tmp_path


def _one_line_exit_2(capsys, argv, expect):
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and expect in lines[0], err
    return lines[0]


@pytest.mark.parametrize("case", sorted(BAD_PLACES))
@pytest.mark.parametrize(
    ("option", "ext"),
    [("--json", "json"), ("--record", "rec"), ("--rerun", "rrd"), ("--snapshot", "png")],
)
def test_run_refuses_a_bad_output_before_riding(place, capsys, monkeypatch, case, option, ext):
    value, expect = BAD_PLACES[case]
    value = value.format(tmp=place, ext=ext)
    if option == "--rerun" and not value.strip():
        pytest.skip("an empty --rerun is not a target (argparse refuses it)")
    if option == "--rerun" and case == "a directory":
        value = str(place / "dir.rrd")
        (place / "dir.rrd").mkdir()
    arg = f"t=end:{value}" if option == "--snapshot" else value
    if option == "--snapshot" and not value.strip():
        pytest.skip("an empty --snapshot path is refused by its parser (it must end in .png)")
    if option == "--snapshot" and case == "a directory":
        arg = f"t=end:{place / 'dir.png'}"
        (place / "dir.png").mkdir()
    import pure_courses.runner as runner

    ran = []
    monkeypatch.setattr(runner, "build_simulation", lambda *a, **k: ran.append(1))
    _one_line_exit_2(capsys, ["run", str(place / "tiny.yaml"), option, arg, "--quiet"], expect)
    assert not ran  # refused before any work


def test_run_makes_missing_parents_for_every_output(place, capsys):
    out = place / "new" / "deeper"
    code = main(
        [
            "run",
            str(place / "tiny.yaml"),
            "--json",
            str(out / "a" / "card.json"),
            "--record",
            str(out / "b" / "run.rec"),
            "--snapshot",
            f"t=end:{out / 'c' / 'end.png'}",
            "--quiet",
        ]
    )
    assert code == 0, capsys.readouterr().err
    assert (out / "a" / "card.json").stat().st_size > 100
    assert (out / "b" / "run.rec").stat().st_size > 100
    assert (out / "c" / "end.png").read_bytes()[:4] == b"\x89PNG"


def test_one_path_for_two_outputs_is_refused(place, capsys):
    same = str(place / "same.json")
    _one_line_exit_2(
        capsys,
        ["run", str(place / "tiny.yaml"), "--json", same, "--record", same],
        "is also the path of --json",
    )


@pytest.mark.parametrize("option", ["--out", "--rerun-dir"])
@pytest.mark.parametrize(
    ("value", "expect"),
    [
        ("{tmp}/afile", "exists and is not a directory"),
        ("{tmp}/afile/sub", "afile is a file, not a directory"),
        ("/proc/pure-courses/out", "cannot write in /proc"),
        ("", "an empty path"),
    ],
)
def test_batch_refuses_a_bad_directory_before_running(place, capsys, option, value, expect):
    argv = ["batch", "--courses", str(place / "tiny.yaml"), option, value.format(tmp=place)]
    if option == "--rerun-dir":
        argv += ["--out", str(place / "results")]
    _one_line_exit_2(capsys, argv, expect)
    assert not (place / "results" / "results.csv").exists()


def test_study_refuses_a_bad_out_before_solving(place, capsys):
    _one_line_exit_2(
        capsys, ["study", "braking", "--out", str(place / "afile" / "x")], "is a file, not a"
    )


def test_replay_refuses_a_bad_json_and_says_what_a_directory_is(place, capsys):
    _one_line_exit_2(capsys, ["replay", str(place)], "is a directory; give an .rrd recording")
    rec = place / "run.rec"
    assert main(["run", str(place / "tiny.yaml"), "--record", str(rec), "--quiet"]) == 0
    _one_line_exit_2(capsys, ["replay", str(rec), "--json", ""], "--json: an empty path")
    _one_line_exit_2(
        capsys, ["replay", str(rec), "--json", str(place / "afile" / "c.json")], "is a file"
    )


def test_practice_refuses_a_bad_output_and_infinite_seconds(place, capsys):
    keys = place / "keys.yaml"
    keys.write_text("[{t: 0.5, down: w}]\n")
    base = ["practice", str(place / "tiny.yaml"), "--headless", "--key-script", str(keys)]
    _one_line_exit_2(capsys, [*base, "--json", str(place)], "is a directory")
    for value in ("inf", "nan", "-1", "0"):
        _one_line_exit_2(capsys, [*base, "--max-seconds", value], "--max-seconds")


def test_check_functions_directly(tmp_path):
    (tmp_path / "f").write_text("x")
    assert check_file("--json", tmp_path / "f") == tmp_path / "f"  # an existing file is fine
    assert check_file("--json", tmp_path / "new" / "x.json") == tmp_path / "new" / "x.json"
    assert not (tmp_path / "new").exists()  # checking makes nothing
    assert check_dir("--out", tmp_path / "d" / "e") == tmp_path / "d" / "e"
    check_outputs([OutputPath("--out", tmp_path / "d" / "e", directory=True)])
    assert (tmp_path / "d" / "e").is_dir()
    with pytest.raises(PureCoursesError, match="NUL"):
        check_file("--json", "a\0b")
    assert os.listdir(tmp_path / "d" / "e") == []  # the write probe leaves nothing


@pytest.mark.skipif(os.geteuid() != 0 or not Path("/usr/bin/unshare").exists(), reason="root")
@pytest.mark.slow
def test_a_read_only_mount_is_refused(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    script = (
        f"mount --bind {ro} {ro} && mount -o remount,ro,bind {ro} && "
        f"{sys.executable} -m pure_courses.cli run braking --json {ro}/x.json --quiet"
    )
    proc = subprocess.run(["unshare", "-m", "sh", "-c", script], capture_output=True, text=True)
    if "mount" in proc.stderr and "pure-courses" not in proc.stderr and proc.returncode != 2:
        pytest.skip(f"cannot make a read-only mount here: {proc.stderr.strip()}")
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.strip().splitlines() == [
        f"--json {ro}/x.json: cannot write in {ro}: Read-only file system"
    ]


@pytest.mark.parametrize(
    ("raw", "shown"),
    [
        ("plain name", "plain name"),
        ("two\nlines", "two\\nlines"),
        ("\x1b[31mred\x1b[0m", "\\x1b[31mred\\x1b[0m"),
        ("lone \udcff surrogate", "lone \\udcff surrogate"),
        ("bidi \u202e override", "bidi \\u202e override"),
        ("café ✓", "café ✓"),
    ],
)
def test_printable_shows_what_a_terminal_would_act_on(raw, shown):
    assert printable(raw) == shown
    printable(raw).encode("utf-8")  # always encodable: printing cannot crash


@pytest.mark.slow
def test_hostile_course_names_print_safely(tmp_path):
    hostile = "evil\n\x1b[2J[bold]x[red\udcff"
    name = os.fsencode(hostile)  # the surrogate is the raw byte 0xff of a file name
    path = os.path.join(os.fsencode(str(tmp_path)), name + b".yaml")
    with open(path, "w") as fh:
        fh.write(COURSE.replace("name: tiny", "name: tiny"))
    env = dict(os.environ, PYTHONIOENCODING="utf-8")
    argv = [sys.executable, "-m", "pure_courses.cli"]
    batch = subprocess.run(
        [*argv, "batch", "--courses", str(tmp_path / "*.yaml"), "--out", "o", "--jobs", "1"],
        cwd=tmp_path,
        capture_output=True,
        env=env,
        timeout=300,
    )
    out = batch.stdout + batch.stderr
    assert batch.returncode == 0, out.decode(errors="replace")
    assert b"\x1b" not in out and b"Traceback" not in out
    shown = b"evil\\n\\x1b[2J[bold]x[red\\udcff"  # escaped, no markup read into it
    assert b"evil\\n\\x1b" in batch.stdout  # in the summary table (the cell wraps the rest)
    assert shown in (tmp_path / "o" / "summary.md").read_bytes()
    again = subprocess.run(  # the journal gives the same key back: nothing runs twice
        [*argv, "batch", "--courses", str(tmp_path / "*.yaml"), "--out", "o", "--resume"],
        cwd=tmp_path,
        capture_output=True,
        env=env,
        timeout=300,
    )
    assert again.returncode == 0 and b"0 run(s)" in again.stderr, again.stderr
    assert b"1 already done" in again.stderr and b"repaired" not in again.stderr
    bad = subprocess.run(
        [*argv, "validate", os.fsdecode(path) + ".missing"], capture_output=True, env=env
    )
    assert bad.returncode == 2 and len(bad.stderr.splitlines()) == 1
    assert b"\x1b" not in bad.stderr and b"\\x1b[2J" in bad.stderr


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")
@pytest.mark.parametrize("option", ["--json", "--record"])
@pytest.mark.slow
def test_a_full_disk_is_one_line_and_the_card_is_still_shown(place, option):
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "pure_courses.cli",
            "run",
            str(place / "tiny.yaml"),
            option,
            "/dev/full",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.strip().splitlines() == [
        f"{option} /dev/full: cannot write: No space left on device"
        if option == "--json"
        else "run: cannot write an output (--record /dev/full): No space left on device"
    ]
    assert "score" in proc.stdout  # the score card was printed before the failing write
