"""`study human-braking` (issue 17): the protocol's outputs, with what began each stop."""

from __future__ import annotations

import csv

from pure_courses.paths import courses_dir
from pure_courses.study.human_braking import run_human_braking

ROOT = courses_dir().parent


def test_study_writes_trials_table_and_figure_with_the_stop_cue(tmp_path):
    out = run_human_braking([str(ROOT / "cohorts" / "experienced.yaml")], tmp_path, trials=2)
    rows = list(csv.DictReader(out.csv.open()))
    assert len(rows) == 4 and {r["id"] for r in rows} == {"pilot-ab", "pilot-mwcu"}
    assert all(r["completed"] == "True" and r["in_lane"] == "True" for r in rows)
    assert {r["braked_on"] for r in rows} <= {"light", "lane"}
    # The able-bodied pilot brakes on the red light; its braking time is counted from it.
    ab = [r for r in rows if r["id"] == "pilot-ab"]
    assert any(r["braked_on"] == "light" for r in ab)
    assert all(1.0 < float(r["braking_time_s"]) < 3.0 for r in rows)
    table = out.table.read_text()
    assert "| in lane | braked on red |" in table
    assert "| AB experienced | 1 | 2/2 | 2/2 |" in table
    assert out.figure.stat().st_size > 10_000
