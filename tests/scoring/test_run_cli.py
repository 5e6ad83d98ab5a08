"""`pure-courses run`: the JSON score card on the braking test and on a forced wall contact."""

import json
import os
import subprocess
import sys

import pytest

WALL_COURSE = """\
name: wall-ahead
arena: {min: [0, 0], max: [8, 4]}
start: {x: 1.0, y: 2.0, heading_deg: 0}
time_limit_s: 12
walls:
  - [[0, 0], [8, 0], [8, 4], [0, 4], [0, 0]]
  - [[5.0, 0.5], [5.0, 3.5]]
route: [[1.0, 2.0], [4.0, 2.0]]
goal: {center: [1.0, 3.4], radius: 0.3}
"""

# A rider that leans forward and keeps leaning: it is forced into the wall at x = 5.
LEAN = "name: timeline\npoints: [[0, 0, 0, 0], [0.6, 0, 0, 0], [1.2, 0.14, 0, 0]]\n"


def run_cli(*args, cwd):
    proc = subprocess.run(
        [sys.executable, "-m", "pure_courses.cli", "run", *args],
        cwd=cwd, capture_output=True, text=True, timeout=300, env=dict(os.environ),
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    return proc


@pytest.mark.slow
def test_run_json_on_the_braking_course(tmp_path):
    proc = run_cli("braking", "--json", "card.json", cwd=tmp_path)
    card = json.loads((tmp_path / "card.json").read_text())
    for key in ("completed", "time_s", "score", "terms", "infractions", "metrics"):
        assert key in card
    m = card["metrics"]
    assert card["completed"] and card["reason"] == "stopped"
    assert m["max_speed_mps"] > 1.4
    assert 0.2 < m["braking_distance_m"] < 3.0
    assert 0.2 < m["braking_time_s"] < 4.0
    assert m["braking_effort"] > 0 and m["braking_effort_per_s"] > 0
    for key in ("max_tilt_deg", "torso_rom_deg", "max_phri_nm", "path_length_m", "min_clearance_m"):
        assert isinstance(m[key], float)
    assert card["scheme"] == "hacs3" and card["rider"] == "nominal"
    assert "braking_distance_m" in proc.stdout  # the readable card on the terminal


@pytest.mark.slow
def test_forced_wall_contact_is_an_infraction_with_its_place(tmp_path):
    (tmp_path / "wall.yaml").write_text(WALL_COURSE)
    (tmp_path / "lean.yaml").write_text(LEAN)
    proc = run_cli("wall.yaml", "--policy", "lean.yaml", "--json", "-", cwd=tmp_path)
    card = json.loads(proc.stdout)  # --json -: the card on stdout, the readable one on stderr
    # The readable card's infraction table has units and the impact speed.
    header = next(line for line in proc.stderr.splitlines() if "kind" in line)
    for col in ("t [s]", "x [m]", "y [m]", "impact [m/s]"):
        assert col in header
    row = next(
        line for line in proc.stderr.splitlines() if "wall_contact │ " in line and "[1]" in line
    )
    wall = next(i for i in card["infractions"] if i["kind"] == "wall_contact")
    assert f"{wall['value']:.2f}" in row and wall["value"] > 0.3
    walls = [i for i in card["infractions"] if i["kind"] == "wall_contact"]
    assert walls, card["infractions"]
    first = walls[0]
    assert first["x"] == pytest.approx(5.0 - 0.23, abs=0.02)  # the footprint at the wall
    assert first["y"] == pytest.approx(2.0, abs=0.05)
    assert first["value"] > 0.3  # impact speed [m/s]
    assert card["terms"]["wall_contact"] == pytest.approx(0.9 ** len(walls))
    assert not card["completed"]
