"""What the sink's shortcuts send is what the SDK's own calls would: the blueprint and the static
course built once per process (native chunks), the Arrow columns built from numpy, the chunks sent
during the run. Each is compared with the plain SDK way, read back from the files."""

from __future__ import annotations

import re
import uuid

import numpy as np
import pyarrow as pa
import pytest
import rerun as rr
from rerun.chunk import RrdReader

from pure_courses.telemetry import attach_rerun
from pure_courses.telemetry import columns as C
from pure_courses.telemetry import entities as E
from pure_courses.telemetry.blueprint import make_blueprint
from pure_courses.telemetry.course_static import log_course
from pure_courses.telemetry.framerows import BLOCK_ROWS, FrameRows
from pure_courses.telemetry.prebuilt import blueprint_chunks, course_chunks, property_chunks
from pure_courses.telemetry.sdk import Recording

from .conftest import FrameLog, braking_simulation, read_rrd

_UUID = re.compile(r"[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}")


def _blueprint_rows(path) -> list[str]:
    """Every blueprint chunk of ``path`` as text, view and container ids blanked, sorted."""
    reader = RrdReader(str(path))
    (store,) = reader.blueprints()
    rows = []
    for chunk in reader.stream(store=store):
        batch = chunk.to_record_batch()
        data = {
            n: batch.column(n).to_pylist()
            for n in batch.schema.names
            if not n.startswith("rerun.") and n != "log_time"
        }
        rows.append(_UUID.sub("ID", repr((chunk.entity_path, data))))
    return sorted(rows)


def _blank_ids(rows: list[str]) -> list[str]:
    # container contents and the viewport refer to children by id (bytes): blank those too
    return sorted(re.sub(r"\[\[\[(\d+, ){15}\d+\]", "[[[ID]", r) for r in rows)


def _ours(path, chunks=(), blueprint=None) -> None:
    """Record ``chunks`` (and a blueprint of native chunks) to ``path`` the sink's way."""
    rec = Recording(E.APP_ID, uuid.uuid4())
    rec.save(path)
    if blueprint is not None:
        rec.send_blueprint(blueprint)
    rec.send_chunks(list(chunks))
    rec.disconnect()


def test_prebuilt_blueprint_is_the_sdk_blueprint(tmp_path):
    course = braking_simulation().course
    sdk, ours = tmp_path / "sdk.rrd", tmp_path / "ours.rrd"
    rec = rr.RecordingStream(E.APP_ID, recording_id=uuid.uuid4())
    rec.save(sdk, default_blueprint=make_blueprint(course))
    rec.flush()
    rec.disconnect()
    _ours(ours, blueprint=blueprint_chunks(course))
    assert _blank_ids(_blueprint_rows(ours)) == _blank_ids(_blueprint_rows(sdk))
    assert blueprint_chunks(course) is blueprint_chunks(course)  # built once


def test_prebuilt_static_course_is_what_rr_log_sends(tmp_path):
    sim = braking_simulation()
    keys = tuple(sorted(sim.loop.sensitivities()))
    radius = float(sim.loop.params.footprint_radius_m)
    sdk, ours = tmp_path / "sdk.rrd", tmp_path / "ours.rrd"
    rec = rr.RecordingStream(E.APP_ID, recording_id=uuid.uuid4())
    rec.save(sdk)
    log_course(rec, sim.course, radius, keys)  # the archetypes through rr.log
    rec.flush()
    rec.disconnect()
    _ours(ours, course_chunks(sim.course, radius, keys))
    a, b = read_rrd(sdk).static, read_rrd(ours).static
    a.pop("/__properties", None), b.pop("/__properties", None)  # the SDK's start time
    assert a == b
    assert {f"/{E.COURSE}", f"/{E.DEVICE}", f"/{E.SPEED}", f"/{E.DRIVETRAIN}"} <= set(a)


def test_properties_are_what_send_property_sends(tmp_path):
    from pure_courses.telemetry.properties import read_properties

    props = {"run": {"seed": 3, "policy": "x", "mass_kg": 80.5, "ok": True}}
    sdk, ours = tmp_path / "sdk.rrd", tmp_path / "ours.rrd"
    rec = rr.RecordingStream(E.APP_ID, recording_id=uuid.uuid4())
    rec.save(sdk)
    rec.send_property("run", rr.AnyValues(**props["run"]))
    rec.flush()
    rec.disconnect()
    _ours(ours, property_chunks(props))
    assert read_properties(ours)["run"] == read_properties(sdk)["run"] == props["run"]
    assert read_rrd(ours).static["/__properties/run"] == read_rrd(sdk).static["/__properties/run"]


def test_recordings_after_the_first_hold_the_same(tmp_path):
    """The prebuilt chunks are shared: a second recording of the course is just as complete."""
    contents = []
    for i in range(2):
        sim = braking_simulation()
        attach_rerun(sim, str(tmp_path / f"run{i}.rrd"))
        sim.run()
        contents.append(read_rrd(tmp_path / f"run{i}.rrd"))
        RrdReader(str(tmp_path / f"run{i}.rrd")).store()  # finalised: the footer is there
    first, second = contents
    for c in contents:
        c.static.pop("/__properties")  # the start time
    assert first.static == second.static
    assert first.temporal == second.temporal
    assert _blueprint_rows(tmp_path / "run0.rrd") == _blueprint_rows(tmp_path / "run1.rrd")


@pytest.mark.parametrize("chunk_s", [0.3, 1.0])
def test_chunks_sent_during_the_run_read_back_the_same(tmp_path, chunk_s):
    """Rows sent in many chunks during the run, or in one at the end, are the same rows."""
    runs = {}
    for label, seconds in (("one", 100.0), ("many", chunk_s)):
        sim = braking_simulation()
        attach_rerun(sim, str(tmp_path / f"{label}.rrd"), chunk_s=seconds)
        sim.run()
        runs[label] = read_rrd(tmp_path / f"{label}.rrd")
    one, many = runs["one"], runs["many"]
    for c in (one, many):
        c.static.pop("/__properties")
    assert one.static == many.static
    assert set(one.temporal) == set(many.temporal)
    assert any(e.startswith(f"/{E.TRAIL}/") for e in one.temporal)
    for entity, data in one.temporal.items():
        for component in data:
            if component == "sim_time":
                continue
            t1, v1 = one.rows(entity, component)
            t2, v2 = many.rows(entity, component)
            if entity.startswith("/plots/") and entity != f"/{E.CLEARANCE}":
                sparse = entity == f"/{E.SENSITIVITIES}"
                if not sparse:  # a row per step, whatever the chunks
                    np.testing.assert_array_equal(t1, t2)
                    assert v1 == v2, (entity, component)
                    continue
            # Poses and sparse series add a row at the end of each chunk: the same rows and more.
            later = dict(zip(t2.tolist(), v2, strict=True))
            assert set(t1.tolist()) <= set(later), (entity, component)
            assert [later[t] for t in t1.tolist()] == v1, (entity, component)


class _Sink:
    """What FrameRows calls back, counted."""

    def __init__(self) -> None:
        self.calls: list[str] = []
        self.rows: FrameRows | None = None

    def _restart(self) -> None:
        self.calls.append("restart")
        self.rows.begin((), False, False)

    def _sample_sensitivities(self, t_ns: int) -> None:
        self.calls.append(f"sample {t_ns}")

    def _flush(self) -> None:
        self.calls.append(f"flush {len(self.rows.take()[0])}")


def _braking_frames(steps: int) -> list:
    """The frames of the first ``steps`` steps of the braking run."""
    sim = braking_simulation()
    log = FrameLog()
    sim.add_observer(log)
    for _ in range(steps):
        sim.step()
    return log.frames


def test_rows_pack_every_field_of_a_frame():
    frames = _braking_frames(30)
    rows = FrameRows(_Sink(), 1000, 4, 100)
    for f in frames:
        rows.on_frame(f)
    assert rows.count == 30
    a = rows.take()[0]
    assert a.shape == (30, len(C.FIELDS)) and rows.count == 0
    f = frames[-1]
    expected = {
        "step": f.step,
        "t": f.t,
        "speed": f.speed,
        "theta_f": f.plane_f[1],
        "zeta_l": f.plane_l[2],
        "twist_target": f.target[2],
        "tau_z": f.tau[2],
        "m3": f.motors[2],
        "f_wall_l": f.f_wall[1],
    }
    for field, value in expected.items():
        assert a[-1, C.COLUMN[field]] == value, field


def test_frame_rows_call_back_the_sink_when_something_is_due():
    frames = _braking_frames(25)
    sink = _Sink()
    rows = sink.rows = FrameRows(sink, 10, 4, 100)
    rows.begin((), True, True)
    for f in frames:
        rows.on_frame(f)
    # a sample at the first frame, a flush of every 10 rows, the projected positions every 4th
    assert sink.calls == [f"sample {round(frames[0].t * 1e9)}", "flush 10", "flush 10"]
    assert rows.count == 5
    assert rows.projected_last == frames[-1].projected
    assert len(rows.take()[3]) == sum(1 for f in frames[20:] if f.step % 4 == 0)
    rows.on_frame(frames[3])  # a step that goes back: a restart, then the frame is kept
    assert sink.calls[-1] == "restart" and rows.count == 1
    rows.close()
    rows.on_frame(frames[4])  # a frame after the close begins a new recording
    assert sink.calls[-1] == "restart"


def test_strips_take_each_range_of_points():
    points = np.arange(60, dtype=np.float64).reshape(20, 3)
    ranges = [(0, 3), (2, 7), (7, 8), (5, 20)]
    strips = pa.array(C.strips(points, ranges)).to_pylist()
    assert len(strips) == len(ranges)
    for (strip,), (start, end) in zip(strips, ranges, strict=True):
        np.testing.assert_array_equal(np.array(strip), points[start:end])


def test_cached_properties_keep_their_types(tmp_path):
    """A property chunk is reused for the same values; True, 1 and 1.0 are not the same."""
    from pure_courses.telemetry.properties import read_properties

    values = [True, 1, 1.0]
    for i, value in enumerate(values):
        _ours(tmp_path / f"p{i}.rrd", property_chunks({"p": {"v": value}}))
    got = [read_properties(tmp_path / f"p{i}.rrd")["p"]["v"] for i in range(len(values))]
    assert [type(v) for v in got] == [bool, int, float]
    assert property_chunks({"p": {"v": 2}})[0] is property_chunks({"p": {"v": 2}})[0]


def test_frame_rows_keep_every_number_across_blocks():
    """More rows than a block of the compiled buffer: every number in order (compiled or not)."""
    from pure_courses.sim import Frame

    n = 2 * BLOCK_ROWS + 7
    values = np.arange(n * len(C.FIELDS), dtype=np.float64).reshape(n, len(C.FIELDS)) + 0.5
    values[:, 0] = np.arange(n)  # steps
    col = C.COLUMN

    def frame(r: np.ndarray) -> Frame:
        v = {name: float(r[i]) for name, i in col.items()}
        plane = lambda s: (0.0, v[f"theta_{s}"], v[f"zeta_{s}"], 0.0, 0.0, 0.0)  # noqa: E731
        return Frame(
            int(r[0]), v["t"], v["x"], v["y"], v["psi"], 0.0, 0.0, v["speed"], v["speed_cmd"],
            v["psi_dot"], plane("f"), plane("l"), v["twist"],
            (v["lean_target_f"], v["lean_target_l"], v["twist_target"]),
            (v["tau_R_f"], v["tau_R_l"]), (v["tau_p_f"], v["tau_p_l"]),
            (v["tau_f"], v["tau_l"], v["tau_z"]), (v["m1"], v["m2"], v["m3"]),
            (v["f_wall_f"], v["f_wall_l"]), False, v["clearance"], (), (), (),
        )  # fmt: skip

    rows = FrameRows(_Sink(), 10 * n, 4, 10**9)
    for r in values:
        rows.on_frame(frame(r))
    a = rows.take()[0]
    np.testing.assert_array_equal(a, values)
    rows.on_frame(frame(values[0] + np.eye(1, len(C.FIELDS), 0)[0] * n))  # the next chunk
    np.testing.assert_array_equal(rows.take()[0][0, 1:], values[0, 1:])
