"""Robustness study: the scripted rider over generated courses it was not tuned on (issue #18)."""

from __future__ import annotations

import csv
import time

import pytest

from pure_courses.cli import main
from pure_courses.course.generate import families
from pure_courses.study.robustness import family_summary, run_robustness, summary_markdown

FAMILIES = list(families())
CROSSING = ("crossing", "crossing-loop")


@pytest.mark.slow
def test_nominal_rider_rides_100_generated_courses():
    """100 courses, every family in turn (fixed seeds 1000..1099): the nominal rider on HACS3
    completes >= 95 % without any infraction, and >= 95 % of the crossing families' courses
    without a projected hit. Every failure is listed by family and seed."""
    t0 = time.perf_counter()
    rows = []
    for i in range(100):
        rows += run_robustness([FAMILIES[i % len(FAMILIES)]], count=1, seed=1000 + i)
    wall = time.perf_counter() - t0
    failures = [
        f"{r['family']} --seed {r['seed']}: {r['reason']}, {r['infractions']} infraction(s)"
        f" {r['error']}"
        for r in rows
        if r["status"] != "ok" or not r["completed"] or r["infractions"]
    ]
    print(f"100 generated courses in {wall:.0f} s; failures: {failures or 'none'}")
    assert len(rows) == 100
    assert {r["family"] for r in rows} == set(FAMILIES)
    clean = sum(r["status"] == "ok" and r["completed"] and not r["infractions"] for r in rows)
    assert clean >= 95, failures
    crossing = [r for r in rows if r["family"] in CROSSING]
    unhit = sum(r["status"] == "ok" and r["projected_hit"] == 0 for r in crossing)
    assert unhit >= 0.95 * len(crossing), failures


def test_summary_counts_and_lists_failures():
    rows = [
        {
            "family": "a",
            "seed": s,
            "rider": "n",
            "scheme": "h",
            "status": "ok",
            "completed": s != 2,
            "reason": "goal" if s != 2 else "timeout",
            "time_s": 10.0 + s,
            "infractions": int(s == 1),
            "tape_crossing": 0,
            "wall_contact": 0,
            "projected_hit": int(s == 1),
            "missed_checkpoint": 0,
            "error": "",
        }
        for s in range(4)
    ]
    (summary,) = family_summary(rows)
    assert summary["runs"] == 4 and summary["completed"] == 3 and summary["clean"] == 2
    assert summary["projected_hit_runs"] == 1
    assert summary["median_time_s"] == 11.0 and summary["max_time_s"] == 13.0
    assert summary["failures"] == [(1, "1 projected_hit"), (2, "timeout")]
    text = summary_markdown([summary], "cmd")
    assert "| a | n | h | 4 | 75 % | 50 % | 1 | 11.0 | 13.0 |" in text
    assert "- a seed 1 (n, h): 1 projected_hit" in text
    assert "- a seed 2 (n, h): timeout" in text


def test_cli_writes_runs_and_summary(tmp_path, capsys):
    out = tmp_path / "rob"
    argv = ["study", "robustness", "--count", "2", "--seed", "7", "--families", "hallway,braking"]
    assert main([*argv, "--out", str(out)]) == 0
    rows = list(csv.DictReader((out / "runs.csv").open()))
    assert [(r["family"], r["seed"]) for r in rows] == [
        ("hallway", "7"),
        ("hallway", "8"),
        ("braking", "7"),
        ("braking", "8"),
    ]
    assert all(r["status"] == "ok" and r["completed"] == "True" for r in rows)
    text = (out / "summary.md").read_text()
    assert "| hallway | nominal | hacs3 | 2 | 100 % |" in text
    assert "| hallway |" in capsys.readouterr().out


def test_cli_rides_a_cohorts_individuals(tmp_path):
    cohort = tmp_path / "two.yaml"
    cohort.write_text(
        "name: two\nindividuals:\n"
        "  - {id: p1, sex: female, age_y: 30, mass_kg: 55, height_m: 1.62, group: able_bodied,"
        " experience: novice, torso_rom_deg: 35, torso_strength_nm: 60, seed: 1}\n"
        "  - {id: p2, sex: male, age_y: 40, mass_kg: 70, height_m: 1.75,"
        " group: manual_wheelchair_user, experience: novice, torso_rom_deg: 25,"
        " torso_strength_nm: 50, seed: 2}\n"
    )
    out = tmp_path / "rob"
    argv = ["study", "robustness", "--count", "1", "--families", "hallway", "--cohort"]
    assert main([*argv, str(cohort), "--out", str(out)]) == 0
    rows = list(csv.DictReader((out / "runs.csv").open()))
    assert sorted(r["rider"] for r in rows) == ["p1", "p2"]  # the individuals, not nominal
    assert (out / "cohort" / "p1.yaml").is_file()
    assert "| hallway | p2 | hacs3 | 1 |" in (out / "summary.md").read_text()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--count", "0"], "--count: expected a whole number >= 1, got 0"),
        (["--families", "nope"], "--families: unknown family 'nope'"),
        (["--scheme", "hacs9"], "--scheme: unknown 'hacs9'"),
        (["--seed", "-2"], "--seed: expected a whole number >= 0"),
    ],
)
def test_cli_bad_input_is_one_line(args, message, capsys, tmp_path):
    assert main(["study", "robustness", *args, "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err
    assert not (tmp_path / "x").exists()
