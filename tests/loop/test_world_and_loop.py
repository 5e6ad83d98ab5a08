"""The pymunk world (SPEC §8) and the simulation loop (§9)."""

import math

import numpy as np
import pytest

from pure_courses.body import load_profile
from pure_courses.control import SensorConfig, SensorNoise
from pure_courses.course import load_course, parse_course
from pure_courses.loop.sim import SimConfig, Simulation
from pure_courses.paths import courses_dir
from pure_courses.policies.timeline import TimelinePolicy
from pure_courses.world import World

NOMINAL = load_profile("nominal")


class Frames:
    """Observer that keeps every frame."""

    def __init__(self):
        self.frames = []

    def on_frame(self, frame):
        self.frames.append(frame)


def ride(course, points, scheme="hacs1", seed=0, max_time=None, config=None, **sens):
    sim = Simulation(
        course,
        NOMINAL,
        TimelinePolicy(points),
        scheme,
        sensitivities=sens or {"nu_p": 0.6},
        seed=seed,
        config=config,
    )
    obs = Frames()
    sim.add_observer(obs)
    result = sim.run(max_time=max_time)
    return sim, result, obs.frames


def lean_forward(deg_, start=0.6, ramp=0.6):
    a = math.radians(deg_)
    return [(0.0, 0.0, 0.0, 0.0), (start, 0.0, 0.0, 0.0), (start + ramp, a, 0.0, 0.0)]


def box_course(**extra):
    base = {
        "name": "box",
        "arena": {"min": [0, 0], "max": [10, 4]},
        "start": {"x": 1.0, "y": 2.0, "heading_deg": 0},
        "time_limit_s": 30,
        "walls": [[[0, 0], [10, 0], [10, 4], [0, 4], [0, 0]]],
        "route": [[1.0, 2.0], [4.0, 2.0]],
        "goal": {"center": [1.0, 3.4], "radius": 0.3},
    }
    base.update(extra)
    return parse_course(base)


@pytest.mark.parametrize("path", sorted(courses_dir().glob("*.yaml")), ids=lambda p: p.stem)
def test_every_shipped_course_builds_a_world(path):
    course = load_course(path)
    world = World(course, 0.23, 93.6, 0.005)
    assert world.position == pytest.approx((course.start.x, course.start.y))
    assert world.clearance() > 0.0  # the start does not touch a wall or tape
    n_static = len(course.solid_segments()) + len(course.tape_segments())
    assert len(world.space.shapes) >= n_static + 1


def test_the_device_moves_at_the_commanded_velocity_in_the_open():
    course = box_course(walls=[[[0, 0], [10, 0], [10, 4], [0, 4], [0, 0]]])
    world = World(course, 0.23, 30.0, 0.005)
    x0, y0 = world.pos
    world.step(0.7, -0.3)  # moves with last step's velocity (0), then takes the command
    assert world.pos == pytest.approx((x0, y0), abs=1e-12)
    world.step(0.7, -0.3)
    world.step(0.4, 0.2)
    vx, vy = world.body.velocity
    assert (vx, vy) == pytest.approx((0.4, 0.2), abs=1e-12)
    assert world.pos == pytest.approx((x0 + 2 * 0.7 * 0.005, y0 - 2 * 0.3 * 0.005), abs=1e-12)


@pytest.mark.slow
def test_wall_stops_the_ball_without_drift_and_the_device_stays_upright():
    course = box_course(walls=[[[0, 0], [10, 0], [10, 4], [0, 4], [0, 0]], [[5, 0.5], [5, 3.5]]])
    sim, result, frames = ride(course, lean_forward(8.0), max_time=12.0)
    x = np.array([f.x for f in frames])
    speed_f = np.array([f.plane_f[3] for f in frames]) * sim.loop.r
    contact = np.array([f.in_contact for f in frames])
    t = np.array([f.t for f in frames])
    assert contact.any()
    i_hit = np.argmax(contact)
    assert 0.8 < speed_f[i_hit - 1] < 1.4  # it arrived at about 1 m/s
    # Penetration: the footprint never goes more than 1 cm into the wall at x = 5.
    assert (x + 0.23 - 5.0).max() < 0.01
    # In the dynamics the ball stops too: its speed along the wall normal goes to ~0 ...
    assert np.abs(speed_f[t > t[i_hit] + 2.0]).max() < 0.05
    # ... and it does not drift from the pymunk body (ball travel = body travel).
    travel_ball = (frames[-1].plane_f[0] - frames[0].plane_f[0]) * sim.loop.r
    travel_body = frames[-1].x - frames[0].x
    assert abs(travel_ball - travel_body) < 0.03
    assert max(abs(f.plane_f[1]) for f in frames) < math.radians(10.0)
    assert result.reason == "request"  # no fall
    kinds = [e.kind for e in result.events]
    assert kinds.count("wall_contact") >= 1
    first = next(e for e in result.events if e.kind == "wall_contact")
    assert first.value == pytest.approx(speed_f[i_hit - 1], abs=0.1)  # impact speed


def test_projected_obstacle_moves_at_its_speed_and_never_pushes():
    ob = {
        "shape": {"circle": 0.3},
        "path": [[3.0, 0.6], [3.0, 3.4]],
        "speed_mps": 1.7,
        "motion": "back_and_forth",
        "phase": 0.0,
    }
    course = box_course(start={"x": 3.0, "y": 2.0, "heading_deg": 0}, projected_obstacles=[ob])
    course = parse_course({**course.to_dict(), "route": [[3.0, 2.0], [4.0, 2.0]]})
    _sim, result, frames = ride(course, [(0.0, 0.0, 0.0, 0.0)], max_time=8.0)
    ys = np.array([f.projected[0][1] for f in frames])
    t = np.array([f.t for f in frames])
    v = np.abs(np.diff(ys)) / np.diff(t)
    turning = np.zeros_like(v, dtype=bool)
    ends = np.isclose(ys[1:], 0.6, atol=0.01) | np.isclose(ys[1:], 3.4, atol=0.01)
    turning |= ends | np.isclose(ys[:-1], 0.6, atol=0.01) | np.isclose(ys[:-1], 3.4, atol=0.01)
    assert np.allclose(v[~turning], 1.7, rtol=1e-6)
    period = course.projected_obstacles[0].period_s
    assert period == pytest.approx(2 * 2.8 / 1.7)
    model = course.projected_obstacles[0]
    for t0 in (0.3, 1.0, 2.2):
        assert model.position(t0 + period) == pytest.approx(model.position(t0), abs=1e-9)
    # The kinematic body follows the declared path exactly at every frame.
    np.testing.assert_allclose(ys, [model.position(tk)[1] for tk in t], atol=1e-12)
    # The device sits at rest in the sweep: the light passes through it, never pushing it.
    xs = np.array([f.x for f in frames])
    assert np.abs(xs - 3.0).max() < 0.01
    hits = [e for e in result.events if e.kind == "projected_hit"]
    exits = [e for e in result.events if e.kind == "projected_exit"]
    # One hit per pass over the device: it passes the middle twice per period.
    expected = sum(1 for k in range(1, len(ys)) if abs(ys[k] - 2.0) < 0.53 <= abs(ys[k - 1] - 2.0))
    assert len(hits) == expected >= 3
    assert len(exits) in (len(hits), len(hits) - 1)


def test_one_tape_event_per_crossing_and_indicator_turns_red_on_threshold():
    course = box_course(
        tape=[[[3.0, 0.5], [3.0, 3.5]], [[6.0, 0.5], [6.0, 3.5]]],
        indicators=[{"center": [8.5, 3.3], "diameter": 0.6, "threshold_mps": 0.8}],
        route=[[1.0, 2.0], [8.0, 2.0]],
    )
    _sim, result, frames = ride(course, lean_forward(10.0), max_time=12.0)
    crossings = [e for e in result.events if e.kind == "tape_enter"]
    assert [e.index for e in crossings] == [0, 1]
    assert [round(e.x, 1) for e in crossings] == [
        pytest.approx(3 - 0.23, abs=0.05),
        pytest.approx(6 - 0.23, abs=0.05),
    ]
    red = [i for i, f in enumerate(frames) if f.indicator_red[0]]
    assert red, "the light never turned red"
    k = red[0]
    assert frames[k].speed > 0.8 >= frames[k - 1].speed
    assert all(f.indicator_red[0] for f in frames[k:])  # latched
    assert sum(e.kind == "indicator_red" for e in result.events) == 1


def test_same_seed_identical_frames_different_seed_differs_with_noise():
    course = load_course(courses_dir() / "hallway-forward.yaml")
    cfg = SimConfig(sensors=SensorConfig(noise=SensorNoise.typical()))

    def positions(seed):
        _, _, frames = ride(course, lean_forward(8.0), seed=seed, max_time=4.0, config=cfg)
        return np.array([(f.x, f.y, f.plane_f[1]) for f in frames])

    a, b, c = positions(3), positions(3), positions(4)
    np.testing.assert_array_equal(a, b)
    assert np.abs(a - c).max() > 1e-6


def test_prescribed_lean_timeline_reaches_the_hallway_goal():
    course = load_course(courses_dir() / "hallway-forward.yaml")
    _sim, result, frames = ride(course, lean_forward(8.0), scheme="hacs3", nu_p=0.6, nu_i=0.1)
    assert result.reason == "goal"
    assert result.t < course.time_limit_s
    assert sorted(result.gates_passed) == [0, 1]
    gx, gy = course.goal.center
    assert math.hypot(frames[-1].x - gx, frames[-1].y - gy) <= course.goal.radius
    assert not [e for e in result.events if e.kind == "tape_enter"]


def test_end_conditions_fall_and_timeout():
    course = box_course(time_limit_s=3.0)
    _, result, _ = ride(course, [(0.0, 0.0, 0.0, 0.0)])
    assert result.reason == "timeout" and result.t == pytest.approx(3.0)
    # A rider leaning hard with the balance loop starved of torque falls over.
    sim = Simulation(course, NOMINAL, TimelinePolicy([(0.0, 0.0, 0.0, 0.0)]), "baseline")
    sim.loop.reset(1.0, 2.0, 0.0, tilt_f=math.radians(24.0))
    sim.loop.x_f = (0.0, math.radians(24.0), 0.0, 0.0, 3.0, 0.0)
    result = sim.run()
    assert result.reason == "fall"
