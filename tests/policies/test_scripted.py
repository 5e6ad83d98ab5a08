"""The scripted rider (SPEC §6.3) on every shipped course: nominal rider, HACS3.

Each course is ridden once (module-scoped fixture); the tests share the traces.
"""

from __future__ import annotations

import math
import random

import numpy as np
import pytest

from pure_courses.body import nominal_profile
from pure_courses.course import list_courses
from pure_courses.loop.perception import Perception
from pure_courses.policies import make_policy
from pure_courses.policies.route import RiderRoute
from pure_courses.policies.scripted import SETTLE_S, ScriptedPolicy

from ._runs import ride, shipped_course

COURSES = [p.stem for p in list_courses()]
STOP_MPS = 0.05  # [m/s] the braking test's "at rest" (courses/braking.yaml scoring)


@pytest.fixture(scope="module")
def traces():
    return {name: ride(name, make_policy("scripted")) for name in COURSES}


def test_scripted_is_registered():
    assert isinstance(make_policy("scripted"), ScriptedPolicy)


@pytest.mark.parametrize("name", COURSES)
@pytest.mark.slow
def test_completes_every_shipped_course_without_infraction(traces, name):
    tr = traces[name]
    assert tr.result.completed, f"{name}: ended by {tr.result.reason} at {tr.result.t:.1f} s"
    assert tr.result.t < tr.course.time_limit_s
    assert tr.infractions() == []
    assert tr["clearance"].min() > 0.0  # the footprint never touched a wall or tape
    assert np.degrees(np.abs(tr["theta_f"]).max()) < 15.0  # far from a fall (25°)


@pytest.mark.slow
def test_sits_upright_while_the_seat_tares(traces):
    tr = traces["hallway-forward"]
    early = tr["t"] <= SETTLE_S
    assert np.all(tr["target_f"][early] == 0.0)
    assert np.all(tr["target_l"][early] == 0.0)
    assert np.all(tr["target_twist"][early] == 0.0)


@pytest.mark.parametrize("name", ["turn-left-0.6", "turn-right-0.6"])
def test_extreme_narrow_turn_is_ridden_slowly_and_on_the_centreline(traces, name):
    tr = traces[name]
    # 7 cm each side of the footprint: the rider keeps some of it all the way.
    assert tr["clearance"].min() > 0.02
    assert tr["speed"].max() < 0.6  # slowed down for the width
    wide = traces[name.replace("0.6", "1.2")]
    assert wide["speed"].max() > tr["speed"].max() + 0.3
    # Heading follows the route: 90° turned, left (+) or right (-), by twisting.
    turn = tr["psi"][-1] - tr["psi"][0]
    assert turn == pytest.approx(
        math.copysign(math.pi / 2, 1.0 if "left" in name else -1.0), abs=0.1
    )
    assert np.abs(tr["twist"]).max() > math.radians(5.0)


def test_sideways_course_is_ridden_by_frontal_lean_facing_forward(traces):
    tr = traces["sideways"]
    start = tr.course.start
    assert np.abs(tr["psi"] - start.heading_rad).max() < math.radians(3.0)
    assert tr["x"][-1] - tr["x"][0] > 5.0  # 6 m to the east = to the rider's right
    assert tr["target_l"].min() < -math.radians(3.0)  # leaning right
    assert np.abs(tr["target_f"][tr["t"] > 2.0]).max() < math.radians(4.0)


def test_moving_obstacle_course_waits_then_crosses_behind_it(traces):
    tr = traces["projected-sweep"]
    course = tr.course
    assert "projected_hit" not in tr.kinds()
    ob = course.projected_obstacles[0]
    gap = np.hypot(tr["x"] - tr["ob_x"], tr["y"] - tr["ob_y"]) - (course.footprint_m + ob.radius)
    assert gap.min() > 0.05
    # It waited: it came to rest short of the obstacle's track (y = 5) ...
    y_track = ob.path[0][1]
    reach = course.footprint_m + ob.radius
    near = (tr["y"] > y_track - 1.5) & (tr["y"] < y_track - reach)
    assert (near & (tr["speed"] < 0.1)).any()
    # ... and let the obstacle sweep across the route in front of it ...
    swept = near & (np.abs(tr["ob_x"] - tr["x"]) < 0.1)
    assert swept.any(), "the obstacle never crossed the route while the rider waited"
    # ... then crossed the track behind it and went on to the goal.
    t_cross = tr["t"][np.argmax(tr["y"] > y_track)]
    assert t_cross > tr["t"][swept][-1]
    assert tr.result.reason == "goal"


def braking_metrics(tr) -> dict[str, float]:
    """Braking distance [m] and time [s] from red to the first speed below 0.05 m/s."""
    red = np.flatnonzero(tr["red"] > 0)
    i0 = red[0]
    stop = np.flatnonzero((np.arange(len(tr["t"])) > i0) & (tr["speed"] < STOP_MPS))
    i1 = stop[0]
    dist = float(np.hypot(tr["x"][i1] - tr["x"][i0], tr["y"][i1] - tr["y"][i0]))
    return {
        "speed_at_red_mps": float(tr["speed"][i0]),
        "peak_speed_mps": float(tr["speed"].max()),
        "braking_distance_m": dist,
        "braking_time_s": float(tr["t"][i1] - tr["t"][i0]),
    }


def test_braking_test_exceeds_threshold_turns_red_and_stops(record_property):
    tr = ride("braking", make_policy("scripted", braking="ideal"))  # human model: test_human.py
    threshold = tr.course.indicators[0].threshold_mps
    assert tr["speed"].max() > threshold
    assert "indicator_red" in tr.kinds()
    assert tr.result.reason == "stopped"
    m = braking_metrics(tr)
    for key, value in m.items():
        record_property(key, round(value, 3))
    print("braking:", {k: round(v, 3) for k, v in m.items()})
    assert m["speed_at_red_mps"] == pytest.approx(threshold, abs=0.05)
    # Stopped inside the lane (no tape), within a plausible distance and time.
    assert 0.5 < m["braking_distance_m"] < 2.5
    assert 0.5 < m["braking_time_s"] < 3.0
    # Braking is as hard as the body allows: the lean target is the back end of the ROM.
    i_red = np.argmax(tr["red"] > 0)
    lo, _ = tr.profile.sagittal_range_rad
    braking = tr["target_f"][i_red + 1 : -1]
    noise = tr.profile.noise.lean_rad
    assert braking.min() == pytest.approx(lo)
    assert np.all(braking < lo + 4.0 * noise)


def planned(name: str) -> ScriptedPolicy:
    """A scripted policy reset for course ``name`` with the nominal rider (plan, zones built)."""
    policy = ScriptedPolicy()
    policy.reset(Perception(course=shipped_course(name)), nominal_profile(), random.Random(0))
    return policy


def test_speed_plan_slows_for_corners_width_and_the_goal():
    policy = planned("turn-left-0.9")
    plan = np.array(policy.plan)
    route = policy.route
    arc = np.abs(route.curvature) > 0
    assert plan.max() == pytest.approx(nominal_profile().cruise_speed_mps)
    assert plan[arc].max() < 0.5 * plan.max()  # slower in the corner
    assert plan[-1] == 0.0  # stops at the goal
    # The plan never asks for a harder deceleration than it allows.
    dv2 = np.diff(plan**2) / np.diff(route.s)
    assert dv2.min() >= -2 * policy.gains.a_plan_mps2 - 1e-9
    # Narrower hallway, slower plan.
    assert max(planned("turn-left-0.6").plan) < 0.5 * plan.max()


def test_crossing_zone_of_the_sweeping_obstacle():
    policy = planned("projected-sweep")
    (zone,) = policy.zones
    course = policy.course
    ob = course.projected_obstacles[0]
    reach = course.footprint_m + ob.radius + policy.gains.gap_margin_m
    y0 = course.route[0][1]
    assert zone.s_in == pytest.approx(ob.path[0][1] - reach - y0, abs=0.03)
    assert zone.s_out == pytest.approx(ob.path[0][1] + reach - y0, abs=0.03)
    # The disc crosses the route (x = 2) at t = 1.2 / 1.7 s on its way out, and is then in the
    # zone for 2 reach / 1.7 s.
    t_pass = (2.0 - ob.path[0][0]) / ob.speed_mps
    assert zone.is_blocked(t_pass, t_pass)
    assert not zone.is_blocked(t_pass + 1.1 * reach / ob.speed_mps, t_pass + 1.0)
    assert zone.is_blocked(t_pass + ob.period_s - 0.01, t_pass + ob.period_s + 0.01)


@pytest.mark.parametrize("name", ["turn-left-0.6", "turn-right-0.9", "indoor", "slalom"])
def test_route_fillets_round_corners_without_losing_clearance(name):
    course = shipped_course(name)
    route = RiderRoute(course)
    assert all(r > 0.1 for r in route.radii), route.radii  # every corner rounded
    assert route.length < course.route_length_m
    # No closer to walls or tape than the sharp route on its straights.
    assert route.clearance.min() > 0.0
    heading_steps = np.abs(np.diff(route.heading))
    assert heading_steps.max() < math.radians(10.0)  # no kinks left


def test_fillet_in_the_extreme_narrow_hallway_keeps_its_7_cm():
    route = RiderRoute(shipped_course("turn-left-0.6"))
    assert route.clearance.min() == pytest.approx(0.07, abs=0.003)


def test_braking_test_rider_stops_in_the_lane_when_the_light_never_turns_red():
    # The baseline law resists speed: the nominal rider cannot reach 1.4 m/s in the lane
    # (SPEC §5.1). It brakes anyway before the lane ends instead of riding off it.
    policy = ScriptedPolicy(braking="ideal")
    tr = ride("braking", policy, scheme="baseline")
    assert "indicator_red" not in tr.kinds()
    assert tr.result.reason == "timeout"  # the run's own verdict: the test was not done
    assert policy.phase == "stopped"
    assert not any(e.kind in ("tape_enter", "wall_contact") for e in tr.result.events)
    assert tr["speed"][-1] < 0.05
