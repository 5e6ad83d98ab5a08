"""Recording and replay (SPEC §6.3): one file reproduces a run bit for bit."""

from __future__ import annotations

import gzip
import json
import math

import pytest

import pure_courses
from pure_courses.body import load_profile, parse_profile
from pure_courses.control import SensorConfig, SensorNoise
from pure_courses.course import load_course
from pure_courses.errors import ConfigError
from pure_courses.loop.sim import SimConfig, Simulation
from pure_courses.paths import courses_dir
from pure_courses.policies import make_policy
from pure_courses.policies.keyboard import KeyboardPolicy
from pure_courses.recording.record import (
    Recorder,
    load_recording,
    save_recording,
    simulation_from_recording,
)
from pure_courses.recording.replay import ReplayPolicy


class Frames:
    def __init__(self):
        self.frames = []

    def on_frame(self, frame):
        self.frames.append(frame)


def state(frame):
    """Everything that moves, as exact floats."""
    return (frame.step, frame.t, frame.x, frame.y, frame.psi, frame.plane_f, frame.plane_l,
            frame.twist, frame.target, frame.tau, frame.tau_p, frame.motors)  # fmt: skip


def record(sim, path):
    frames = Frames()
    sim.add_observer(Recorder(path))
    sim.add_observer(frames)
    result = sim.run()
    return result, frames.frames


def replay(path):
    rec = load_recording(path)
    sim = simulation_from_recording(rec)
    frames = Frames()
    sim.add_observer(frames)
    return sim, sim.run(max_time=rec.stop_time_s), frames.frames


@pytest.fixture(scope="module")
def slalom(tmp_path_factory):
    """The scripted ab-novice on the slalom (walls, lean noise), recorded to a .json.gz."""
    path = tmp_path_factory.mktemp("rec") / "slalom.json.gz"
    course = load_course(courses_dir() / "slalom.yaml")
    sim = Simulation(course, load_profile("ab-novice"), make_policy("scripted"), seed=7)
    result, frames = record(sim, path)
    return path, course, result, frames


def test_replay_reproduces_the_frames_exactly(slalom):
    path, _, result, frames = slalom
    assert result.completed
    _, result2, frames2 = replay(path)
    assert len(frames2) == len(frames)
    assert [(f.x, f.y) for f in frames2] == [(f.x, f.y) for f in frames]  # bitwise
    assert [state(f) for f in frames2] == [state(f) for f in frames]
    assert [e.kind for e in result2.events] == [e.kind for e in result.events]
    assert (result2.reason, result2.t, result2.x, result2.y) == (
        result.reason,
        result.t,
        result.x,
        result.y,
    )


def test_recording_carries_everything_to_reproduce_the_run(slalom):
    path, course, result, frames = slalom
    with gzip.open(path, "rt", encoding="utf-8") as fh:
        doc = json.load(fh)
    assert doc["format"] == "pure-courses-recording"
    assert doc["package_version"] == pure_courses.__version__
    assert doc["course"]["text"] == (courses_dir() / "slalom.yaml").read_text(encoding="utf-8")
    assert doc["profile"]["text"] == load_profile("ab-novice").source_text
    assert doc["scheme"] == "hacs3"
    assert doc["sensitivities"] == {"nu_p": 0.5, "nu_i": 0.05, "nu_z": 0.7}
    assert doc["seed"] == 7
    assert doc["policy"] == "scripted"
    assert doc["result"]["reason"] == result.reason
    rec = load_recording(path)
    # Every decision, at every rider tick, with exact floats.
    assert rec.steps == tuple(range(0, result.steps, 2))
    decided = {f.step - 1: f.target for f in frames if (f.step - 1) % 2 == 0}
    assert all(decided[s] == t for s, t in zip(rec.steps, rec.targets, strict=True))
    assert rec.course() == course
    assert rec.profile() == load_profile("ab-novice")
    assert rec.config() == SimConfig()


def test_replay_policy_is_registered_and_reads_a_file(slalom):
    path = slalom[0]
    policy = make_policy("replay", recording=path)
    assert isinstance(policy, ReplayPolicy)
    assert len(policy.steps) == len(load_recording(path).steps)


def test_non_default_config_scheme_and_objects_without_files_replay_too(tmp_path):
    # A course and a profile built in memory (no file text), sensor noise on, another scheme,
    # and a keyboard rider.
    course = load_course(courses_dir() / "sideways.yaml")
    profile = parse_profile(load_profile("mwcu-novice").to_dict())
    config = SimConfig(sensors=SensorConfig(noise=SensorNoise.typical()), substeps=2)
    keys = [{"t": 0.6, "down": "d"}, {"t": 3.0, "down": "q"}, {"t": 4.0, "up": "q"}]
    sim = Simulation(
        course, profile, KeyboardPolicy(keys), "hics1", {"nu": 0.4}, seed=3, config=config
    )
    path = tmp_path / "run.json"
    sim.add_observer(Recorder(path))
    obs = Frames()
    sim.add_observer(obs)
    sim.run(max_time=6.0)
    frames = obs.frames
    doc = json.loads(path.read_text(encoding="utf-8"))
    assert "data" in doc["profile"] and "text" not in doc["profile"]
    assert doc["sim_config"]["substeps"] == 2
    assert doc["scheme"] == "hics1" and doc["sensitivities"]["nu"] == 0.4
    sim2, _, frames2 = replay(path)
    assert sim2.config == config
    assert [state(f) for f in frames2] == [state(f) for f in frames]
    assert frames[-1].psi > course.start.heading_rad + 0.2  # the twist really spun it


def test_restart_starts_a_new_timeline(tmp_path):
    course = load_course(courses_dir() / "hallway-forward.yaml")
    sim = Simulation(course, load_profile("nominal"), make_policy("scripted"))
    rec = Recorder()
    sim.add_observer(rec)
    sim.run(max_time=2.0)
    sim.reset()
    sim.run(max_time=1.0)
    assert rec.recording.steps == tuple(range(0, 200, 2))
    save_recording(rec.recording, tmp_path / "r.json")
    assert load_recording(tmp_path / "r.json").steps == rec.recording.steps


def test_a_different_version_warns(slalom, tmp_path):
    rec = load_recording(slalom[0])
    doc = rec.to_dict() | {"package_version": "0.0.1"}
    path = tmp_path / "old.json"
    path.write_text(json.dumps(doc), encoding="utf-8")
    with pytest.warns(UserWarning, match="recorded with pure-courses 0.0.1"):
        simulation_from_recording(path)


def _valid_doc(slalom) -> dict:
    return load_recording(slalom[0]).to_dict()


@pytest.mark.parametrize(
    ("mutate", "key", "message"),
    [
        (lambda d: d.pop("seed"), "seed", "missing required key"),
        (lambda d: d.update(format="other"), "format", "not a pure-courses recording"),
        (lambda d: d.update(format_version=9), "format_version", "unsupported version 9"),
        (lambda d: d["targets"]["twist"].pop(), "targets.twist", "entries but targets.step has"),
        (lambda d: d["targets"]["lean_f"].__setitem__(3, "x"), "targets.lean_f[3]", "a number"),
        (lambda d: d["targets"]["step"].reverse(), "targets.step", "must increase"),
        (lambda d: d["course"].pop("text"), "course.text", "missing"),
        (lambda d: d.update(rider_every=0), "rider_every", "must be between 1 and 1000, got 0"),
        (lambda d: d["sim_config"].update(warp=9), "sim_config.warp", "unknown key"),
    ],
)
@pytest.mark.slow
def test_malformed_recordings_give_one_line_errors(slalom, tmp_path, mutate, key, message):
    doc = _valid_doc(slalom)
    mutate(doc)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc), encoding="utf-8")
    with pytest.raises(ConfigError) as info:
        simulation_from_recording(load_recording(path))
    err = info.value
    assert (err.file, err.key) == (str(path), key)
    assert message in err.message
    assert "\n" not in str(err)


def test_unreadable_recordings(tmp_path):
    with pytest.raises(ConfigError, match="no such file"):
        load_recording(tmp_path / "missing.json")
    (tmp_path / "text.json").write_text("hello", encoding="utf-8")
    with pytest.raises(ConfigError, match=r"invalid JSON: Expecting value \(line 1\)"):
        load_recording(tmp_path / "text.json")
    (tmp_path / "list.json").write_text("[]", encoding="utf-8")
    with pytest.raises(ConfigError, match="expected an object"):
        load_recording(tmp_path / "list.json")
    (tmp_path / "bad.json.gz").write_bytes(b"\x1f\x8b garbage")
    with pytest.raises(ConfigError, match="broken gzip"):
        load_recording(tmp_path / "bad.json.gz")


def test_a_broken_course_text_is_reported_with_the_recording(slalom, tmp_path):
    doc = _valid_doc(slalom)
    doc["course"]["text"] = doc["course"]["text"].replace("time_limit_s: 120", "time_limit_s: -1")
    path = tmp_path / "bad-course.json"
    path.write_text(json.dumps(doc), encoding="utf-8")
    with pytest.raises(ConfigError) as info:
        simulation_from_recording(path)
    assert str(path) in info.value.file
    assert info.value.key == "time_limit_s"


def test_replay_holds_the_last_target_and_starts_upright():
    policy = ReplayPolicy(steps=[4, 6], targets=[(0.1, 0.0, 0.0), (0.2, -0.1, math.pi / 8)])
    policy.reset(None, None, None)
    out = [policy.decide(None) for _ in range(6)]
    assert out[:2] == [(0.0, 0.0, 0.0)] * 2
    assert out[2] == (0.1, 0.0, 0.0)
    assert out[3:] == [(0.2, -0.1, math.pi / 8)] * 3
    assert policy.finished
