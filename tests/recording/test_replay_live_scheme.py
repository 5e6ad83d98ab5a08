"""Live scheme switches (practice mode's C) are recorded with their step and replayed exactly."""

import dataclasses
import json

import numpy as np
import pygame
import pytest

from pure_courses.body import nominal_profile
from pure_courses.control.switch import switch_scheme
from pure_courses.course import load_course
from pure_courses.errors import ConfigError
from pure_courses.loop.sim import Simulation
from pure_courses.paths import courses_dir
from pure_courses.policies import make_policy
from pure_courses.recording.record import (
    Recorder,
    load_recording,
    replay_score_keeper,
    simulation_from_recording,
)
from pure_courses.view.card import card_lines
from pure_courses.view.practice import PracticeSession


class Positions:
    def __init__(self):
        self.xy = []

    def on_start(self, sim):
        self.xy = []

    def on_frame(self, f):
        self.xy.append((f.x, f.y, f.plane_f[1], f.plane_l[1]))


def _key(key, mod=0):
    return pygame.event.Event(pygame.KEYDOWN, key=key, mod=mod, unicode="", scancode=0)


def _practice(tmp_path, script, scheme="hacs1", events=(), seconds=5.0):
    """A headless practice ride recorded to tmp_path/ride.json; ``events`` are (t, event)."""
    pygame.display.init()
    pygame.event.clear()
    course = load_course(courses_dir() / "hallway-forward.yaml")
    sim = Simulation(course, nominal_profile(), make_policy("keyboard", key_script=script), scheme)
    pos = Positions()
    sim.add_observer(pos)
    rec = Recorder(tmp_path / "ride.json")
    sim.add_observer(rec)
    session = PracticeSession(sim, headless=True, max_seconds=seconds, recorder=rec)
    session.open()
    pending = sorted(events, key=lambda e: e[0])
    seen = []
    while session.running and not session.finished:
        while pending and sim.t >= pending[0][0]:
            pygame.event.post(pending.pop(0)[1])
        session.tick()
        seen.append(sim.loop.scheme_name)
    return sim, session, pos, seen


def _replay(recording):
    replay = simulation_from_recording(recording)
    pos = Positions()
    replay.add_observer(pos)
    keeper = replay_score_keeper(replay, recording)
    replay.run(max_time=recording.stop_time_s)
    return replay, keeper.card, pos


SCRIPT = [
    {"t": 0.3, "down": "w"},
    {"t": 1.2, "down": "c"},  # hacs1 -> hacs2, from the key script
    {"t": 1.3, "up": "c"},
    {"t": 2.6, "up": "w"},
    {"t": 2.7, "down": "a"},
]


def test_a_headless_practice_switching_scheme_and_nu_replays_frame_for_frame(tmp_path):
    events = [
        (1.6, _key(pygame.K_EQUALS)),  # nu_i of hacs2 up
        (2.0, _key(pygame.K_c)),  # hacs2 -> hacs3 with the key
        (2.4, _key(pygame.K_TAB)),  # nu_p -> nu_i
        (2.5, _key(pygame.K_MINUS)),
        (3.2, _key(pygame.K_c, pygame.KMOD_SHIFT)),  # back to hacs2
        (3.6, _key(pygame.K_c)),  # there and back between the same two steps
        (3.6, _key(pygame.K_c, pygame.KMOD_SHIFT)),
        (4.0, _key(pygame.K_c)),  # to hacs3, and at once + on its nu_p
        (4.0, _key(pygame.K_EQUALS)),
    ]
    sim, session, pos, seen = _practice(tmp_path, SCRIPT, events=events)
    assert {"hacs1", "hacs2", "hacs3"} <= set(seen)
    card = session.card
    assert card.reason == "max-time" and card.status == "timeout"
    assert card.run["scheme"] == "hacs3" == sim.loop.scheme_name
    names = ["hacs2", "hacs3", "hacs2", "hacs2", "hacs3"]
    assert [c["scheme"] for c in card.run["scheme_changes"]] == names
    assert card.run["scheme_changes"][0]["t"] == pytest.approx(1.2, abs=0.02)
    assert [c["from"] for c in card.run["scheme_changes"]] == ["hacs1", *names[:-1]]
    last = card.run["scheme_changes"][-1]["t"]
    assert card_lines(card)[-1].startswith("… → HACS2 at 3.2")
    assert f"→ HACS3 at {last:.2f} s  nu_p 0.65" in card_lines(card)[-1]

    recording = load_recording(tmp_path / "ride.json")
    assert [name for _, name, _ in recording.scheme_changes] == names
    assert recording.scheme == "hacs1"
    switch_steps = [n for n, _, _ in recording.scheme_changes]
    # Switched while rolling: the integrating schemes started from a (bumpless) integral.
    assert recording.scheme_changes[0][2][0] > 0.0
    # Every switch also records the sensitivities the new scheme took, at the same step.
    sens_at = dict(recording.sensitivity_changes)
    assert all(n in sens_at for n in switch_steps)
    assert set(sens_at[switch_steps[1]]) == {"nu_p", "nu_i", "nu_z"}
    assert len(recording.sensitivity_changes) == 2 + len(switch_steps)  # +, − and the switches
    assert sens_at[switch_steps[-1]]["nu_p"] == pytest.approx(0.65)  # the + after the last C

    _, got, again = _replay(recording)
    np.testing.assert_array_equal(np.array(again.xy), np.array(pos.xy))
    for name in ("status", "reason", "score", "terms", "metrics", "time_s"):
        assert getattr(got, name) == getattr(card, name), name
    assert got.infractions == card.infractions
    for key in ("scheme", "sensitivities", "scheme_changes"):
        assert got.run[key] == card.run[key], key
    assert card_lines(got)[-1] == card_lines(card)[-1]

    # Without its scheme switches the replay rides differently: the check above can fail.
    plain = dataclasses.replace(recording, scheme_changes=(), sensitivity_changes=())
    _, other_card, other = _replay(plain)
    assert np.abs(np.array(other.xy) - np.array(pos.xy)).max() > 1e-3
    assert other_card.score != card.score


def test_an_old_recording_without_scheme_changes_still_replays(tmp_path):
    script = [{"t": 0.3, "down": "w"}, {"t": 2.0, "up": "w"}]
    events = [(1.0, _key(pygame.K_EQUALS))]
    _, session, pos, _ = _practice(tmp_path, script, scheme="hacs3", events=events, seconds=3.0)
    path = tmp_path / "ride.json"
    data = json.loads(path.read_text())
    assert data["scheme_changes"] == []
    del data["scheme_changes"]  # as recordings written before the field
    old = tmp_path / "old.json"
    old.write_text(json.dumps(data))
    recording = load_recording(old)
    assert recording.scheme_changes == ()
    _, got, again = _replay(recording)
    np.testing.assert_array_equal(np.array(again.xy), np.array(pos.xy))
    assert got.score == session.card.score
    assert "scheme_changes" not in got.run


@pytest.mark.parametrize(
    ("changes", "key", "message"),
    [
        (
            [[10, "hacs9", [0, 0]]],
            "scheme_changes[0][1]",
            "unknown scheme 'hacs9'; valid: baseline",
        ),
        ([[-1, "hacs1", [0, 0]]], "scheme_changes[0][0]", "between 0 and"),
        ([["10", "hacs1", [0, 0]]], "scheme_changes[0][0]", "expected a whole number"),
        ([[10, "hacs2"]], "scheme_changes[0][2]", "[step, scheme, [integral, integral]]"),
        ([[10, 5, [0, 0]]], "scheme_changes[0][1]", "expected a string, got number 5"),
        (
            [[10, "hacs2", [0.5, "x"]]],
            "scheme_changes[0][2][1]",
            "expected a number (s, between -1e+12 and 1e+12), got string 'x'",
        ),
        (
            [[10, "hacs1", [0, 0]], [10, "hacs2", [0, 0]]],
            "scheme_changes[1][0]",
            "steps must increase",
        ),
        ("hacs1", "scheme_changes", "expected a list of [step, scheme, [integral, integral]]"),
    ],
)
def test_bad_scheme_changes_are_one_line_errors(tmp_path, changes, key, message):
    _practice(tmp_path, [{"t": 0.3, "down": "w"}], scheme="hacs3", seconds=0.5)
    data = json.loads((tmp_path / "ride.json").read_text())
    data["scheme_changes"] = changes
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(data))
    with pytest.raises(ConfigError) as info:
        load_recording(bad)
    err = info.value
    assert err.file == str(bad)
    assert err.key.replace(".[", "[") == key
    assert message in err.message
    assert "\n" not in str(err)


def _rolling(scheme="hacs1", steps=400):
    """The nominal rider on a forward lean for 2 s: the device rolls under ``scheme``."""
    course = load_course(courses_dir() / "hallway-forward.yaml")
    script = [{"t": 0.1, "down": "w"}]
    sim = Simulation(course, nominal_profile(), make_policy("keyboard", key_script=script), scheme)
    for _ in range(steps):
        sim.step()
    return sim


def test_a_switch_into_an_integrating_scheme_keeps_the_commanded_ball_rate():
    sim = _rolling("hacs1")
    loop = sim.loop
    before = loop.plane_f.phi_dot_c
    assert before > 2.0, "leaning forward under HACS1 commands a forward ball rate"
    pi_integral = loop.plane_f.integral
    switch_scheme(loop, "hacs2")
    assert loop.scheme_name == "hacs2"
    assert loop.plane_f.integral == pi_integral, "the balance loop's PI state is not the scheme's"
    sim.step()
    after = loop.plane_f.phi_dot_c
    # Bumpless: one period's integration of tau_tilde away from the old command.
    cap, nu_i, dt = loop.plane_f.scheme.phi_dot_max, loop.plane_f.scheme.nu_i, sim.config.dt
    assert abs(after - before) <= cap * nu_i * dt * 1.0001
    # A fresh integral would have dropped the command to (almost) zero: a hard brake.
    fresh = _rolling("hacs1")
    switch_scheme(fresh.loop, "hacs2")
    fresh.loop.plane_f.scheme.integral = 0.0
    fresh.step()
    assert abs(fresh.loop.plane_f.phi_dot_c) < 0.1 * before


def test_a_switch_keeps_shared_sensitivities_and_refuses_unknown_schemes():
    sim = _rolling("hacs3", steps=10)
    loop = sim.loop
    loop.set_sensitivities(nu_p=0.9, nu_z=0.4)
    switch_scheme(loop, "hacs1")
    assert loop.sensitivities() == {"nu_p": 0.9, "nu_z": 0.4}
    assert loop.plane_l.scheme is not loop.plane_f.scheme, "each plane keeps its own state"
    switch_scheme(loop, "hacs2", {"nu_i": 0.35})
    assert loop.sensitivities()["nu_i"] == 0.35
    switch_scheme(loop, "hics1")
    assert loop.sensitivities()["nu"] == nominal_profile().sensitivities.nu
    switch_scheme(loop, "baseline")
    assert loop.plane_f.scheme.integral == 0.0 and loop.sensitivities() == {"nu_z": 0.4}
    with pytest.raises(ValueError, match="unknown scheme 'nope'; valid: baseline, hics1"):
        switch_scheme(loop, "nope")
    assert loop.scheme_name == "baseline"
