"""Projected obstacles move along their path at the declared speed, period and phase."""

from __future__ import annotations

import math

import pytest

from pure_courses.course import ProjectedObstacle
from pure_courses.course.geometry import distance, point_polyline_distance

L_PATH = ((0.0, 0.0), (3.0, 0.0), (3.0, 4.0))  # 7 m
SQUARE = ((0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0))  # 8 m round


def _ob(path, motion: str, speed: float = 1.75, phase: float = 0.0) -> ProjectedObstacle:
    return ProjectedObstacle("circle", 0.3, None, path, speed, motion, phase)


def test_back_and_forth_period_and_turnarounds() -> None:
    ob = _ob(L_PATH, "back_and_forth")
    assert ob.path_length_m == pytest.approx(7.0)
    assert ob.period_s == pytest.approx(2 * 7.0 / 1.75)  # 8 s
    assert ob.position(0.0) == pytest.approx((0.0, 0.0))
    assert ob.position(3.0 / 1.75)[0] == pytest.approx(3.0)  # at the corner
    assert distance(ob.position(4.0), (3.0, 4.0)) < 1e-9  # far end at T/2
    assert distance(ob.position(8.0), (0.0, 0.0)) < 1e-9  # back home at T
    assert ob.position(6.0) == pytest.approx(ob.position(2.0))  # mirror about T/2


def test_loop_period_and_closure() -> None:
    ob = _ob(SQUARE, "loop", speed=2.0)
    assert ob.path_length_m == pytest.approx(8.0)  # closed implicitly
    assert ob.period_s == pytest.approx(4.0)
    assert ob.position(1.0) == pytest.approx((2.0, 0.0))
    assert ob.position(3.0) == pytest.approx((0.0, 2.0))
    assert ob.position(3.5) == pytest.approx((0.0, 1.0))  # on the closing side
    assert distance(ob.position(4.0), (0.0, 0.0)) < 1e-9


@pytest.mark.parametrize(("path", "motion"), [(L_PATH, "back_and_forth"), (SQUARE, "loop")])
@pytest.mark.parametrize("phase", [0.0, 0.3])
def test_moves_at_the_declared_speed_on_the_path(path, motion: str, phase: float) -> None:
    ob = _ob(path, motion, speed=1.7, phase=phase)
    dt = 1e-3
    track = ob.track
    speeds = []
    for i in range(int(2 * ob.period_s / dt)):
        t = i * dt
        p, q = ob.position(t), ob.position(t + dt)
        assert point_polyline_distance(p, track) < 1e-9
        speeds.append(distance(p, q) / dt)
    # chord speed equals 1.7 m/s except across a corner or a turnaround (a few steps)
    close = [s for s in speeds if abs(s - 1.7) < 1e-6]
    assert len(close) > 0.99 * len(speeds)
    assert max(speeds) <= 1.7 + 1e-6


@pytest.mark.parametrize("motion", ["back_and_forth", "loop"])
def test_phase_is_a_fraction_of_the_period(motion: str) -> None:
    base = _ob(SQUARE, motion, speed=1.3)
    shifted = _ob(SQUARE, motion, speed=1.3, phase=0.25)
    for t in (0.0, 0.7, 3.1, 11.9):
        assert shifted.position(t) == pytest.approx(base.position(t + 0.25 * base.period_s))
        assert base.position(t) == pytest.approx(base.position(t + base.period_s))
    assert _ob(SQUARE, motion, phase=1.0).position(0.4) == pytest.approx(
        _ob(SQUARE, motion).position(0.4)
    )


def test_sweep_course_obstacle_crosses_the_route_at_1_7_mps() -> None:
    from pure_courses.course import load_course
    from pure_courses.paths import courses_dir

    course = load_course(courses_dir() / "projected-sweep.yaml")
    (ob,) = course.projected_obstacles
    assert ob.speed_mps == 1.7 and ob.motion == "back_and_forth"
    xs = [ob.position(0.01 * i)[0] for i in range(int(ob.period_s / 0.01))]
    x_route = course.route[0][0]
    # it sweeps across the whole hallway on both sides of the route
    hallway = course.hallways[0]
    assert min(xs) < x_route - hallway.width / 2 and max(xs) > x_route + hallway.width / 2
    assert math.isclose(ob.period_s, 2 * 5.4 / 1.7)
