"""Fixtures of the telemetry tests: a recorded braking run, an .rrd reader, a sandboxed Rerun CLI.

Every file is written under pytest's tmp_path; no viewer is ever spawned (``RERUN_CLI_PATH``
points nowhere during every test, so a stray spawn would fail instead of opening a window).
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from pure_courses.body import nominal_profile
from pure_courses.course import load_course
from pure_courses.loop.sim import Simulation
from pure_courses.paths import courses_dir
from pure_courses.policies.timeline import TimelinePolicy

DEG = math.radians


def braking_policy() -> TimelinePolicy:
    """Lean forward hard (past the 1.4 m/s light) while drifting left across the tape into the
    west wall, then brake: a run with tape and wall infractions that ends at rest ('stopped')."""
    lf, ll = DEG(14.0), DEG(10.0)
    return TimelinePolicy(
        [
            (0.0, 0.0, 0.0, 0.0),
            (0.8, 0.0, 0.0, 0.0),
            (1.2, lf, 0.0, 0.0),
            (1.5, lf, ll, 0.0),
            (3.5, lf, ll, 0.0),
            (4.0, lf, 0.0, 0.0),
            (4.3, -lf, 0.0, 0.0),
            (6.0, -lf, 0.0, 0.0),
            (6.5, 0.0, 0.0, 0.0),
        ]
    )


def braking_simulation(seed: int = 3) -> Simulation:
    course = load_course(courses_dir() / "braking.yaml")
    return Simulation(course, nominal_profile(), braking_policy(), "hacs3", seed=seed)


class FrameLog:
    """Observer keeping every frame."""

    def __init__(self) -> None:
        self.frames: list[Any] = []

    def on_frame(self, frame: Any) -> None:
        self.frames.append(frame)


@dataclass
class RrdContents:
    """An .rrd read back: static components and time-sorted temporal rows per entity."""

    static: dict[str, dict[str, Any]] = field(default_factory=dict)
    temporal: dict[str, dict[str, list]] = field(default_factory=dict)

    def rows(self, entity: str, component: str, single: bool = False) -> tuple[np.ndarray, list]:
        """(times [ns], values) of one component in time order; a row's value is its list of
        instances, or with ``single`` its only instance."""
        data = self.temporal[entity]
        pairs = [
            (t, v) for t, v in zip(data["sim_time"], data[component], strict=True) if v is not None
        ]
        pairs.sort(key=lambda p: p[0])
        values = [p[1] for p in pairs]
        if single:
            assert all(len(v) == 1 for v in values), f"{entity} {component}: several instances"
            values = [v[0] for v in values]
        return np.array([p[0] for p in pairs], dtype=np.int64), values


def read_rrd(path: Path) -> RrdContents:
    """Every chunk of the first recording of ``path``."""
    import pyarrow as pa
    from rerun.chunk import RrdReader

    out = RrdContents()
    for chunk in RrdReader(str(path)).stream():
        batch = chunk.to_record_batch()
        names = [n for n in batch.schema.names if not n.startswith("rerun.")]
        if chunk.is_static:
            fields = out.static.setdefault(chunk.entity_path, {})
            for name in names:
                fields[name] = batch.column(name).to_pylist()[-1]
            continue
        data = out.temporal.setdefault(chunk.entity_path, {"sim_time": []})
        before, n = len(data["sim_time"]), batch.num_rows
        for name in names:
            data.setdefault(name, [None] * before)
        for name, values in data.items():
            if name == "sim_time":
                values.extend(batch.column(name).cast(pa.int64()).to_pylist())
            else:
                values.extend(batch.column(name).to_pylist() if name in names else [None] * n)
    return out


@dataclass
class RecordedRun:
    """The braking run recorded with a Rerun sink."""

    sim: Simulation
    result: Any
    frames: list[Any]
    path: Path
    card: dict[str, Any]
    contents: RrdContents


@pytest.fixture(scope="session")
def recorded_run(tmp_path_factory: pytest.TempPathFactory) -> RecordedRun:
    from pure_courses.scoring import ScoreKeeper
    from pure_courses.telemetry import attach_rerun

    path = tmp_path_factory.mktemp("rrd") / "braking.rrd"
    sim = braking_simulation()
    log = FrameLog()
    sim.add_observer(log)
    keeper = ScoreKeeper.for_simulation(sim)
    sim.add_observer(keeper)
    sink = attach_rerun(sim, str(path))
    result = sim.run()
    assert sink.recording is not None, "the recording waits for the score card"
    sink.close(keeper.card)
    assert sink.recording is None
    card = json.loads(json.dumps(keeper.card.to_dict()))
    return RecordedRun(sim, result, log.frames, path, card, read_rrd(path))


NO_VIEWER = "/nonexistent/rerun-viewer-must-not-be-spawned-in-tests"


@pytest.fixture(autouse=True)
def _no_viewer(monkeypatch: pytest.MonkeyPatch) -> None:
    """A viewer spawn attempt in these tests fails instead of opening a window."""
    monkeypatch.setenv("RERUN_CLI_PATH", NO_VIEWER)


def rerun_binary() -> str:
    """The ``rerun`` binary of the installed SDK (for ``rerun rrd verify``; never a viewer)."""
    import rerun_cli

    return str(Path(rerun_cli.__file__).parent / ("rerun.exe" if os.name == "nt" else "rerun"))
