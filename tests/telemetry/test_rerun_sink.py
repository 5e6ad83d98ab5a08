"""The Rerun sink: what a recorded run holds, read back from the .rrd, and that it changes nothing."""

from __future__ import annotations

import itertools
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import pure_courses
from pure_courses.errors import PureCoursesError
from pure_courses.telemetry import attach_rerun, read_properties
from pure_courses.telemetry import entities as E
from pure_courses.telemetry.rerun import FILE_CHUNK_S, LIVE_CHUNK_S, RerunSink

from .conftest import FrameLog, braking_simulation, read_rrd, rerun_binary

INFRACTIONS = ("tape_enter", "wall_contact")  # what the braking policy of conftest provokes


def _ns(t: float) -> int:
    return round(t * 1e9)


@pytest.mark.slow
def test_rerun_rrd_verify_accepts_the_file(recorded_run, rerun_cli_env, tmp_path):
    proc = subprocess.run(
        [rerun_binary(), "rrd", "verify", str(recorded_run.path)],
        env=rerun_cli_env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert "verified without error" in proc.stdout + proc.stderr
    assert "Welcome to Rerun" not in proc.stdout + proc.stderr  # analytics stayed off
    data_dir = tmp_path / "home" / ".local" / "share" / "rerun" / "analytics"
    assert not data_dir.exists() or not any(data_dir.iterdir())


def test_the_run_provokes_what_the_tests_check(recorded_run):
    kinds = [e.kind for e in recorded_run.result.events]
    assert recorded_run.result.reason == "stopped"
    for kind in (*INFRACTIONS, "indicator_red", "checkpoint", "tape_exit"):
        assert kind in kinds


def course_strips(static: dict, part: str) -> list[np.ndarray]:
    """The strips of one part of the course (``walls``, ``tape``, ``gate``...), by label."""
    course = static[f"/{E.COURSE}"]
    labels, strips = course["LineStrips3D:labels"], course["LineStrips3D:strips"]
    assert len(labels) == len(strips)
    return [
        np.array(strip)
        for label, strip in zip(labels, strips, strict=True)
        if label == part or label.startswith((f"{part}[", f"{part} "))
    ]


def test_course_geometry_is_static(recorded_run):
    static, temporal = recorded_run.contents.static, recorded_run.contents.temporal
    course = recorded_run.sim.course
    assert f"/{E.COURSE}" in static
    assert f"/{E.COURSE}" not in temporal, "the course must be logged once, static"
    for part in ("arena", "walls", "tape", "gate", "route", "goal"):
        assert course_strips(static, part), part
    assert static[f"/{E.COURSE}"]["Arrows3D:labels"] == ["start"]
    start = static[f"/{E.COURSE}"]["Arrows3D:origins"][0]
    assert start[:2] == pytest.approx([course.start.x, course.start.y])
    walls = course_strips(static, "walls")
    assert len(walls) == len(course.walls)
    for strip, line in zip(walls, course.walls, strict=True):
        np.testing.assert_allclose(strip[:, :2], np.array(line), atol=1e-6)
        assert all(p[2] == pytest.approx(strip[0][2]) for p in strip)  # on the floor plane
    tape = course_strips(static, "tape")
    np.testing.assert_allclose(tape[0][:, :2], np.array(course.tape[0]), atol=1e-6)
    assert len(course_strips(static, "gate")) == len(course.checkpoints)
    (route,) = course_strips(static, "route")
    np.testing.assert_allclose(route[:, :2], np.array(course.route), atol=1e-6)
    (goal,) = course_strips(static, "goal")
    radii = np.hypot(*(goal[:, :2] - np.array(course.goal.center)).T)
    n = len(goal) - 1  # a closed circumscribed polygon: vertices at r / cos(pi / n)
    np.testing.assert_allclose(radii, course.goal.radius / math.cos(math.pi / n), rtol=1e-5)
    # one colour and one radius per strip (walls dark and thick, the route thin)
    lines = static[f"/{E.COURSE}"]
    assert (
        len(lines["LineStrips3D:colors"])
        == len(lines["LineStrips3D:radii"])
        == len(lines["LineStrips3D:strips"])
    )
    ind = static[f"/{E.indicator_entity(0)}"]
    assert ind["Ellipsoids3D:centers"][0][:2] == pytest.approx(list(course.indicators[0].center))
    assert (
        static[f"/{E.MAP}"]["ViewCoordinates:xyz"] is not None
    )  # z up, so the map is not mirrored


def test_footprint_trajectory_ends_at_the_final_position(recorded_run):
    result, frames = recorded_run.result, recorded_run.frames
    times, centers = recorded_run.contents.rows(f"/{E.DEVICE}", "Ellipsoids3D:centers", True)
    centers = np.array(centers)
    assert times[-1] == _ns(result.t)
    assert centers[-1][0] == np.float32(result.x)
    assert centers[-1][1] == np.float32(result.y)
    # Every logged pose is the frame's position at that time, and the poses span the run.
    by_time = {_ns(f.t): f for f in frames}
    for t, c in zip(times, centers, strict=True):
        f = by_time[int(t)]
        assert (c[0], c[1]) == (np.float32(f.x), np.float32(f.y))
    assert np.all(np.diff(times) > 0)
    assert len(times) >= len(frames) // 4
    start = recorded_run.sim.course.start
    assert math.hypot(centers[0][0] - start.x, centers[0][1] - start.y) < 0.01
    # The heading arrow starts at the footprint and points along psi.
    _, vectors = recorded_run.contents.rows(f"/{E.DEVICE}", "Arrows3D:vectors", True)
    psi = frames[-1].psi
    assert math.atan2(vectors[-1][1], vectors[-1][0]) == pytest.approx(
        math.atan2(math.sin(psi), math.cos(psi)), abs=1e-5
    )


def test_speed_series_is_every_frame_and_its_maximum_is_the_runs(recorded_run):
    frames, card = recorded_run.frames, recorded_run.card
    times, values = recorded_run.contents.rows(f"/{E.SPEED}", "Scalars:scalars")
    speed = np.array([v[0] for v in values])
    command = np.array([v[1] for v in values])
    assert len(times) == len(frames)
    np.testing.assert_array_equal(times, [_ns(f.t) for f in frames])
    np.testing.assert_array_equal(speed, [f.speed for f in frames])  # float64, bit for bit
    np.testing.assert_array_equal(command, [f.speed_cmd for f in frames])
    assert speed.max() == max(f.speed for f in frames)
    assert speed.max() > 1.4  # the light turned red
    if "max_speed_mps" in card.get("metrics", {}):
        assert speed.max() == card["metrics"]["max_speed_mps"]


def test_plane_series_in_display_units(recorded_run):
    frames = recorded_run.frames
    times, sag = recorded_run.contents.rows("/plots/sagittal/angles_deg", "Scalars:scalars")
    np.testing.assert_array_equal(times, [_ns(f.t) for f in frames])
    np.testing.assert_allclose([a[1] for a in sag], [math.degrees(f.plane_f[2]) for f in frames])
    np.testing.assert_allclose([a[0] for a in sag], [math.degrees(f.plane_f[1]) for f in frames])
    np.testing.assert_allclose([a[2] for a in sag], [math.degrees(f.target[0]) for f in frames])
    times, sag_m = recorded_run.contents.rows("/plots/sagittal/moments_nm", "Scalars:scalars")
    np.testing.assert_array_equal(times, [_ns(f.t) for f in frames])
    np.testing.assert_array_equal([m[0] for m in sag_m], [f.tau_p[0] for f in frames])
    np.testing.assert_array_equal([m[2] for m in sag_m], [f.tau[0] for f in frames])
    _, frontal = recorded_run.contents.rows("/plots/frontal/moments_nm", "Scalars:scalars")
    np.testing.assert_array_equal([m[0] for m in frontal], [f.tau_p[1] for f in frames])
    np.testing.assert_array_equal([m[1] for m in frontal], [f.tau_R[1] for f in frames])
    _, yaw = recorded_run.contents.rows(f"/{E.YAW}/angles_deg", "Scalars:scalars")
    np.testing.assert_allclose([y[0] for y in yaw], [math.degrees(f.twist) for f in frames])
    np.testing.assert_allclose([y[2] for y in yaw], [math.degrees(f.psi) for f in frames])
    _, rate = recorded_run.contents.rows(f"/{E.YAW}/rate_deg_s", "Scalars:scalars")
    np.testing.assert_allclose([y[0] for y in rate], [math.degrees(f.psi_dot) for f in frames])
    _, spin = recorded_run.contents.rows(f"/{E.YAW}/torque_nm", "Scalars:scalars")
    np.testing.assert_array_equal([y[0] for y in spin], [f.tau[2] for f in frames])
    names = recorded_run.contents.static["/plots/sagittal/angles_deg"]["SeriesLines:names"]
    assert names[0].startswith("tilt") and len(names) == 3
    names = recorded_run.contents.static["/plots/sagittal/moments_nm"]["SeriesLines:names"]
    assert names[0].startswith("interaction") and len(names) == 3
    times, clearance = recorded_run.contents.rows(f"/{E.CLEARANCE}", "Scalars:scalars", True)
    by_time = {_ns(f.t): f for f in frames}
    assert clearance == [by_time[int(t)].clearance for t in times]
    assert len(times) >= len(frames) // 4 and times[-1] == _ns(frames[-1].t)
    _, drivetrain = recorded_run.contents.rows(f"/{E.DRIVETRAIN}", "Scalars:scalars")
    motors = [row[:3] for row in drivetrain]
    np.testing.assert_array_equal(motors, [list(f.motors) for f in frames])
    lim = recorded_run.sim.loop.wheels.limit_nm  # the limit as two more series: +limit, -limit
    assert all(row[3:] == [lim, -lim] for row in drivetrain)
    assert max(abs(m) for row in motors for m in row) <= lim + 1e-9
    names = recorded_run.contents.static[f"/{E.DRIVETRAIN}"]["SeriesLines:names"]
    assert names[3:] == ["+limit", "−limit"]


def test_infraction_log_and_map_markers(recorded_run):
    events = recorded_run.result.events
    infractions = [e for e in events if e.kind in E.INFRACTION_KINDS]
    assert [e.kind for e in infractions] == list(INFRACTIONS)
    times, texts = recorded_run.contents.rows(f"/{E.LOG_INFRACTIONS}", "TextLog:text", True)
    _, levels = recorded_run.contents.rows(f"/{E.LOG_INFRACTIONS}", "TextLog:level", True)
    from_card = [
        i for i in recorded_run.card.get("infractions", []) if i["kind"] == "missed_checkpoint"
    ]
    assert len(texts) == len(infractions) + len(from_card)
    logged = [(t, s) for t, s in zip(times, texts, strict=True) if not s.startswith("missed")]
    for (t, text), e in zip(logged, infractions, strict=True):
        assert t == _ns(e.t)
        assert text.startswith(f"{e.kind} at ({e.x:.2f}, {e.y:.2f}) m")
    assert set(levels) == {"WARN"}
    _, others = recorded_run.contents.rows(f"/{E.LOG_EVENTS}", "TextLog:text", True)
    assert [t.split()[0] for t in others] == [
        e.kind for e in events if e.kind not in E.INFRACTION_KINDS
    ]
    # Markers accumulate: the last row holds every marked event, at its place.
    _, marks = recorded_run.contents.rows(f"/{E.EVENT_MARKS}", "Points3D:positions")
    _, labels = recorded_run.contents.rows(f"/{E.EVENT_MARKS}", "Points3D:labels")
    marked = [e for e in events if not e.kind.endswith(("_exit", "_release"))]
    assert labels[-1][: len(marked)] == [e.kind for e in marked]
    for p, e in zip(marks[-1], marked, strict=False):
        assert p[:2] == pytest.approx([e.x, e.y], abs=1e-5)
    assert [len(m) for m in marks] == list(range(1, len(marks) + 1))


def test_indicator_turns_red_when_the_event_says(recorded_run):
    red = next(e for e in recorded_run.result.events if e.kind == "indicator_red")
    times, colors = recorded_run.contents.rows(
        f"/{E.indicator_entity(0)}", "Ellipsoids3D:colors", True
    )
    assert list(times) == [0, _ns(red.t)]
    green, red_color = colors
    assert (green >> 16) & 0xFF > (green >> 24) & 0xFF  # RGBA packed: green channel dominates
    assert (red_color >> 24) & 0xFF > (red_color >> 16) & 0xFF  # red channel dominates


def test_trail_segments_cover_the_path(recorded_run):
    contents, result = recorded_run.contents, recorded_run.result
    assert not [e for e in contents.temporal if e.startswith(f"/{E.TRAIL}/")]  # one entity
    times, rows = contents.rows(f"/{E.TRAIL}", "LineStrips3D:strips")
    assert all(len(strips) == 1 for strips in rows)  # a row: one segment
    segments = [np.array(strips[0]) for strips in rows]
    assert np.all(np.diff(times) > 0) and times[-1] == _ns(result.t)
    assert np.all(np.diff(times)[:-1] == _ns(0.1))  # a segment every 0.1 s, and the last
    assert all(len(s) == 3 for s in segments[:-1])  # points at 20 Hz
    for a, b in itertools.pairwise(segments):
        np.testing.assert_array_equal(a[-1], b[0])  # segments join up
    start = recorded_run.sim.course.start
    assert segments[0][0][:2] == pytest.approx([start.x, start.y], abs=0.01)
    assert segments[-1][-1][:2] == pytest.approx([result.x, result.y], abs=1e-5)
    # A segment ends where the device is at its row's time.
    by_time = {_ns(f.t): f for f in recorded_run.frames}
    for t, s in zip(times, segments, strict=True):
        f = by_time[int(t)]
        assert s[-1][:2] == pytest.approx([f.x, f.y], abs=1e-6)
    path = np.concatenate(segments)[:, :2]
    length = np.hypot(*np.diff(path, axis=0).T).sum()
    frames = recorded_run.frames
    exact = sum(math.hypot(b.x - a.x, b.y - a.y) for a, b in itertools.pairwise(frames))
    assert length == pytest.approx(exact, rel=0.02)
    style = contents.static[f"/{E.TRAIL}"]
    assert len(style["LineStrips3D:colors"]) == len(style["LineStrips3D:radii"]) == 1


def test_recording_properties_explain_the_file(recorded_run):
    sim, card = recorded_run.sim, recorded_run.card
    props = read_properties(recorded_run.path)
    assert props["course"]["yaml"] == sim.course.source_text
    assert props["course"]["name"] == "braking"
    assert props["rider"]["name"] == sim.profile.name
    if sim.profile.source_text:
        assert props["rider"]["yaml"] == sim.profile.source_text
    assert props["control"]["scheme"] == sim.loop.scheme_name
    assert json.loads(props["control"]["sensitivities"]) == sim.loop.sensitivities()
    assert props["run"]["seed"] == sim.seed == 3
    assert props["run"]["package_version"] == pure_courses.__version__
    assert props["run"]["policy"] == "TimelinePolicy"
    assert json.loads(props["score_card"]["json"]) == card
    assert props["score_card"]["completed"] == card["completed"]
    assert (
        props[""]["RecordingInfo:name"] == f"braking · {sim.profile.name} · {sim.loop.scheme_name}"
    )
    doc = recorded_run.contents.static[f"/{E.SCORE_CARD}"]["TextDocument:text"][0]
    assert doc.startswith("# Score")


def test_blueprint_is_in_the_file_and_shows_what_was_logged(recorded_run):
    from rerun.chunk import RrdReader

    reader = RrdReader(str(recorded_run.path))
    assert reader.recordings()[0].application_id == E.APP_ID
    (blueprint,) = reader.blueprints()  # the default blueprint travels with the recording
    views = {}
    for chunk in reader.stream(store=blueprint):
        batch = chunk.to_record_batch()
        if "ViewBlueprint:space_origin" in batch.schema.names:
            kind = batch.column("ViewBlueprint:class_identifier").to_pylist()[-1][0]
            origin = batch.column("ViewBlueprint:space_origin").to_pylist()[-1][0]
            views.setdefault(kind, []).append(origin)
    assert views["3D"] == [f"/{E.MAP}"]
    assert views["TextLog"] == ["/log"] and views["TextDocument"] == [f"/{E.SCORE_CARD}"]
    entities = set(recorded_run.contents.static) | set(recorded_run.contents.temporal)
    for origin in views["TimeSeries"]:  # every plot shows something that was logged
        assert any(e == origin or e.startswith(origin + "/") for e in entities), origin
    for plane in ("sagittal", "frontal"):  # the plots grouped by plane, one unit per plot
        assert f"/plots/{plane}/angles_deg" in views["TimeSeries"]
        assert f"/plots/{plane}/moments_nm" in views["TimeSeries"]
    plotted = [e for e in recorded_run.contents.temporal if e.startswith("/plots/")]
    for entity in plotted:  # and every logged series has a plot
        assert any(entity == o or entity.startswith(o + "/") for o in views["TimeSeries"]), entity


def test_the_sink_changes_nothing_in_the_run(tmp_path):
    plain, recorded = braking_simulation(), braking_simulation()
    a, b = FrameLog(), FrameLog()
    plain.add_observer(a)
    recorded.add_observer(b)
    attach_rerun(recorded, str(tmp_path / "run.rrd"), chunk_s=0.3)
    ra, rb = plain.run(), recorded.run()
    assert len(a.frames) == len(b.frames) > 500
    assert a.frames == b.frames  # every field of every frame, events included
    assert (ra.reason, ra.t, ra.x, ra.y, ra.events) == (rb.reason, rb.t, rb.x, rb.y, rb.events)


def test_restart_begins_a_new_recording(tmp_path):
    sim = braking_simulation()
    sink = attach_rerun(sim, str(tmp_path / "practice.rrd"))
    sim.run(max_time=0.5)
    sim.reset()
    sim.run(max_time=0.3)
    sink.close()
    assert [p.name for p in sink.paths] == ["practice.rrd", "practice-2.rrd"]
    first, second = (read_rrd(p) for p in sink.paths)
    t1, _ = first.rows(f"/{E.SPEED}", "Scalars:scalars")
    t2, _ = second.rows(f"/{E.SPEED}", "Scalars:scalars")
    assert (len(t1), len(t2)) == (100, 60)
    assert t2[0] == t1[0]  # the second run starts again at t = dt


def test_a_reset_without_on_start_is_seen_from_the_steps(tmp_path):
    sim = braking_simulation()
    sink = attach_rerun(sim, str(tmp_path / "keys.rrd"), chunk_s=10.0)
    for _ in range(50):
        sim.step()
    sim.reset()
    for _ in range(30):
        sim.step()
    sink.close()
    counts = [len(read_rrd(p).rows(f"/{E.SPEED}", "Scalars:scalars")[0]) for p in sink.paths]
    assert counts == [50, 30]


def test_the_score_card_passed_at_the_end_and_late_infractions(tmp_path):
    from pure_courses.scoring import Infraction, ScoreCard

    card = {
        "completed": False,
        "reason": "quit",
        "status": "quit",
        "score": 81.0,
        "time_s": 0.2,
        "terms": {"route_completion": 0.9, "missed_checkpoint": 0.9},
        "metrics": {"max_speed_mps": 0.0, "braking_time_s": None},
        "infractions": [
            {"kind": "missed_checkpoint", "t": 0.2, "x": 2.2, "y": 3.0, "detail": "gate 0"}
        ],
    }
    score_card = ScoreCard(
        **{k: v for k, v in card.items() if k != "infractions"},
        infractions=[Infraction(**i) for i in card["infractions"]],
    )
    sim = braking_simulation()
    sink = attach_rerun(sim, str(tmp_path / "card.rrd"))
    sim.run(max_time=0.2)
    sink.close(score_card)
    sink.close(score_card)  # once closed, closed
    path = tmp_path / "card.rrd"
    props = read_properties(path)
    assert json.loads(props["score_card"]["json"]) == {
        **card,
        "infractions": [{**card["infractions"][0], "value": 0.0}],
    }
    assert props["score_card"]["score"] == 81.0
    contents = read_rrd(path)
    _, texts = contents.rows(f"/{E.LOG_INFRACTIONS}", "TextLog:text", True)
    assert texts == ["missed_checkpoint at (2.20, 3.00) m — gate 0"]
    assert "| missed_checkpoint |" in contents.static[f"/{E.SCORE_CARD}"]["TextDocument:text"][0]


def test_chunks_are_short_for_viewers_and_long_for_files(tmp_path):
    sim = braking_simulation()
    sink = RerunSink(sim, str(tmp_path / "a.rrd"))
    assert sink.chunk_rows == round(FILE_CHUNK_S * sim.config.control_hz)
    sink.close()
    assert LIVE_CHUNK_S < FILE_CHUNK_S


def test_bad_targets_are_one_line_errors(tmp_path):
    sim = braking_simulation()
    with pytest.raises(PureCoursesError, match=r"directory .* does not exist"):
        attach_rerun(sim, str(tmp_path / "missing" / "x.rrd"))
    with pytest.raises(PureCoursesError, match=r"expected PATH\.rrd, spawn or connect"):
        attach_rerun(sim, "out.txt")
    assert sim.observers == []


def test_connect_to_nothing_fails_at_once(tmp_path):
    import socket

    with socket.socket() as s:  # a free port with nobody listening
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(PureCoursesError, match=f"no Rerun viewer listens at 127.0.0.1:{port}"):
        attach_rerun(braking_simulation(), f"connect={port}")


@pytest.mark.slow
def test_a_run_without_an_end_is_closed_at_exit(tmp_path):
    """A practice window closed mid-run: the interpreter's exit still finishes the file."""
    path = tmp_path / "unfinished.rrd"
    code = (
        "import sys; sys.path.insert(0, sys.argv[2]);"
        "from conftest import braking_simulation;"
        "from pure_courses.telemetry import attach_rerun;"
        "sim = braking_simulation(); attach_rerun(sim, sys.argv[1]);"
        "[sim.step() for _ in range(50)]"
    )
    here = str(Path(__file__).parent)
    subprocess.run([sys.executable, "-c", code, str(path), here], check=True, timeout=120)
    from rerun.chunk import RrdReader

    RrdReader(str(path)).store()  # reads the footer's manifest: the file was finalised
    times, _ = read_rrd(path).rows(f"/{E.SPEED}", "Scalars:scalars")
    assert len(times) == 50


def test_a_sensitivity_change_is_placed_within_half_a_second(tmp_path):
    """Practice keys change the sensitivities mid-run: a file (long chunks) still shows the step
    where it happened, not at the chunk's end."""
    sim = braking_simulation()
    sink = attach_rerun(sim, str(tmp_path / "sens.rrd"))
    keys = sorted(sim.loop.sensitivities())
    before = sim.loop.sensitivities()[keys[0]]
    for _ in range(300):  # 1.5 s
        sim.step()
    sim.loop.set_sensitivities(**{keys[0]: before * 2})
    for _ in range(300):
        sim.step()
    sink.close()
    times, rows = read_rrd(tmp_path / "sens.rrd").rows(f"/{E.SENSITIVITIES}", "Scalars:scalars")
    values = [r[0] for r in rows]
    assert values[0] == before and values[-1] == before * 2
    change = next(i for i, v in enumerate(values) if v != before)
    assert 1.5e9 <= times[change] <= 2.0e9 + 1  # read every 0.5 s
    assert times[change - 1] >= times[change] - 0.5e9 - 1  # the old value up to the sample before
    assert times[-1] == _ns(sim.t)


@pytest.mark.parametrize("chunk_s", [0.3, 1.0])
@pytest.mark.slow
def test_chunks_sent_during_the_run_read_back_the_same(tmp_path, chunk_s):
    """Rows sent in many chunks during the run, or in one at the end, are the same rows."""
    runs = {}
    for label, seconds in (("one", 100.0), ("many", chunk_s)):
        sim = braking_simulation()
        sink = attach_rerun(sim, str(tmp_path / f"{label}.rrd"), chunk_s=seconds)
        sim.run()
        sink.close()
        runs[label] = read_rrd(tmp_path / f"{label}.rrd")
    one, many = runs["one"], runs["many"]
    for c in (one, many):
        c.static.pop("/__properties")
    assert one.static == many.static
    assert set(one.temporal) == set(many.temporal)
    assert f"/{E.TRAIL}" in one.temporal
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


def test_the_sdk_version_property_is_the_installed_packages(recorded_run):
    from importlib import metadata

    import rerun as rr

    version = read_properties(recorded_run.path)["run"]["rerun_version"]
    assert version == metadata.version("rerun-sdk") == rr.__version__


def test_an_unwritable_file_is_a_one_line_error(tmp_path):
    (tmp_path / "taken.rrd").mkdir()  # a directory where the file would go
    sim = braking_simulation()
    with pytest.raises(PureCoursesError, match=r"taken\.rrd: cannot write the recording \("):
        attach_rerun(sim, str(tmp_path / "taken.rrd"))
    assert sim.observers == []


def _blueprint_store(path) -> dict[str, dict]:
    """The blueprint of ``path``: every entity's last values, by entity path."""
    from rerun.chunk import RrdReader

    reader = RrdReader(str(path))
    (store,) = reader.blueprints()
    out: dict[str, dict] = {}
    for chunk in reader.stream(store=store):
        batch = chunk.to_record_batch()
        fields = out.setdefault(chunk.entity_path, {})
        for name in batch.schema.names:
            if ":" in name and not name.startswith("rerun."):
                value = batch.column(name).to_pylist()[-1]
                fields[name] = value[0] if name.startswith("ViewBlueprint:") else value
    return out


def test_the_map_is_framed_on_the_course_and_the_score_card_is_beside_it(recorded_run):
    from pure_courses.telemetry.blueprint import MAP_ASPECT, VIEWER_FOV_Y_DEG

    bp = _blueprint_store(recorded_run.path)
    views = {p[1:]: v for p, v in bp.items() if "ViewBlueprint:class_identifier" in v}
    (map_id,) = [p for p, v in views.items() if v["ViewBlueprint:class_identifier"] == "3D"]
    (card_id,) = [
        p for p, v in views.items() if v["ViewBlueprint:space_origin"] == "/run/score_card"
    ]
    holders = [v for v in bp.values() if card_id in (v.get("ContainerBlueprint:contents") or [])]
    (holder,) = holders  # side by side with the map, in a row (not a tab of a tab container)
    assert holder["ContainerBlueprint:contents"] == [map_id, card_id]
    assert "ContainerBlueprint:col_shares" in holder
    assert "ContainerBlueprint:active_tab" not in holder
    # The eye looks straight down on the centre of everything drawn of the course, from the
    # height at which it just fits the view (at the viewer's field of view).
    strips = recorded_run.contents.static[f"/{E.COURSE}"]["LineStrips3D:strips"]
    xy = np.array([p[:2] for s in strips for p in s])
    (x0, y0), (x1, y1) = xy.min(axis=0), xy.max(axis=0)
    eye = bp[f"/{map_id}/EyeControls3D"]
    (tx, ty, tz), (ex, ey, ez) = (
        eye["EyeControls3D:look_target"][0],
        eye["EyeControls3D:position"][0],
    )
    assert (tx, ty) == pytest.approx(((x0 + x1) / 2, (y0 + y1) / 2), abs=1e-3)
    assert (ex, ey, tz) == pytest.approx((tx, ty, 0.0))
    half_h = ez * math.tan(math.radians(VIEWER_FOV_Y_DEG) / 2)  # visible on the floor
    fill = max((y1 - y0) / 2 / half_h, (x1 - x0) / 2 / (half_h * MAP_ASPECT))
    assert 0.8 <= fill <= 1.0  # the course fills the view, with a margin
    assert eye["EyeControls3D:eye_up"][0] == [0.0, 1.0, 0.0]  # north up


def test_the_map_shows_the_trail_from_the_start_up_to_the_time_cursor(recorded_run):
    """The trail's segments are rows of one entity: the map view shows all rows of it from the
    start to the cursor (a visible time range on that entity), the rest of the map as of the
    cursor."""
    from rerun.chunk import RrdReader

    bp = _blueprint_store(recorded_run.path)
    (map_id,) = [p for p, v in bp.items() if v.get("ViewBlueprint:class_identifier") == "3D"]
    reader = RrdReader(str(recorded_run.path))
    (store,) = reader.blueprints()
    ranges = {}
    for chunk in reader.stream(store=store):
        batch = chunk.to_record_batch()
        if "VisibleTimeRanges:ranges" in batch.schema.names:
            ranges[chunk.entity_path] = batch.column("VisibleTimeRanges:ranges")
    (path,) = ranges  # on one entity only, in the map view
    assert path == f"{map_id}/ViewContents/overrides/{E.TRAIL}/visualizers"
    ((timeline_range,),) = ranges[path].to_pylist()
    assert timeline_range["timeline"] == E.TIMELINE
    bounds = ranges[path].values.field("range")
    start, end = bounds.field("start"), bounds.field("end")
    names = [start.type.field(i).name for i in range(start.type.num_fields)]
    kinds = dict(zip(start.type.type_codes, names, strict=True))  # union code -> variant
    assert kinds[start.type_codes[0].as_py()] == "Infinite"
    assert kinds[end.type_codes[0].as_py()] == "CursorRelative"
    assert timeline_range["range"]["end"] == 0


def test_a_sink_attached_mid_run_starts_the_trail_at_its_first_frame(tmp_path):
    """Attached after 15 steps, the first segment is shorter (from step 16 to 20), the others
    three points: one send of unequal segments, read back the same way."""
    sim = braking_simulation()
    for _ in range(15):
        sim.step()
    log = FrameLog()
    sim.add_observer(log)
    sink = attach_rerun(sim, str(tmp_path / "late.rrd"))
    for _ in range(200):
        sim.step()
    sink.close()
    times, rows = read_rrd(tmp_path / "late.rrd").rows(f"/{E.TRAIL}", "LineStrips3D:strips")
    segments = [np.array(strips[0]) for strips in rows]
    first = log.frames[0]
    assert first.step % 10
    assert [len(s) for s in segments[:3]] == [2, 3, 3]
    assert segments[0][0][:2] == pytest.approx([first.x, first.y], abs=1e-6)
    for a, b in itertools.pairwise(segments):
        np.testing.assert_array_equal(a[-1], b[0])
    assert times[-1] == _ns(log.frames[-1].t)
    assert segments[-1][-1][:2] == pytest.approx([log.frames[-1].x, log.frames[-1].y], abs=1e-6)
