"""Live sensitivity changes (practice mode's +/-) are recorded and replayed at the same step."""

import dataclasses

import numpy as np

from pure_courses.body import nominal_profile
from pure_courses.course import load_course
from pure_courses.loop.sim import Simulation
from pure_courses.paths import courses_dir
from pure_courses.policies import make_policy
from pure_courses.recording.record import Recorder, load_recording, simulation_from_recording


class Positions:
    def __init__(self):
        self.xy = []

    def on_frame(self, f):
        self.xy.append((f.x, f.y, f.plane_f[1]))


def test_live_changes_replay_bitwise(tmp_path):
    course = load_course(courses_dir() / "hallway-forward.yaml")
    sim = Simulation(course, nominal_profile(), make_policy("scripted"), "hacs3")
    rec, pos = Recorder(tmp_path / "run.json"), Positions()
    rec.attach(sim)
    sim.add_observer(pos)
    for k in range(1200):  # 6 s, with two changes made between steps, as a front end does
        if k == 301:
            sim.loop.set_sensitivities(nu_p=0.9)
        if k == 777:
            sim.loop.set_sensitivities(nu_i=0.0, nu_z=0.5)
        sim.step()
    sim.request_stop()
    sim.step()
    rec.on_end(sim, sim.result)
    recording = load_recording(tmp_path / "run.json")
    assert [n for n, _ in recording.sensitivity_changes] == [301, 777]
    assert recording.sensitivity_changes[0][1]["nu_p"] == 0.9

    replay = simulation_from_recording(recording)
    again = Positions()
    replay.add_observer(again)
    replay.run(max_time=recording.stop_time_s)
    np.testing.assert_array_equal(np.array(again.xy), np.array(pos.xy))

    # Without the changes the replay differs: the check above is not vacuous.
    plain = simulation_from_recording(dataclasses.replace(recording, sensitivity_changes=()))
    other = Positions()
    plain.add_observer(other)
    plain.run(max_time=recording.stop_time_s)
    assert np.abs(np.array(other.xy) - np.array(pos.xy)).max() > 1e-6


def test_a_headless_practice_with_live_nu_changes_replays_bit_for_bit(tmp_path):
    """+/- pressed during a headless practice ride: the replay has the same frames and card."""
    import pygame

    from pure_courses.recording.record import replay_score_keeper
    from pure_courses.view.practice import PracticeSession

    pygame.display.init()
    pygame.event.clear()
    course = load_course(courses_dir() / "hallway-forward.yaml")
    script = [{"t": 0.3, "down": "w"}, {"t": 2.5, "up": "w"}, {"t": 2.6, "down": "a"}]
    sim = Simulation(course, nominal_profile(), make_policy("keyboard", key_script=script), "hics1")
    pos = Positions()
    sim.add_observer(pos)
    rec = Recorder(tmp_path / "ride.json")
    sim.add_observer(rec)
    session = PracticeSession(sim, headless=True, max_seconds=4.0, recorder=rec)
    session.open()
    plus = pygame.event.Event(pygame.KEYDOWN, key=pygame.K_EQUALS, mod=0)
    minus = pygame.event.Event(pygame.KEYDOWN, key=pygame.K_MINUS, mod=0)
    nu0 = sim.loop.sensitivities()["nu"]
    while session.running and not session.finished:
        if 1.0 <= sim.t < 1.02 or 1.5 <= sim.t < 1.52:
            pygame.event.post(plus)
        if 3.0 <= sim.t < 3.02:
            pygame.event.post(minus)
        session.tick()
    card = session.card
    assert card.reason == "max-time" and card.status == "timeout"
    assert card.run["sensitivities"]["nu"] != nu0

    recording = load_recording(tmp_path / "ride.json")
    assert len(recording.sensitivity_changes) >= 3
    replay = simulation_from_recording(recording)
    again = Positions()
    replay.add_observer(again)
    keeper = replay_score_keeper(replay, recording)
    replay.run(max_time=recording.stop_time_s)
    np.testing.assert_array_equal(np.array(again.xy), np.array(pos.xy))
    got = keeper.card
    for name in ("status", "reason", "score", "terms", "metrics", "time_s"):
        assert getattr(got, name) == getattr(card, name), name
    assert got.infractions == card.infractions
    assert got.run["sensitivities"] == card.run["sensitivities"]
