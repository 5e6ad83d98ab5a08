"""Every malformed course file fails with one line naming the file and the key, exit code 2."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import jsonschema
import pytest
import yaml

from pure_courses.course import course_json_schema
from pure_courses.paths import courses_dir

MALFORMED = Path(__file__).parent / "malformed"

# file stem -> (key path in the error line, text the message must contain,
#               whether the JSON Schema alone already refuses the file)
EXPECTED: dict[str, tuple[str, str, bool]] = {
    # YAML itself
    "yaml_syntax": ("", "YAML syntax error", False),
    "duplicate_key": ("time_limit_s", "duplicate key, first at line 6 (line 7)", False),
    "empty": ("", "the file is empty", False),
    "top_level_list": ("", "expected a mapping of course keys", True),
    # unknown keys, with a suggestion when one is close
    "unknown_key_top": ("checkpoint", "unknown key; did you mean 'checkpoints'?", True),
    "unknown_key_nested": ("hallways[0].widht", "unknown key; did you mean 'width'?", True),
    "unknown_key_scoring": ("scoring.braking_lane", "did you mean 'braking_lane_m'?", True),
    "unknown_projected_shape": (
        "projected_obstacles[0].shape.disc",
        "unknown key; valid keys here: circle, box",
        True,
    ),
    # wrong types, saying what is expected
    "wrong_type_number": (
        "time_limit_s",
        "expected a number (s, > 0 and <= 600), got string 'sixty'",
        True,
    ),
    "wrong_type_bool": ("projected_obstacles[0].speed_mps", "expected a number (m/s,", True),
    "wrong_type_point": ("goal.center", "expected a point [x, y] (m), got number 4.6", True),
    "wrong_type_list": ("tape", "expected a list of tape polylines", True),
    "wrong_type_heading": ("start.heading_deg", "expected a number (deg,", True),
    "point_three_coords": ("goal.center", "expected a point [x, y] (m), got a list of 3", True),
    "empty_name": ("name", "expected a non-empty string", True),
    # missing keys
    "missing_key_top": ("start", "missing required key", True),
    "missing_key_nested": ("goal.radius", "missing required key", True),
    "missing_shape_key": ("static_obstacles[0].size", "missing required key for shape 'box'", True),
    "shape_key_mismatch": ("static_obstacles[0].size", "not used by shape 'circle'", True),
    "single_point_wall": ("walls[1]", "at least 2 points", True),
    "gate_three_points": ("checkpoints[0]", "exactly 2 points", True),
    # zero-length segments
    "zero_length_wall": ("walls[0][2]", "zero-length segment", False),
    "zero_length_tape": ("tape[0][1]", "zero-length segment", False),
    "zero_length_route": ("route[2]", "zero-length segment", False),
    "zero_length_centerline": ("hallways[0].centerline[1]", "zero-length segment", False),
    "zero_length_path": ("projected_obstacles[0].path[1]", "zero-length segment", False),
    "zero_length_gate": ("checkpoints[0][1]", "zero-length segment", False),
    # non-positive sizes, speeds, out-of-range fractions
    "negative_width": ("hallways[0].width", "must be > 0 and <= 100 m, got -0.6", True),
    "zero_radius": ("goal.radius", "must be > 0 and <= 100 m, got 0", True),
    "negative_size": ("static_obstacles[0].size[1]", "must be > 0 m, got -0.4", True),
    "zero_speed": (
        "projected_obstacles[0].speed_mps",
        "must be between 0.01 and 10 m/s, got 0",
        True,
    ),
    "negative_diameter": ("indicators[0].diameter", "must be > 0 and <= 100 m", True),
    "zero_circle_radius": ("projected_obstacles[0].shape.circle", "must be > 0 and <= 100", True),
    "zero_time_limit": ("time_limit_s", "must be > 0 and <= 600 s", True),
    "negative_footprint": ("footprint_m", "must be > 0 and <= 2 m", True),
    "phase_out_of_range": ("projected_obstacles[0].phase", "must be between 0 and 1", True),
    "penalty_out_of_range": ("scoring.penalties.tape_crossing", "must be between 0 and 1", True),
    # unknown enum values, listing the valid ones
    "unknown_edges": ("hallways[0].edges", "valid values: tape, wall", True),
    "unknown_motion": ("projected_obstacles[0].motion", "valid values: back_and_forth, loop", True),
    "unknown_finish": ("finish", "valid values: goal, stop_after_indicator", True),
    "unknown_shape": ("static_obstacles[0].shape", "valid values: box, circle, polygon", True),
    "unknown_route_heading": ("route_heading", "valid values: follow, hold", True),
    # impossible geometry
    "arena_inverted": ("arena.max", "must exceed arena.min", False),
    "start_in_wall": ("start", "overlaps walls[1]", False),
    "start_in_obstacle": ("start", "is inside static_obstacles[0] (box)", False),
    "start_outside_arena": ("start", "is not inside the arena", False),
    "route_outside_arena": ("route[2]", "point (6.6, 4) is outside the arena", False),
    "route_crosses_wall": ("route[1]", "crosses walls[1]", False),
    "goal_outside_arena": ("goal.center", "is not inside the arena", False),
    "hallway_corner_folds": ("hallways[0].centerline[2]", "the inner edge would fold", False),
    "hallway_reverses": ("hallways[0].centerline[1]", "turns back on itself", False),
    "loop_two_points": ("projected_obstacles[0].path", "a loop needs at least 3", False),
    "polygon_zero_area": ("static_obstacles[0].points", "zero area", False),
    "stop_without_indicator": ("finish", "needs at least one entry in indicators", False),
}


def _files() -> list[Path]:
    return sorted(MALFORMED.glob("*.yaml"))


def test_every_malformed_file_has_an_expectation() -> None:
    assert {p.stem for p in _files()} == set(EXPECTED)
    assert len(EXPECTED) >= 10


@pytest.mark.parametrize("stem", sorted(EXPECTED))
@pytest.mark.slow
def test_cli_reports_one_line_naming_the_key(stem: str) -> None:
    path = MALFORMED / f"{stem}.yaml"
    key, needle, _ = EXPECTED[stem]
    proc = subprocess.run(
        [sys.executable, "-m", "pure_courses.cli", "validate", str(path)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr
    prefix = f"{path}: {key}: " if key else f"{path}: "
    assert lines[0].startswith(prefix), lines[0]
    assert needle in lines[0], lines[0]
    assert proc.stdout == ""
    if stem not in ("empty", "top_level_list", "missing_key_top"):
        # faults inside the document carry the line of the key (or of its parent if missing)
        assert lines[0].endswith(")") and "(line " in lines[0], lines[0]


@pytest.mark.slow
def test_line_number_is_the_faulty_key() -> None:
    text = (MALFORMED / "negative_width.yaml").read_text().splitlines()
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "pure_courses.cli",
            "validate",
            str(MALFORMED / "negative_width.yaml"),
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    line = int(proc.stderr.rsplit("(line ", 1)[1].rstrip(")\n"))
    assert "width: -0.6" in text[line - 1]


@pytest.mark.parametrize(
    "stem", sorted(s for s, (_, _, by_schema) in EXPECTED.items() if by_schema)
)
def test_json_schema_refuses_structural_faults(stem: str) -> None:
    """The JSON Schema and the parser agree on keys, types, ranges and shape-specific keys."""
    data = yaml.safe_load((MALFORMED / f"{stem}.yaml").read_text())
    validator = jsonschema.Draft202012Validator(course_json_schema())
    assert list(validator.iter_errors(data)), f"the schema accepts {stem}.yaml"


@pytest.mark.parametrize(
    "stem",
    sorted(
        s
        for s, (key, _, by_schema) in EXPECTED.items()
        if not by_schema and key and s != "duplicate_key"
    ),
)
def test_faults_beyond_the_schema_are_schema_valid(stem: str) -> None:
    """Zero lengths and geometry need the parser: the schema alone lets these through."""
    data = yaml.safe_load((MALFORMED / f"{stem}.yaml").read_text())
    jsonschema.Draft202012Validator(course_json_schema()).validate(data)


@pytest.mark.parametrize("path", sorted(courses_dir().glob("*.yaml")), ids=lambda p: p.stem)
def test_fast_yaml_parser_reads_every_course_as_the_pure_one(path):
    from pure_courses.config import reader

    text = path.read_text()
    assert reader._Fast is not None  # libyaml is in PyYAML's wheels
    fast = reader._Builder("f").build(reader._Fast(text).get_single_node(), "", 0)
    pure = reader._Builder("p").build(reader._Pure(text).get_single_node(), "", 0)
    assert fast == pure == yaml.safe_load(text)
