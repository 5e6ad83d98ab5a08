"""batch --cohort: rows carry the individual; the novice cohorts complete the hard courses."""

from __future__ import annotations

import csv

import pytest

from pure_courses.cli import main
from pure_courses.paths import courses_dir

COHORTS = courses_dir().parent / "cohorts"


@pytest.mark.slow
def test_novice_cohorts_complete_the_hardest_courses_in_90_percent_of_runs(tmp_path, capsys):
    out = tmp_path / "b"
    argv = ["batch", "--courses", "turn-left-0.6", "projected-sweep", "braking", "--cohort"]
    argv += [str(COHORTS / "novice-abi.yaml"), str(COHORTS / "novice-mwcu.yaml")]
    assert main([*argv, "--jobs", "2", "--out", str(out), "--no-progress"]) == 0
    rows = list(csv.DictReader((out / "results.csv").open()))
    assert len(rows) == 36
    assert {r["rider"] for r in rows} >= {"abi-f1", "mwcu-m3"}
    for group in ("able_bodied", "manual_wheelchair_user"):
        mine = [r for r in rows if r["group"] == group]
        assert len(mine) == 18 and {r["experience"] for r in mine} == {"novice"}
        assert sum(r["completed"] == "True" for r in mine) >= 0.9 * len(mine)
    text = (out / "summary.txt").read_text()
    assert "per group" in text and "manual_wheelchair_user" in text
