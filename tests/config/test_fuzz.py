"""Hostile files of every kind: mutated shipped files go to ``validate`` and, when accepted, to a
run. No traceback, no example over 10 s, nothing accepted that then breaks the run."""

from __future__ import annotations

import copy
import json
import math
import os
import time
from collections import Counter
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pure_courses.config.check import check_file
from pure_courses.paths import repo_root

ROOT = repo_root()
LIMIT_S = 10.0
COUNTS: Counter[str] = Counter()


def _load(path: Path) -> Any:
    return yaml.safe_load(path.read_text(encoding="utf-8"))


def _seeds() -> dict[str, list[Any]]:
    return {
        "course": [_load(p) for p in sorted((ROOT / "courses").glob("*.yaml"))],
        "profile": [_load(p) for p in sorted((ROOT / "rider_models").glob("*.yaml"))],
        "keys": [_load(ROOT / "docs" / "practice-keys.yaml")],
        "drivetrain": [_load(ROOT / "pure_courses" / "data" / "drivetrain.yaml")],
        "policy": [
            {"name": "timeline", "points": [[0, 0, 0, 0], [1.0, 0.12, 0.0, 0.0]]},
            {"name": "scripted", "cruise_speed_mps": 0.8, "a_plan_mps2": 0.4},
            {"name": "keyboard", "key_script": [{"t": 0.2, "down": "w"}], "lean_fraction": 0.4},
        ],
        "batch": [
            {"courses": ["braking"], "riders": ["nominal"], "schemes": {"hacs3": {"nu_p": [0.5]}}},
            {"courses": ["hallway-forward"], "schemes": ["hics1"], "seeds": 2},
        ],
    }


SEEDS = _seeds()
HOSTILE_VALUES = [
    None,
    True,
    "x",
    "ünïcødé ‮ 🚲",
    [],
    {},
    math.nan,
    math.inf,
    -math.inf,
    -1.0,
    0,
    1e-300,
    -1e-300,
    1e300,
    10**30,
    2**63,
    -(2**53) - 7,
    1e6,
    [[0, 0]],
]


def _paths(node: Any, here: tuple = ()) -> list[tuple]:
    out = [here]
    if isinstance(node, dict):
        for k, v in node.items():
            out += _paths(v, (*here, k))
    elif isinstance(node, list):
        for i, v in enumerate(node[:6]):
            out += _paths(v, (*here, i))
    return out


def _get(data: Any, path: tuple) -> Any:
    for part in path:
        data = data[part]
    return data


def _is_number(x: Any) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool)


def _set(data: Any, path: tuple, value: Any, drop: bool) -> Any:
    if not path:
        return value
    node = data
    for part in path[:-1]:
        node = node[part]
    if drop:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return data


@st.composite
def mutants(draw, kind: str, seeds: list[Any] | None = None) -> str | bytes:
    """The text of a mutated file of ``kind`` (or raw bytes); a recording is written as JSON."""
    how = draw(
        st.sampled_from(
            ["value", "value", "value", "scale", "scale", "drop", "twice", "alias", "bytes"]
        )
    )
    if how == "bytes":
        return draw(st.binary(min_size=1, max_size=400))
    data = copy.deepcopy(draw(st.sampled_from(seeds or SEEDS[kind])))
    rounds = 2 if how == "twice" else 1
    for _ in range(rounds):
        paths = _paths(data)
        path = draw(st.sampled_from(paths[1:] or paths))
        numbers = [p for p in paths if _is_number(_get(data, p))]
        if how == "scale" and numbers:  # extreme values that may still be in range
            path = draw(st.sampled_from(numbers))
            factor = draw(st.sampled_from([1e-6, 1e-3, 0.5, 2.0, 1e3, 1e6, -1.0]))
            data = _set(data, path, _get(data, path) * factor, drop=False)
        elif how == "drop":
            data = _set(data, path, None, drop=True)
        else:
            value = copy.deepcopy(draw(st.sampled_from(HOSTILE_VALUES)))
            data = _set(data, path, value, drop=False)
    if kind == "record":  # JSON with NaN and Infinity as Python writes them
        return json.dumps(data) if how != "alias" else json.dumps(data)[:-1]
    text = yaml.safe_dump(data, allow_unicode=True, sort_keys=False)
    if how == "alias":  # a billion laughs behind a valid document
        bomb = ["b0: &b0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]"]
        bomb += [f"b{i}: &b{i} [" + ", ".join([f"*b{i - 1}"] * 10) + "]" for i in range(1, 9)]
        text = ("\n".join(bomb) + "\n" + text) if isinstance(data, dict) else text + "\n" + bomb[0]
    return text


def _write(tmp: Path, kind: str, content: str | bytes) -> Path:
    path = tmp / f"fuzz-{kind}.{'json' if kind == 'record' else 'yaml'}"
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content, encoding="utf-8")
    return path


def _validate(path: Path, kind: str):
    start = time.perf_counter()
    result = check_file(path, kind)  # anything but a PureCoursesError escapes and fails
    elapsed = time.perf_counter() - start
    COUNTS["tried"] += 1
    if elapsed > LIMIT_S:
        COUNTS["hang"] += 1
    assert elapsed < LIMIT_S, f"validate took {elapsed:.1f} s"
    if result.error is not None:
        assert "\n" not in str(result.error) and str(result.error).startswith(str(path))
    COUNTS["clean"] += 1
    COUNTS["accepted" if result.ok else "refused"] += 1
    return result


def _run_briefly(path: Path, kind: str) -> None:
    """Ride what validate accepted for 1.5 simulated seconds; the card must be strict JSON."""
    from pure_courses.batch import expand, load_batch_spec
    from pure_courses.body import load_profile
    from pure_courses.course import load_course
    from pure_courses.runner import build_simulation, load_policy_spec, resolve_course
    from pure_courses.scoring import ScoreKeeper

    course, profile = resolve_course("hallway-forward"), load_profile("nominal")
    policy, options = "scripted", {}
    if kind == "course":
        course = load_course(path)
    elif kind == "profile":
        profile = load_profile(path)
    elif kind == "keys":
        policy, options = "keyboard", {"key_script": str(path)}
    elif kind == "policy":
        policy, options = load_policy_spec(str(path))
    elif kind == "batch":
        run = expand(load_batch_spec(path))[0]
        course, profile = resolve_course(run.course), load_profile(run.rider)
        policy, options = run.policy, dict(run.policy_options)
    else:
        return  # drivetrain: validated only (a run always uses the packaged one)
    start = time.perf_counter()
    sim = build_simulation(course, profile, policy=policy, policy_options=options)
    keeper = ScoreKeeper.for_simulation(sim, {"policy": policy})
    sim.add_observer(keeper)
    sim.run(max_time=1.5)
    assert time.perf_counter() - start < LIMIT_S
    if keeper.card is not None:
        json.dumps(keeper.card.to_dict(), allow_nan=False)


KINDS = ("course", "profile", "keys", "policy", "batch", "drivetrain")


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.slow
def test_validate_never_tracebacks_or_hangs(kind: str, tmp_path_factory) -> None:
    tmp = tmp_path_factory.mktemp(f"fuzz-{kind}")

    @settings(
        max_examples=int(os.environ.get("PURE_COURSES_FUZZ_EXAMPLES", "60")),
        deadline=None,
        suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
    )
    @given(content=mutants(kind))
    def check(content: str | bytes) -> None:
        _validate(_write(tmp, kind, content), kind)

    check()


@pytest.mark.slow
@pytest.mark.parametrize("kind", KINDS[:-1])
def test_what_validate_accepts_runs(kind: str, tmp_path_factory) -> None:
    tmp = tmp_path_factory.mktemp(f"run-{kind}")

    @settings(
        max_examples=int(os.environ.get("PURE_COURSES_FUZZ_RUNS", "12")),
        deadline=None,
        suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
    )
    @given(content=mutants(kind))
    def check(content: str | bytes) -> None:
        path = _write(tmp, kind, content)
        if _validate(path, kind).ok:
            COUNTS["ran"] += 1
            try:
                _run_briefly(path, kind)
            except Exception:
                COUNTS["wrong acceptance"] += 1
                raise

    check()


def _record(path: Path, seconds: float) -> dict:
    from pure_courses.body import load_profile
    from pure_courses.course import load_course
    from pure_courses.loop.sim import Simulation
    from pure_courses.policies import make_policy
    from pure_courses.recording.record import Recorder

    course = load_course(ROOT / "courses" / "hallway-forward.yaml")
    sim = Simulation(course, load_profile("nominal"), make_policy("scripted"))
    sim.add_observer(Recorder(path))
    sim.run(max_time=seconds)
    return json.loads(path.read_text())


@pytest.mark.filterwarnings("ignore:.*recorded with pure-courses")  # a mutated package_version
def test_mutated_recordings_are_refused_or_replay(tmp_path_factory) -> None:
    from pure_courses.recording.record import simulation_from_recording

    tmp = tmp_path_factory.mktemp("fuzz-record")
    doc = _record(tmp / "seed.json", 0.1)
    doc["targets"] = {k: v[:5] for k, v in doc["targets"].items()}  # short: paths stay few

    @settings(
        max_examples=int(os.environ.get("PURE_COURSES_FUZZ_EXAMPLES", "60")),
        deadline=None,
        suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
    )
    @given(content=mutants("record", [doc]))
    def check(content: str | bytes) -> None:
        path = _write(tmp, "record", content)
        if _validate(path, "record").ok:
            COUNTS["ran"] += 1
            start = time.perf_counter()
            try:
                simulation_from_recording(path).run(max_time=0.3)
            except Exception:
                COUNTS["wrong acceptance"] += 1
                raise
            assert time.perf_counter() - start < LIMIT_S

    check()


def test_a_recording_mutated_is_refused_or_replays(tmp_path) -> None:
    """Record 1 s of a run, then corrupt fields of the file: one line, or a clean replay."""
    from pure_courses.body import load_profile
    from pure_courses.course import load_course
    from pure_courses.loop.sim import Simulation
    from pure_courses.policies import make_policy
    from pure_courses.recording.record import Recorder, simulation_from_recording

    course = load_course(ROOT / "courses" / "hallway-forward.yaml")
    sim = Simulation(course, load_profile("nominal"), make_policy("scripted"))
    recorder = Recorder(tmp_path / "run.json")
    sim.add_observer(recorder)
    sim.run(max_time=1.0)
    doc = json.loads((tmp_path / "run.json").read_text())
    cases = [
        ("sim_config", "control_hz", 0),
        ("sim_config", "control_hz", -200.0),
        ("sim_config", "substeps", 0),
        ("sim_config", "substeps", 10**9),
        ("sim_config", "rider_hz", 1e-300),
        ("targets", "lean_f", [1e300] * len(doc["targets"]["step"])),
        ("targets", "step", "x"),
        (None, "seed", 2**70),
        (None, "rider_every", 3),
        (None, "course", {"source": "x", "text": "name: [unclosed"}),
    ]
    for section, key, value in cases:
        bad = copy.deepcopy(doc)
        (bad[section] if section else bad)[key] = value
        path = tmp_path / "bad.json"
        path.write_text(json.dumps(bad), encoding="utf-8")
        result = _validate(path, "record")
        if result.ok:
            simulation_from_recording(path).run(max_time=0.5)
        else:
            assert str(result.error).count(": ") >= 1
    path.write_text(json.dumps(doc).replace("0.0", "NaN", 1), encoding="utf-8")
    assert not _validate(path, "record").ok  # strict JSON


def teardown_module() -> None:
    target = os.environ.get("PURE_COURSES_FUZZ_COUNTS")
    if target:
        Path(target).write_text(json.dumps(dict(COUNTS), indent=1), encoding="utf-8")
