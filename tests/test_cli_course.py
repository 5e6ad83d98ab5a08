"""The pure-courses command line: validate, list, schema, help, and one-line user errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import jsonschema
import pytest

from pure_courses import cli
from pure_courses.control.schemes import scheme_names
from pure_courses.course import course_json_schema, list_courses, load_course
from pure_courses.errors import ConfigError
from pure_courses.paths import courses_dir, repo_root, rider_models_dir

MALFORMED = Path(__file__).parent / "course" / "malformed"


def test_paths_point_into_the_repository() -> None:
    assert (repo_root() / "pure_courses" / "cli" / "__init__.py").is_file()
    assert courses_dir() == repo_root() / "courses" and courses_dir().is_dir()
    assert rider_models_dir() == repo_root() / "rider_models"


def test_validate_directory_prints_ok_per_course(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["validate", str(courses_dir())]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    lines = out.splitlines()
    paths = list_courses(courses_dir())
    assert lines == [f"ok  {p}  (course: {load_course(p).name})" for p in paths]


def test_validate_mixed_good_and_bad(capsys: pytest.CaptureFixture[str]) -> None:
    good = courses_dir() / "slalom.yaml"
    bad = MALFORMED / "negative_width.yaml"
    assert cli.main(["validate", str(good), str(bad), "no/such.yaml"]) == 2
    out, err = capsys.readouterr()
    assert out == f"ok  {good}  (course: slalom)\n"
    assert err.splitlines() == [
        f"{bad}: hallways[0].width: must be > 0 and <= 100 m, got -0.6 (line 12)",
        "no/such.yaml: no such file",
    ]


def test_list_shows_courses_riders_and_schemes(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["list"]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    for path in list_courses(courses_dir()):
        course = load_course(path)
        assert any(
            line.split()[0] == course.name and line.rstrip().endswith(course.description)
            for line in out.splitlines()
            if line.startswith("  ")
        ), course.name
    for rider in rider_models_dir().glob("*.yaml"):
        assert f"\n  {rider.stem} " in out  # the name, then its description
    tail = out.split("Control schemes (sensitivities they take):\n", 1)[1]
    schemes = [line.split()[0] for line in tail.splitlines()]
    assert schemes == scheme_names()
    assert {"baseline", "hics1", "hics2", "hacs1", "hacs2", "hacs3"} <= set(schemes)


def test_schema_prints_the_json_schema(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["schema"]) == 0
    out, _ = capsys.readouterr()
    schema = json.loads(out)
    assert schema == course_json_schema()
    jsonschema.Draft202012Validator.check_schema(schema)


def test_help_teaches_with_examples(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["--help"]) == 0
    out, _ = capsys.readouterr()
    assert "examples:" in out
    for command in ("validate", "list", "schema"):
        assert command in out
    assert "pure-courses validate courses/" in out
    assert cli.main(["validate", "--help"]) == 0
    assert "PATH" in capsys.readouterr().out


def test_usage_errors_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main([]) == 2
    assert "commands" in capsys.readouterr().err
    assert cli.main(["fly"]) == 2
    assert cli.main(["validate"]) == 2  # PATH is required


def test_user_errors_are_one_line_with_exit_2(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    def boom(args: object) -> int:
        raise ConfigError("x.yaml", "a.b", "first part\nsecond part")

    monkeypatch.setattr(cli, "_run_schema", boom)
    assert cli.main(["schema"]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err == "x.yaml: a.b: first part second part\n"


@pytest.mark.slow
def test_module_and_console_script_run() -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "pure_courses.cli", "validate", str(courses_dir() / "indoor.yaml")],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert (
        proc.returncode == 0
        and proc.stdout.startswith("ok  ")
        and "(course: indoor)" in proc.stdout
    )
    script = Path(sys.executable).parent / "pure-courses"
    if not script.exists():
        pytest.skip("console script not installed next to the interpreter")
    proc = subprocess.run([str(script), "list"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and "braking" in proc.stdout


def test_ctrl_c_outside_a_commands_own_handling_is_one_line_and_exit_130(capsys, monkeypatch):
    import pure_courses.cli as cli_module

    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli_module, "_run_list", interrupted)
    assert cli_module.main(["list"]) == 130
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "interrupted" in err and "Traceback" not in err
