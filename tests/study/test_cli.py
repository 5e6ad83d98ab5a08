"""``pure-courses study braking``: argument checks (one-line errors) and an end-to-end run."""

from __future__ import annotations

import argparse
import csv

import pytest

from pure_courses.errors import PureCoursesError
from pure_courses.study.cli import add_parser
from pure_courses.study.options import StudyError, parse_grid, parse_schemes


def _main(argv: list[str]) -> int:
    """What the top-level CLI does: parse, call ``func``, print a user error as one line."""
    parser = argparse.ArgumentParser(prog="pure-courses")
    sub = parser.add_subparsers(dest="command")
    add_parser(sub)
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except PureCoursesError as err:
        print(str(err), file=__import__("sys").stderr)
        return 2


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["--schemes", "hics3"], "valid: hics1, hics2, hacs1"),
        (["--schemes", "hacs2"], "outside this study"),
        (["--schemes", ","], "no scheme"),
        (["--grid", "0:1.5:0.5"], "1.5 is outside [0, 1]"),
        (["--grid=-0.2,0.5"], "-0.2 is outside [0, 1]"),
        (["--grid", "0:1"], "START:STOP:STEP"),
        (["--grid", "0:1:0"], "STEP > 0"),
        (["--grid", "a,b"], "comma list"),
        (["--rider", "nobody"], "nominal.yaml"),
        (["--nodes-per-second", "0"], "--nodes-per-second"),
        (["--collocation", "euler"], "hermite-simpson"),
        (["--jobs", "0"], "--jobs"),
    ],
)
def test_bad_arguments_give_one_line_errors(argv, needle, tmp_path, capsys):
    code = _main(["study", "braking", "--out", str(tmp_path / "o"), *argv])
    err = capsys.readouterr().err
    assert code == 2
    assert len(err.strip().splitlines()) == 1
    assert needle in err
    assert not (tmp_path / "o").exists()  # nothing was run or written


def test_out_must_be_a_directory(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert _main(["study", "braking", "--out", str(f)]) == 2
    assert "not a directory" in capsys.readouterr().err


def test_grid_and_scheme_parsing():
    assert parse_grid("0:1:0.1") == tuple(i / 10 for i in range(11))
    assert parse_grid(" 1,0, 0.5 ,0.5") == (0.0, 0.5, 1.0)
    assert parse_schemes("HACS1,hics1,hacs1") == ("hacs1", "hics1")
    with pytest.raises(StudyError):
        parse_grid("")
    assert issubclass(StudyError, PureCoursesError)


def test_bare_study_prints_help(capsys):
    assert _main(["study"]) == 2
    assert "braking" in capsys.readouterr().err


@pytest.mark.slow
def test_end_to_end_run_writes_the_three_files(tmp_path, capsys):
    out = tmp_path / "study"
    code = _main(
        [
            "study",
            "braking",
            "--schemes",
            "hics1,hacs1",
            "--grid",
            "0,1",
            "--nodes-per-second",
            "4",
            "--jobs",
            "1",
            "--out",
            str(out),
        ]
    )
    text = capsys.readouterr().out
    assert code == 0
    assert "[4/4]" in text and "best per scheme" in text
    assert {p.name for p in out.iterdir()} == {"conditions.csv", "table.md", "sweep.png"}
    with (out / "conditions.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert [(r["scheme"], float(r["nu"])) for r in rows] == [
        ("hics1", 0.0),
        ("hics1", 1.0),
        ("hacs1", 0.0),
        ("hacs1", 1.0),
    ]
    assert "HACS-1" in (out / "table.md").read_text()
