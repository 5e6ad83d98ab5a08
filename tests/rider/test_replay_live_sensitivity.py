"""Live sensitivity changes (practice mode's +/-) are recorded and replayed at the same step."""

import dataclasses

import numpy as np

from pure_courses.course import load_course
from pure_courses.paths import courses_dir
from pure_courses.rider import make_policy, nominal_profile
from pure_courses.rider.record import Recorder, load_recording, simulation_from_recording
from pure_courses.sim import Simulation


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
