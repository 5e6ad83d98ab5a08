"""Parsing the course format: the SPEC §7 example, units, defaults, round trip, derived geometry."""

from __future__ import annotations

import dataclasses
import itertools
import math
from pathlib import Path

import pytest
import yaml

from pure_courses.config.check import check_paths
from pure_courses.course import (
    Course,
    Penalties,
    ScoringOptions,
    list_courses,
    load_course,
    parse_course,
)
from pure_courses.course.geometry import CIRCLE_OUTLINE_SIDES
from pure_courses.errors import ConfigError, PureCoursesError

# The reference example of SPEC §7, verbatim.
SPEC_EXAMPLE = """\
name: turn-left-0.6
description: 90° left turn in an extreme-narrow taped hallway
arena: {min: [0, 0], max: [6, 6]}
start: {x: 1.0, y: 0.6, heading_deg: 90}
time_limit_s: 60
walls:                       # solid polylines
  - [[0, 0], [6, 0], [6, 6], [0, 6], [0, 0]]
tape: []                     # floor-tape polylines (crossing = infraction)
hallways:
  - centerline: [[1.0, 0.3], [1.0, 4.0], [5.0, 4.0]]
    width: 0.6
    edges: tape              # tape | wall
static_obstacles:
  - {shape: box, center: [3.0, 2.0], size: [0.4, 0.4], edges: wall}
projected_obstacles:
  - shape: {circle: 0.3}     # or {box: [w, h]}
    path: [[2.5, 4.0], [2.5, 1.5]]
    speed_mps: 1.7
    motion: back_and_forth   # back_and_forth | loop
    phase: 0.0               # fraction of one period
indicators:
  - {center: [1.0, 5.0], diameter: 1.2, threshold_mps: 1.4}
checkpoints:
  - [[0.7, 2.0], [1.3, 2.0]] # gates, in order
route: [[1.0, 0.6], [1.0, 4.0], [4.6, 4.0]]
goal: {center: [4.6, 4.0], radius: 0.35}
finish: goal                 # goal | stop_after_indicator (the braking test: at rest after red)
"""

MINIMAL = {
    "name": "tiny",
    "arena": {"min": [0, 0], "max": [4, 4]},
    "start": {"x": 1, "y": 1},
    "route": [[1, 1], [1, 3]],
    "goal": {"center": [1, 3], "radius": 0.3},
}


@pytest.fixture
def example() -> Course:
    return parse_course(yaml.safe_load(SPEC_EXAMPLE), "spec.yaml", SPEC_EXAMPLE)


def test_spec_example_values_in_si_units(example: Course) -> None:
    assert example.name == "turn-left-0.6"
    assert example.arena.min == (0.0, 0.0) and example.arena.max == (6.0, 6.0)
    assert example.start.position == (1.0, 0.6)
    assert example.start.heading_rad == pytest.approx(math.pi / 2, abs=1e-15)
    assert example.time_limit_s == 60.0
    assert example.walls == (((0, 0), (6, 0), (6, 6), (0, 6), (0, 0)),)
    assert example.tape == ()
    (hallway,) = example.hallways
    assert hallway.centerline == ((1.0, 0.3), (1.0, 4.0), (5.0, 4.0))
    assert (hallway.width, hallway.edges) == (0.6, "tape")
    (box,) = example.static_obstacles
    assert (box.shape, box.center, box.size, box.edges) == ("box", (3.0, 2.0), (0.4, 0.4), "wall")
    assert box.radius is None and box.points is None
    (proj,) = example.projected_obstacles
    assert (proj.shape, proj.radius, proj.size) == ("circle", 0.3, None)
    assert (proj.speed_mps, proj.motion, proj.phase) == (1.7, "back_and_forth", 0.0)
    (indicator,) = example.indicators
    assert indicator.radius == 0.6 and indicator.threshold_mps == 1.4
    assert example.checkpoints == (((0.7, 2.0), (1.3, 2.0)),)
    assert example.route_length_m == pytest.approx(3.4 + 3.6)
    assert example.goal.center == (4.6, 4.0) and example.goal.radius == 0.35
    assert example.finish == "goal"


def test_spec_example_gets_the_documented_defaults(example: Course) -> None:
    assert example.route_heading == "follow"
    assert example.footprint_m == 0.23
    assert example.scoring == ScoringOptions(4.8, 0.05, Penalties(0.05, 0.10, 0.20, 0.10))


def test_round_trip_through_dict_and_yaml(example: Course) -> None:
    again = parse_course(example.to_dict())
    assert again == example
    dumped = yaml.safe_dump(example.to_dict(), sort_keys=False, allow_unicode=True)
    assert parse_course(yaml.safe_load(dumped), text=dumped) == example
    assert again.to_dict() == example.to_dict()


def test_source_text_and_path_are_kept(tmp_path: Path) -> None:
    path = tmp_path / "spec.yaml"
    path.write_text(SPEC_EXAMPLE, encoding="utf-8")
    course = load_course(path)
    assert course.source_path == path
    assert course.source_text == SPEC_EXAMPLE
    assert parse_course(yaml.safe_load(SPEC_EXAMPLE)).source_path is None
    assert course == parse_course(yaml.safe_load(SPEC_EXAMPLE))  # source not in equality


def test_course_is_frozen(example: Course) -> None:
    with pytest.raises(dataclasses.FrozenInstanceError):
        example.name = "other"  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        example.goal.radius = 1.0  # type: ignore[misc]


def test_minimal_course_defaults() -> None:
    course = parse_course(MINIMAL)
    assert course.description == "" and course.time_limit_s == 120.0
    assert course.start.heading_rad == 0.0
    assert course.walls == course.tape == course.hallways == course.checkpoints == ()
    assert course.finish == "goal"


def test_empty_optional_value_means_default() -> None:
    course = parse_course({**MINIMAL, "walls": None, "scoring": None, "tape": []})
    assert course.walls == () and course.scoring == ScoringOptions()


def test_heading_is_converted_from_degrees() -> None:
    course = parse_course({**MINIMAL, "start": {"x": 1, "y": 1, "heading_deg": -45}})
    assert course.start.heading_rad == pytest.approx(-math.pi / 4)


def test_solid_and_tape_segments_of_the_example(example: Course) -> None:
    solid = example.solid_segments()
    # 4 outer wall segments + 4 sides of the solid box; the hallway is taped
    assert len(solid) == 8
    assert ((0.0, 0.0), (6.0, 0.0)) in solid
    box_sides = [s for s in solid if 2.7 < s[0][0] < 3.3]
    assert len(box_sides) == 4
    tape = example.tape_segments()
    assert len(tape) == 4  # two edges of two segments each
    # the mitred edges of the 0.6 m hallway turning right at (1, 4)
    left, right = example.hallways[0].edge_lines()
    flat = [c for p in left + right for c in p]
    expected = [0.7, 0.3, 0.7, 4.3, 5.0, 4.3, 1.3, 0.3, 1.3, 3.7, 5.0, 3.7]
    assert flat == pytest.approx(expected, abs=1e-12)
    assert set(tape) == set(itertools.pairwise(left)) | set(itertools.pairwise(right))


def test_edges_decide_solid_or_tape() -> None:
    data = {
        **MINIMAL,
        "arena": {"min": [0, 0], "max": [10, 10]},
        "hallways": [{"centerline": [[5, 1], [5, 9]], "width": 1.0, "edges": "wall"}],
        "static_obstacles": [
            {"shape": "circle", "center": [8, 8], "radius": 0.5, "edges": "tape"},
            {"shape": "polygon", "points": [[8, 1], [9, 1], [8.5, 2]]},
        ],
        "tape": [[[1, 8], [2, 8]]],
    }
    course = parse_course(data)
    labels = {label for label, _ in course.labelled_segments("wall")}
    assert labels == {
        "hallways[0] left edge",
        "hallways[0] right edge",
        "static_obstacles[1] (polygon)",
    }
    tape_labels = [label for label, _ in course.labelled_segments("tape")]
    assert tape_labels.count("static_obstacles[0] (circle)") == CIRCLE_OUTLINE_SIDES
    assert tape_labels.count("tape[0]") == 1
    assert len(course.solid_segments()) == 2 + 3  # two hallway edges, a triangle
    with pytest.raises(ValueError):
        course.labelled_segments("glass")


def test_polygon_may_repeat_its_first_point_and_loop_path_too() -> None:
    data = {
        **MINIMAL,
        "arena": {"min": [0, 0], "max": [10, 10]},
        "static_obstacles": [{"shape": "polygon", "points": [[8, 1], [9, 1], [8.5, 2], [8, 1]]}],
        "projected_obstacles": [
            {
                "shape": {"box": [0.4, 0.2]},
                "path": [[6, 6], [8, 6], [8, 8], [6, 6]],
                "speed_mps": 1.0,
                "motion": "loop",
            }
        ],
    }
    course = parse_course(data)
    assert len(course.projected_obstacles[0].path) == 3
    assert course.projected_obstacles[0].size == (0.4, 0.2)
    assert course.static_obstacles[0].outline()[0] == course.static_obstacles[0].outline()[-1]


def test_errors_without_text_have_no_line_and_name_the_source() -> None:
    with pytest.raises(ConfigError) as info:
        parse_course({**MINIMAL, "goal": {"center": [1, 3], "radius": -1}}, source="mine")
    assert str(info.value) == "mine: goal.radius: must be > 0 and <= 100 m, got -1"
    assert (info.value.file, info.value.key) == ("mine", "goal.radius")


def test_start_overlapping_a_solid_circle_is_refused() -> None:
    data = {
        **MINIMAL,
        "static_obstacles": [{"shape": "circle", "center": [1.5, 1.0], "radius": 0.3}],
    }
    with pytest.raises(ConfigError, match=r"start: .*overlaps static_obstacles\[0\] \(circle\)"):
        parse_course(data)
    # a taped circle is no obstacle to the start
    data["static_obstacles"][0]["edges"] = "tape"
    assert parse_course(data).static_obstacles[0].edges == "tape"


def test_footprint_override_changes_the_start_check() -> None:
    near_wall = {**MINIMAL, "walls": [[[0, 0.75], [4, 0.75]]]}  # 0.25 m below the start
    assert parse_course(near_wall).footprint_m == 0.23
    with pytest.raises(ConfigError, match=r"footprint \(radius 0.3 m\).*overlaps walls\[0\]"):
        parse_course({**near_wall, "footprint_m": 0.3})
    assert parse_course({**near_wall, "footprint_m": 0.15}).footprint_m == 0.15


def test_load_course_file_errors(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="no such file"):
        load_course(tmp_path / "nope.yaml")
    with pytest.raises(ConfigError, match="is a directory"):
        load_course(tmp_path)
    bad = tmp_path / "latin1.yaml"
    bad.write_bytes(b"name: caf\xe9\n")
    with pytest.raises(ConfigError, match="not UTF-8"):
        load_course(bad)
    assert issubclass(ConfigError, PureCoursesError)


def test_list_courses_and_check_paths(tmp_path: Path) -> None:
    good = tmp_path / "a.yaml"
    good.write_text(SPEC_EXAMPLE, encoding="utf-8")
    (tmp_path / "b.yml").write_text("name: [\n", encoding="utf-8")
    (tmp_path / "notes.txt").write_text("not a course", encoding="utf-8")
    assert [p.name for p in list_courses(tmp_path)] == ["a.yaml", "b.yml"]
    results = check_paths([tmp_path, tmp_path / "missing.yaml"], kind="course")
    assert [(r.path.name, r.ok) for r in results] == [
        ("a.yaml", True),
        ("b.yml", False),
        ("missing.yaml", False),
    ]
    assert results[0].name == "turn-left-0.6"
    empty = tmp_path / "empty_dir"
    empty.mkdir()
    (result,) = check_paths([empty], kind="course")
    assert not result.ok and "no YAML or JSON files" in str(result.error)
    with pytest.raises(ConfigError, match="no such directory"):
        list_courses(tmp_path / "nowhere")
