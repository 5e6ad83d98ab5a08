"""The shipped courses: they load, match the JSON Schema and are fair to drive."""

from __future__ import annotations

import itertools
import math
import re

import jsonschema
import pytest
import yaml

from pure_courses.config.course import CourseFile
from pure_courses.course import Course, course_json_schema, list_courses, load_course
from pure_courses.course.geometry import (
    distance,
    point_along,
    point_polyline_distance,
    point_segment_distance,
    polyline_segments,
    segments_intersect,
)
from pure_courses.paths import courses_dir, repo_root

REQUIRED_SET = {
    "braking",
    "hallway-forward",
    "turn-left-1.2",
    "turn-left-0.9",
    "turn-left-0.6",
    "turn-right-1.2",
    "turn-right-0.9",
    "turn-right-0.6",
    "sideways",
    "slalom",
    "projected-sweep",
    "indoor",
}
PATHS = list_courses()
STEMS = [p.stem for p in PATHS]


def _course(stem: str) -> Course:
    return load_course(courses_dir() / f"{stem}.yaml")


def _route_samples(course: Course, step: float = 0.01) -> list[tuple[float, float]]:
    n = max(2, math.ceil(course.route_length_m / step))
    return [point_along(course.route, course.route_length_m * i / n) for i in range(n + 1)]


def test_the_spec_set_is_shipped() -> None:
    assert REQUIRED_SET <= set(STEMS)


@pytest.mark.parametrize("stem", STEMS)
def test_loads_and_names_itself_after_the_file(stem: str) -> None:
    course = _course(stem)
    assert course.name == stem
    assert course.description
    assert course.source_text == (courses_dir() / f"{stem}.yaml").read_text(encoding="utf-8")


@pytest.mark.parametrize("stem", STEMS)
def test_matches_the_json_schema(stem: str) -> None:
    data = yaml.safe_load((courses_dir() / f"{stem}.yaml").read_text(encoding="utf-8"))
    jsonschema.Draft202012Validator(course_json_schema()).validate(data)


@pytest.mark.parametrize("stem", STEMS)
def test_has_outer_walls_route_checkpoints_goal_and_time(stem: str) -> None:
    course = _course(stem)
    lo, hi = course.arena.min, course.arena.max
    corners = {(lo[0], lo[1]), (hi[0], lo[1]), (hi[0], hi[1]), (lo[0], hi[1])}
    assert any(corners <= set(w) for w in course.walls), "outer walls round the arena"
    assert course.checkpoints
    # the route starts at the start pose and ends in the goal zone
    assert distance(course.route[0], course.start.position) < 1e-9
    assert course.goal.contains(course.route[-1])
    # time enough at a slow 0.3 m/s average, and not absurdly long
    assert course.route_length_m / 0.3 <= course.time_limit_s <= 300


@pytest.mark.parametrize("stem", STEMS)
def test_route_keeps_the_footprint_off_walls_and_tape(stem: str) -> None:
    course = _course(stem)
    r = course.footprint_m
    samples = _route_samples(course)
    solid = course.solid_segments()
    tape = course.tape_segments()
    clear_solid = min(point_segment_distance(p, s) for p in samples for s in solid)
    assert clear_solid >= r + 0.2, f"{clear_solid - r:.3f} m between footprint and a wall"
    if tape:
        clear_tape = min(point_segment_distance(p, s) for p in samples for s in tape)
        assert clear_tape >= r + 0.05, f"{clear_tape - r:.3f} m between footprint and tape"


@pytest.mark.parametrize("stem", STEMS)
def test_route_passes_the_gates_in_order(stem: str) -> None:
    course = _course(stem)
    crossings = []
    done = 0.0
    for a, b in polyline_segments(course.route):
        for i, gate in enumerate(course.checkpoints):
            if segments_intersect((a, b), gate):
                # arc length of the crossing, from the gate line's intersection with ab
                (x1, y1), (x2, y2) = gate
                dx, dy = b[0] - a[0], b[1] - a[1]
                den = dx * (y2 - y1) - dy * (x2 - x1)
                t = ((x1 - a[0]) * (y2 - y1) - (y1 - a[1]) * (x2 - x1)) / den
                crossings.append((done + t * distance(a, b), i))
        done += distance(a, b)
    order = [i for _, i in sorted(set(crossings))]
    assert sorted(set(order)) == list(range(len(course.checkpoints)))
    firsts = [order.index(i) for i in range(len(course.checkpoints))]
    assert firsts == sorted(firsts)


@pytest.mark.parametrize("stem", STEMS)
def test_start_heading_matches_the_route(stem: str) -> None:
    course = _course(stem)
    (x0, y0), (x1, y1) = course.route[:2]
    route_dir = math.atan2(y1 - y0, x1 - x0)
    diff = (route_dir - course.start.heading_rad + math.pi) % (2 * math.pi) - math.pi
    expected = -math.pi / 2 if course.route_heading == "hold" else 0.0
    assert diff == pytest.approx(expected, abs=1e-9)


HALLWAY_ROUTES = [s for s in STEMS if s.startswith(("turn-", "hallway-", "sideways", "projected"))]


@pytest.mark.parametrize("stem", HALLWAY_ROUTES)
def test_route_runs_on_the_hallway_centreline(stem: str) -> None:
    course = _course(stem)
    (hallway,) = course.hallways
    for p in _route_samples(course):
        assert point_polyline_distance(p, hallway.centerline) < 1e-3


@pytest.mark.parametrize("stem", [s for s in STEMS if s.startswith("turn-")])
def test_turn_courses_turn_the_named_way_at_the_named_width(stem: str) -> None:
    match = re.fullmatch(r"turn-(left|right)-(\d\.\d)", stem)
    assert match
    course = _course(stem)
    (hallway,) = course.hallways
    assert hallway.width == float(match.group(2)) and hallway.edges == "tape"
    (ax, ay), (bx, by), (cx, cy) = hallway.centerline
    cross = (bx - ax) * (cy - by) - (by - ay) * (cx - bx)
    dot = (bx - ax) * (cx - bx) + (by - ay) * (cy - by)
    assert dot == pytest.approx(0.0)  # 90°
    assert (cross > 0) == (match.group(1) == "left")


def test_braking_lane() -> None:
    course = _course("braking")
    assert course.finish == "stop_after_indicator"
    (indicator,) = course.indicators
    assert indicator.diameter == 1.2 and indicator.threshold_mps == 1.4
    (lane,) = course.tape
    xs, ys = [p[0] for p in lane], [p[1] for p in lane]
    assert (max(xs) - min(xs), max(ys) - min(ys)) == pytest.approx((2.4, 4.8))
    assert lane[0] == lane[-1]  # closed rectangle
    x, y = course.start.position
    assert course.start.heading_rad == pytest.approx(math.pi / 2)  # along the lane
    assert min(xs) < x < max(xs) and min(ys) < y < max(ys)
    ahead = max(ys) - course.footprint_m - y
    assert y - min(ys) <= 0.6, "start near one end"
    assert ahead >= 4.0, "room to reach 1.4 m/s and still brake 2.5 m inside the lane"
    assert course.scoring.braking_lane_m == 4.8


def test_sideways_holds_the_heading() -> None:
    course = _course("sideways")
    assert course.route_heading == "hold"
    assert course.route_length_m >= 5.0


def test_slalom_gaps() -> None:
    course = _course("slalom")
    assert len(course.static_obstacles) >= 4
    assert {o.shape for o in course.static_obstacles} == {"box", "circle", "polygon"}
    for ob in course.static_obstacles:
        assert ob.edges == "wall"
        outline = ob.outline()
        for line in course.tape:
            gap = min(point_polyline_distance(p, line) for p in outline)
            assert gap >= 1.0
    # the route weaves: alternate sides of the obstacle line
    sides = [math.copysign(1, p[0] - 2.0) for p in course.route[1:-1]]
    assert all(a != b for a, b in itertools.pairwise(sides))


def test_indoor_has_doorways_corridor_turn_and_obstacle() -> None:
    course = _course("indoor")
    (corridor,) = course.hallways
    assert corridor.edges == "wall" and len(corridor.centerline) == 3
    assert any(o.edges == "wall" for o in course.static_obstacles)
    doors = [g for g in course.checkpoints if distance(*g) == pytest.approx(0.9)]
    assert len(doors) == 2
    for gate in doors:  # each doorway is a gap between two solid walls
        for end in gate:
            assert min(point_segment_distance(end, s) for s in course.solid_segments()) < 1e-9


def _all_keys(model) -> set[str]:
    import typing

    from pydantic import BaseModel

    keys = set()
    for name, info in model.model_fields.items():
        keys.add(name)
        stack = [info.annotation]
        while stack:
            tp = stack.pop()
            if isinstance(tp, type) and issubclass(tp, BaseModel):
                keys |= _all_keys(tp)
            stack += typing.get_args(tp)
    return keys


def test_readme_documents_every_key() -> None:
    readme = (repo_root() / "courses" / "README.md").read_text(encoding="utf-8")
    missing = sorted(k for k in _all_keys(CourseFile) | {"circle", "box"} if f"`{k}`" not in readme)
    assert missing == []


def test_readme_worked_example_is_valid_and_as_described() -> None:
    from pure_courses.course import parse_course

    readme = (repo_root() / "courses" / "README.md").read_text(encoding="utf-8")
    section = readme.split("## Worked example", 1)[1]
    text = section.split("```yaml\n", 1)[1].split("```", 1)[0]
    course = parse_course(yaml.safe_load(text), "README.md", text)
    assert course.start.heading_rad == pytest.approx(math.pi / 2)
    left, right = course.hallways[0].edge_lines()
    flat = [c for p in left + right for c in p]
    expected = [4.05, 0.3, 4.05, 3.55, 0.5, 3.55, 4.95, 0.3, 4.95, 4.45, 0.5, 4.45]
    assert flat == pytest.approx(expected, abs=1e-12)
    assert course.route_length_m == pytest.approx(6.4)
    (ob,) = course.projected_obstacles
    assert ob.period_s == pytest.approx(7.5)
    assert ob.position(0.0) == pytest.approx((2.0, 5.5))
    assert course.scoring.penalties.tape_crossing == 0.1
    assert course.scoring.penalties.wall_contact == 0.10
