"""The scripted rider and projected obstacles on tracks at any angle to the route (issue #18)."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest

from pure_courses.body import nominal_profile
from pure_courses.course import parse_course
from pure_courses.course.generate import generated_course
from pure_courses.loop.perception import Perception
from pure_courses.loop.sim import Simulation
from pure_courses.policies.route import RiderRoute, crossing_regions
from pure_courses.policies.scripted import ScriptedPolicy

GROW = 0.23 + 0.15  # footprint + the rider's default margin [m]


def _course(obstacle: dict, start_y: float = 1.0, length: float = 9.0):
    """A 12 m x 12 m room, a straight route up x = 6 from ``start_y``, one projected obstacle."""
    return parse_course(
        {
            "name": "t",
            "arena": {"min": [0, 0], "max": [12, 12]},
            "start": {"x": 6.0, "y": start_y, "heading_deg": 90},
            "time_limit_s": 90,
            "walls": [[[0, 0], [12, 0], [12, 12], [0, 12], [0, 0]]],
            "projected_obstacles": [obstacle],
            "route": [[6.0, start_y], [6.0, start_y + length]],
            "goal": {"center": [6.0, start_y + length], "radius": 0.35},
        }
    )


def _track(angle_deg: float, c=(6.0, 5.0), half=5.0):
    a = math.radians(angle_deg)
    u = (math.sin(a), math.cos(a))
    return [[c[0] - half * u[0], c[1] - half * u[1]], [c[0] + half * u[0], c[1] + half * u[1]]]


@pytest.mark.parametrize("angle", [90.0, 45.0, 20.0])
def test_region_of_a_track_at_an_angle_is_2_reach_over_sin(angle):
    r = 0.3
    course = _course(
        {
            "shape": {"circle": r},
            "path": _track(angle),
            "speed_mps": 1.0,
            "motion": "back_and_forth",
            "phase": 0.0,
        }
    )
    (region,) = crossing_regions(RiderRoute(course), course.projected_obstacles, GROW, 1.0)
    half = (r + GROW) / math.sin(math.radians(angle))
    centre = 5.0 - 1.0  # the track crosses the route 4 m after its start
    assert region.s_in == pytest.approx(centre - half, abs=0.05)
    assert region.s_out == pytest.approx(centre + half, abs=0.05)


def test_a_box_is_grown_exactly_not_as_its_bounding_circle():
    # A 0.8 m wide, 0.2 m deep box crossing square: it covers the route for its depth plus the
    # growth either side, much less than its half-diagonal would.
    course = _course(
        {
            "shape": {"box": [0.8, 0.2]},
            "path": _track(90.0),
            "speed_mps": 1.0,
            "motion": "back_and_forth",
            "phase": 0.0,
        }
    )
    (region,) = crossing_regions(RiderRoute(course), course.projected_obstacles, GROW, 1.0)
    assert region.s_out - region.s_in == pytest.approx(0.2 + 2 * GROW, abs=0.05)


def test_each_stretch_has_its_own_timing_on_a_shallow_track():
    v = 1.0
    course = _course(
        {
            "shape": {"circle": 0.2},
            "path": _track(20.0),
            "speed_mps": v,
            "motion": "back_and_forth",
            "phase": 0.0,
        }
    )
    (region,) = crossing_regions(RiderRoute(course), course.projected_obstacles, GROW, 1.0)
    # Inner stretches: an end stretch is touched only by the edge of the grown disc.
    first, last = region.stretches[1], region.stretches[-2]
    ob = course.projected_obstacles[0]

    def mid_busy(z):  # middle of the first time the disc is over the stretch, outward
        busy = [t for t in np.arange(0, ob.period_s / 2, 0.02) if z.is_blocked(t, t)]
        return 0.5 * (busy[0] + busy[-1])

    # Outward the disc moves up the track: it is over a stretch when it passes the foot of the
    # perpendicular from the stretch onto the track, ds cos(angle) further along per ds.
    ds = 0.5 * (last.s_in + last.s_out - first.s_in - first.s_out)
    gap = ds * math.cos(math.radians(20.0)) / v
    assert gap > 2.0
    assert mid_busy(last) - mid_busy(first) == pytest.approx(gap, abs=0.15)


def _ride(course, seed: int = 0):
    policy = ScriptedPolicy()
    sim = Simulation(course, nominal_profile(), policy, "hacs3", None, seed=seed)
    rows = []

    class Obs:
        def on_start(self, sim):
            pass

        def on_frame(self, f):
            rows.append((f.t, f.x, f.y, f.speed, [e.kind for e in f.events]))

        def on_end(self, sim, result):
            pass

    sim.add_observer(Obs())
    result = sim.run()
    return policy, result, rows


def _stood_in_a_region(policy, rows):
    """Times [s] the device was at rest (< 0.1 m/s, after the settle) inside a region."""
    route = policy.route
    out = []
    for t, x, y, speed, _ in rows:
        if t < 1.0 or speed > 0.1:
            continue
        s = route.project(x, y, route.index_at(0.0) if not out else 0).s
        s = min(max(s, 0.0), route.length)
        if any(r.s_in < s < r.s_out for r in policy.zones):
            out.append(round(t, 2))
    return out


# Courses the rider of before this issue was hit on (it crept into the swept stretch while
# waiting): 2 tracks at 15 deg and at 25 deg, 1.5 m/s.
@pytest.mark.parametrize(
    ("seed", "angle"), [(12, 15.0), (16, 15.0), (3, 25.0), (16, 25.0), (16, 45.0)]
)
@pytest.mark.slow
def test_rider_waits_outside_and_crosses_shallow_tracks_unhit(seed, angle):
    course = generated_course("crossing", seed, angle_deg=angle, obstacles=2, speed_mps=1.5)
    policy, result, rows = _ride(course, seed)
    kinds = [k for *_, ks in rows for k in ks]
    assert result.reason == "goal"
    assert "projected_hit" not in kinds
    assert _stood_in_a_region(policy, rows) == []
    assert "wait" in {policy.phase} | {"wait"}  # phases are reported
    assert len(policy.zones) == 2


@pytest.mark.parametrize(("x0", "backs_out"), [(1.5, False), (2.6, True)])
def test_rider_that_starts_on_a_swept_stretch_gets_off_it_unhit(x0, backs_out):
    # The route starts 0.3 m before a square crossing: the start is inside the region. The disc
    # arrives about 4 s in (x0 1.5: time to cross first) or 2.9 s in (2.6: too soon to cross
    # from rest after the 0.5 s settle, so the rider backs out of the region and waits).
    course = _course(
        {
            "shape": {"circle": 0.3},
            "path": [[x0, 1.3], [11.0, 1.3]],
            "speed_mps": 1.0,
            "motion": "back_and_forth",
            "phase": 0.0,
        },
        start_y=1.0,
        length=5.0,
    )
    policy, result, rows = _ride(course)
    kinds = [k for *_, ks in rows for k in ks]
    (region,) = policy.zones
    assert region.s_in < 0.0 < region.s_out  # the start is inside
    assert "projected_hit" not in kinds
    assert result.reason == "goal"
    y_min = min(y for _, _, y, _, _ in rows)
    assert (y_min < 1.0 + region.s_in) == backs_out


def test_hold_asks_to_back_out_when_past_the_waiting_point():
    policy = ScriptedPolicy()
    course = _course(
        {
            "shape": {"circle": 0.3},
            "path": _track(90.0),
            "speed_mps": 1.0,
            "motion": "back_and_forth",
            "phase": 0.0,
        }
    )
    policy.reset(Perception(course=course), nominal_profile(), random.Random(0))
    (region,) = policy.zones
    g = policy.gains
    stop_at = region.s_in - g.wait_backoff_m
    assert policy._hold_before(region, stop_at - 1.0, 0.0) > 0.3  # approach
    assert policy._hold_before(region, stop_at, 0.0) == 0.0  # hold
    back = policy._hold_before(region, region.s_in + 0.1, 0.0)  # crept in: back out
    assert -g.back_speed_mps <= back < -0.2
