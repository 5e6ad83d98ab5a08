"""The renderer: the device where the simulation says, the indicator colour, the camera."""

from __future__ import annotations

import math

import pygame
import pytest

from pure_courses.body import load_profile
from pure_courses.course import load_course
from pure_courses.errors import PureCoursesError
from pure_courses.loop.sim import Simulation
from pure_courses.paths import courses_dir
from pure_courses.policies.timeline import TimelinePolicy
from pure_courses.view.camera import Camera
from pure_courses.view.render import DEVICE, HudState, Renderer
from pure_courses.view.snapshot import SnapshotObserver, parse_snapshot_spec, snapshot_observer


def timeline_sim(course, points, scheme="hacs3", **sens):
    return Simulation(
        load_course(courses_dir() / f"{course}.yaml"),
        load_profile("nominal"),
        TimelinePolicy(points),
        scheme,
        sens,
    )


def lean(deg_f, deg_l=0.0, start=0.6, ramp=0.8):
    f, l_ = math.radians(deg_f), math.radians(deg_l)
    return [(0.0, 0.0, 0.0, 0.0), (start, 0.0, 0.0, 0.0), (start + ramp, f, l_, 0.0)]


def pixel(path, uv):
    return tuple(pygame.image.load(path).get_at(uv))[:3]


@pytest.mark.parametrize("course", ["projected-sweep", "slalom"])
def test_the_device_is_drawn_where_the_simulation_puts_it(course, tmp_path):
    sim = timeline_sim(course, lean(6.0, 2.0))
    renderer = Renderer.for_simulation(sim)
    sim.add_observer(renderer)
    sim.run(max_time=4.0)
    frame = renderer.last_frame
    start = sim.course.start
    assert math.dist((frame.x, frame.y), (start.x, start.y)) > 3 * sim.course.footprint_m
    path = renderer.snapshot(tmp_path / "shot.png", hud=HudState.from_sim(sim))
    uv = renderer.camera.to_screen(frame.x, frame.y)
    assert renderer.map_rect.collidepoint(uv), "the camera keeps the device in view"
    assert pixel(path, uv) == DEVICE
    # ... and nowhere else: not at the start, nor mirrored about the start.
    assert pixel(path, renderer.camera.to_screen(start.x, start.y)) != DEVICE
    mirror = (2 * start.x - frame.x, 2 * start.y - frame.y)
    assert pixel(path, renderer.camera.to_screen(*mirror)) != DEVICE
    # One footprint radius plus a few pixels off the centre is floor, not device.
    r_px = renderer.camera.px(sim.course.footprint_m)
    assert pixel(path, (uv[0] + r_px + 4, uv[1])) != DEVICE


def test_the_indicator_turns_red_after_the_threshold(tmp_path):
    sim = timeline_sim("braking", lean(14.0), scheme="hacs1", nu_p=0.8)
    renderer = Renderer.for_simulation(sim)
    sim.add_observer(renderer)
    indicator = sim.course.indicators[0]
    shots = {}
    while sim.result is None and sim.t < 10.0:
        sim.step()
        frame = renderer.last_frame
        if frame.speed > 0.5 * indicator.threshold_mps and "green" not in shots:
            assert not frame.indicator_red[0]
            shots["green"] = (renderer.snapshot(tmp_path / "green.png"), frame.speed)
        if frame.indicator_red[0]:
            shots["red"] = (renderer.snapshot(tmp_path / "red.png"), frame.speed)
            break
    assert set(shots) == {"green", "red"}
    assert shots["red"][1] > indicator.threshold_mps
    uv = renderer.camera.to_screen(*indicator.center)
    r, g, _ = pixel(shots["red"][0], uv)
    assert r > g + 80, "red light on the floor"
    r, g, _ = pixel(shots["green"][0], uv)
    assert g > r + 80, "green light below the threshold"


def test_camera_fits_small_arenas_and_follows_in_large_ones():
    cam = Camera((0.0, 0.0), (6.0, 6.0), (0, 0, 880, 720))
    assert not cam.follows and cam.scale == pytest.approx(720 / 6.5)
    before = cam.to_screen(1.0, 1.0)
    cam.follow(5.0, 5.0)
    assert cam.to_screen(1.0, 1.0) == before
    u, v = cam.to_screen(*cam.to_world(123, 456))
    assert (u, v) == (123, 456)
    # y is up on the map.
    assert cam.to_screen(3.0, 4.0)[1] < cam.to_screen(3.0, 3.0)[1]
    tall = Camera((0.0, 0.0), (4.0, 40.0), (0, 0, 880, 720))
    assert tall.follows and tall.scale == pytest.approx(tall.min_px_per_m)
    tall.follow(2.0, 20.0)
    assert tall.to_screen(2.0, 20.0) == (440, 360)
    tall.follow(2.0, 0.0)  # clamped: the arena's bottom edge sits near the viewport's bottom
    assert tall.to_screen(2.0, 0.0)[1] == pytest.approx(720 - tall.margin_m * tall.scale, abs=1)


def test_snapshot_observer_saves_the_requested_moments(tmp_path):
    sim = timeline_sim("hallway-forward", lean(5.0))
    specs = [f"t=1.0:{tmp_path / 'one.png'}", f"t=end:{tmp_path / 'end.png'}"]
    from pure_courses.scoring import ScoreKeeper

    keeper = ScoreKeeper.for_simulation(sim)  # the run owns the card; the observer shows it
    sim.add_observer(keeper)
    obs = SnapshotObserver(specs, card=lambda: keeper.card)
    sim.add_observer(obs)
    sim.run(max_time=2.0)
    assert [p.name for p in obs.saved] == ["one.png", "end.png"]
    assert keeper.card is not None
    assert pygame.image.load(tmp_path / "one.png").get_size() == (1280, 720)
    width, height = pygame.image.load(tmp_path / "end.png").get_size()
    assert width > 1280 and height == 720  # the card beside the map
    sim2 = timeline_sim("hallway-forward", lean(5.0))
    sim2.add_observer(snapshot_observer(sim2, [f"t=0.5:{tmp_path / 'half.png'}"]))
    sim2.run(max_time=1.0)
    assert (tmp_path / "half.png").is_file()
    sim3 = timeline_sim("hallway-forward", lean(5.0))  # no card given: the end is the map alone
    sim3.add_observer(SnapshotObserver([f"t=end:{tmp_path / 'map.png'}"]))
    sim3.run(max_time=1.0)
    assert pygame.image.load(tmp_path / "map.png").get_size() == (1280, 720)


@pytest.mark.parametrize(
    "text", ["2.5:out.png", "t=abc:out.png", "t=-1:out.png", "t=1:out.jpg", "t=nan:x.png"]
)
def test_bad_snapshot_specs_are_one_line_errors(text):
    with pytest.raises(PureCoursesError, match="--snapshot") as err:
        parse_snapshot_spec(text)
    assert "\n" not in str(err.value)
