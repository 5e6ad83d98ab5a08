"""Rerun sink: a run's frames to an ``.rrd`` file or a viewer (SPEC.md §11).

:class:`RerunSink` is an observer of :class:`~pure_courses.loop.sim.Simulation`, written on the
documented API of rerun-sdk only. When it is attached it opens its own ``rr.RecordingStream``
(never the global one), saves it to a file (``rec.save``) or streams it to a viewer
(``rec.connect_grpc``), with the default blueprint (:mod:`~pure_courses.telemetry.blueprint`),
and logs, once and static (``rec.log(..., static=True)``), the course
(:mod:`~pure_courses.telemetry.course_static`) and the recording properties
(``rec.send_property``, :mod:`~pure_courses.telemetry.properties`). Each frame's numbers go into
a flat ``array('d')``; every ``chunk_s`` of simulated time the rows are sent as columns
(``rr.send_columns`` with ``rr.TimeColumn`` and the archetypes' ``columns()``: one call per
entity per send, a ``log`` per step would cost ~100 µs each). Short sends for a viewer
(:data:`LIVE_CHUNK_S`) keep it updating live, long ones for a file (:data:`FILE_CHUNK_S`).
The sink only reads frames: it changes nothing in the run.

At the end of the run (``on_end``) the rows left are sent; :meth:`RerunSink.close` then takes
the run's final score card, logs it (a markdown document beside the map, the ``score_card``
property, the infractions only the card knows) and closes the recording (a file gets its
footer). Whoever scores the run calls ``close(card)``; a restart, or the interpreter's exit,
closes a recording without a card.

Entity paths and the timeline are those of :mod:`~pure_courses.telemetry.entities`; times are
the frames' ``t`` rounded to the nanosecond on the ``sim_time`` duration timeline.

Cost: ``benchmarks/bench_telemetry.py``, ``benchmarks/RESULTS.md`` (section Telemetry).

>>> from pure_courses.telemetry import attach_rerun                       # doctest: +SKIP
>>> sink = attach_rerun(sim, "out/run.rrd")                               # doctest: +SKIP
>>> sim.run(); sink.close(keeper.card)                                    # doctest: +SKIP
"""

from __future__ import annotations

import atexit
import functools
import math
import time
import weakref
from array import array
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import rerun as rr

from pure_courses.errors import PureCoursesError
from pure_courses.telemetry import columns as C
from pure_courses.telemetry import entities as E
from pure_courses.telemetry.blueprint import make_blueprint
from pure_courses.telemetry.course_static import log_course
from pure_courses.telemetry.entities import (
    GREEN,
    HEADING_ARROW_M,
    RED,
    RGB,
    Z_DEVICE,
    Z_MARKS,
    Z_PROJECTED,
    Z_TRAIL,
)
from pure_courses.telemetry.eventlog import (
    QUIET_KINDS,
    card_markdown,
    event_text,
    is_infraction,
    late_infractions,
    level,
    mark_color,
)
from pure_courses.telemetry.properties import recording_properties, score_card_properties
from pure_courses.telemetry.viewer import RerunTarget, parse_target, require_viewer, spawn_viewer

__all__ = ["FILE_CHUNK_S", "LIVE_CHUNK_S", "RerunSink", "attach_rerun", "warm_up"]

FILE_CHUNK_S = 30.0  # [s of simulated time] rows per column send, to a file
LIVE_CHUNK_S = 0.5  # [s] ... to a viewer (it updates at least this often in simulated time)
MAP_EVERY = 4  # [steps] between logged poses of the device and projections (50 Hz at 200 Hz)
TRAIL_EVERY = 10  # [steps] between trail points (20 Hz)
SEGMENT_EVERY = 20  # [steps] per trail segment (a row of 3 points; the trail grows at 10 Hz)
SENS_EVERY = 100  # [steps] between reads of the sensitivities (0.5 s)
FLUSH_TIMEOUT_S = 10.0  # [s] wait for a viewer to take the last rows

_NF = len(C.FIELDS)
_STEP, _T, _X, _Y, _PSI = (C.COLUMN[k] for k in ("step", "t", "x", "y", "psi"))

_OPEN: weakref.WeakSet[RerunSink] = weakref.WeakSet()  # recordings not closed yet
_blueprint = functools.lru_cache(maxsize=32)(make_blueprint)  # a batch records a course often


@atexit.register
def _close_open_recordings() -> None:
    """A run that never ended (a window closed, Ctrl-C) still leaves a complete file."""
    for sink in list(_OPEN):
        try:
            sink.close()
        except Exception:  # at exit, one failing sink must not keep the others open
            pass


def _time(stamps_ns: np.ndarray | Sequence[int]) -> rr.TimeColumn:
    """The ``sim_time`` index of rows at ``stamps_ns`` [ns]."""
    ns = np.asarray(stamps_ns, dtype=np.int64).astype("timedelta64[ns]")
    return rr.TimeColumn(E.TIMELINE, duration=ns)


def _scalars(values: np.ndarray) -> Any:
    """``(rows, k)`` values as Scalars rows of ``k`` instances each (one per named series)."""
    n, k = values.shape
    return rr.Scalars.columns(scalars=values).partition(np.full(n, k))


class RerunSink:
    """Observer that records a run to Rerun.

    Parameters
    ----------
    sim : Simulation
        The run to record (the course, rider and scheme are logged at once).
    target : str or RerunTarget
        ``PATH.rrd``, ``spawn`` or ``connect[=ADDR]``
        (:func:`~pure_courses.telemetry.viewer.parse_target`).
    name : str, optional
        Recording name shown in the viewer (default ``course · rider · scheme``).
    chunk_s : float, optional
        Simulated seconds per column send (default :data:`FILE_CHUNK_S` for a file,
        :data:`LIVE_CHUNK_S` for a viewer).

    Notes
    -----
    The end of the run (``on_end``) sends the rows left; :meth:`close` with the run's score card
    finishes the recording. A restart (``on_start`` again, or a frame whose step goes back, as
    after ``sim.reset()``) closes it and begins a new recording; a file target then gets
    ``NAME-2.rrd``, ``NAME-3.rrd``... (:attr:`paths`). Recordings still open when the interpreter
    exits are closed then.
    """

    def __init__(
        self,
        sim: Any,
        target: str | RerunTarget,
        *,
        name: str | None = None,
        chunk_s: float | None = None,
    ):
        self.sim = sim
        self.target = parse_target(target) if isinstance(target, str) else target
        self.name = name
        if chunk_s is None:
            chunk_s = LIVE_CHUNK_S if self.target.live else FILE_CHUNK_S
        self.chunk_rows = max(1, round(chunk_s / sim.config.dt))
        self.paths: list[Path] = []
        self.viewer_pid: int | None = None
        self._rec: rr.RecordingStream | None = None
        self._track_projected = bool(sim.course.projected_obstacles)
        self._run = 0
        self._begin()

    # ------------------------------------------------------------------ observer protocol
    def on_start(self, sim: Any) -> None:
        """A run begins; after earlier frames (a restart) a new recording begins."""
        if self._rec is None or self._seen >= 0:
            self._restart()

    def on_frame(self, f: Any) -> None:
        """Keep the frame's numbers (:data:`~pure_courses.telemetry.columns.FIELDS`) and what
        changed; send the rows when ``chunk_s`` of them are kept."""
        step = f.step
        if step <= self._seen:  # the run was reset, or the recording closed
            self._restart()
        self._seen = step
        pf, pl, target, tau_r, tau_p, tau, m, fw = (
            f.plane_f, f.plane_l, f.target, f.tau_R, f.tau_p, f.tau, f.motors, f.f_wall
        )  # fmt: skip
        # fmt: off
        self._buf.extend((
            step, f.t, f.x, f.y, f.psi, f.speed, f.speed_cmd, f.psi_dot, f.twist, f.clearance,
            pf[1], pf[2], pl[1], pl[2], target[0], target[1], target[2],
            tau_r[0], tau_r[1], tau_p[0], tau_p[1], tau[0], tau[1], tau[2],
            m[0], m[1], m[2], fw[0], fw[1],
        ))
        # fmt: on
        if f.events:
            self._events.extend(f.events)
        red = f.indicator_red
        if red != self._red:
            self._red_changes.append((f.t, red))
            self._red = red
        if self._track_projected:
            self._projected_last = f.projected
            if step % MAP_EVERY == 0:
                self._projected.append(f.projected)
        if step >= self._sens_next:
            self._sens_next = step + SENS_EVERY
            self._sample_sensitivities(C.ns(f.t))
        if len(self._buf) >= self._buf_full:
            self._flush()

    def on_end(self, sim: Any, result: Any) -> None:
        """Send the rows left and close the trail; the recording waits for :meth:`close`."""
        if self._rec is not None:
            self._finish_rows()

    # ------------------------------------------------------------------ public
    @property
    def recording(self) -> rr.RecordingStream | None:
        """The open recording stream (``None`` once closed)."""
        return self._rec

    def close(self, score_card: Any = None) -> None:
        """Log ``score_card`` (the run's :class:`~pure_courses.scoring.ScoreCard`, if any), send
        what is left and close the recording (idempotent; a file gets its footer).

        Raises :class:`~pure_courses.errors.PureCoursesError` when a viewer does not take the
        last rows within :data:`FLUSH_TIMEOUT_S`."""
        rec = self._rec
        if rec is None:
            return
        try:
            self._finish_rows()
            if score_card is not None:
                self._log_score_card(score_card.to_dict())
        finally:
            self._rec = None
            self._seen = math.inf  # a frame after the close begins a new recording
            _OPEN.discard(self)
            try:
                if self.target.live:  # a viewer gets at most FLUSH_TIMEOUT_S to take the rows
                    rec.flush(timeout_sec=FLUSH_TIMEOUT_S)
            except RuntimeError:  # the SDK's "connection severed" or "Flush timed out"
                raise PureCoursesError(
                    f"--rerun {self.target.kind}: the Rerun viewer did not take the last rows "
                    f"(closed, or not within {FLUSH_TIMEOUT_S:g} s); use --rerun PATH.rrd and "
                    "open the file later"
                ) from None
            finally:
                rec.disconnect()  # a file: everything written, then the footer

    def __enter__(self) -> RerunSink:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ recording lifecycle
    def _restart(self) -> None:
        self.close()
        self._run += 1
        self._begin()

    def _file_path(self) -> Path:
        path = self.target.path
        assert path is not None
        if self._run == 0:
            return path
        return path.with_name(f"{path.stem}-{self._run + 1}{path.suffix}")

    def _begin(self) -> None:
        sim, t = self.sim, self.target
        # Its own stream, not the global one; name and start time sent below (one place).
        rec = rr.RecordingStream(E.APP_ID, send_properties=False)
        start_ns = time.time_ns()
        if t.kind == "file":
            path = self._file_path()
            try:
                rec.save(path)
            except RuntimeError as err:  # the SDK: "Failed to create file: ..."
                reason = str(err).split(": ", 1)[-1].split(", path:")[0]
                raise PureCoursesError(f"{path}: cannot write the recording ({reason})") from None
            self.paths.append(path)
        else:
            if t.kind == "spawn" and self._run == 0:
                self.viewer_pid = spawn_viewer(t.port)
            else:
                require_viewer(t.url)
            rec.connect_grpc(t.url)
        # What ``default_blueprint=`` of save / connect_grpc sends, once the sink is there.
        rec.send_blueprint(_blueprint(sim.course), make_active=False, make_default=True)
        self._rec = rec
        _OPEN.add(self)
        name = self.name or f"{sim.course.name} · {sim.profile.name} · {sim.loop.scheme_name}"
        rec.send_recording_start_time_nanos(start_ns)
        rec.send_recording_name(name if self._run == 0 else f"{name} · run {self._run + 1}")
        for prop, fields in recording_properties(sim).items():
            rec.send_property(prop, rr.AnyValues(**fields))
        self._sens_keys = tuple(sorted(sim.loop.sensitivities()))
        radius = float(sim.loop.params.footprint_radius_m)
        log_course(rec, sim.course, radius, self._sens_keys)
        # What the frames fill, and the state of what is sent at changes only.
        self._seen = -1.0  # step of the last frame (inf once the recording is closed)
        self._buf = array("d")
        self._buf_full = self.chunk_rows * _NF
        self._events: list[Any] = []
        self._red = tuple(False for _ in sim.course.indicators)
        self._red_changes: list[tuple[float, tuple[bool, ...]]] = []
        self._projected: list[Any] = []  # projected obstacles every MAP_EVERY steps
        self._projected_last: Any = None  # ... and in the last frame
        self._sens_next = 0.0 if self._sens_keys else math.inf  # step of the next sample
        self._sens_rows: list[tuple[int, list[float]]] = []  # (ns, values) not sent yet
        self._sens_last: tuple[int, list[float]] | None = None  # the last sample
        self._last_pose: tuple[int, float, float] | None = None  # (ns, x, y) of the last row
        self._open = np.empty((0, 3))  # trail points [x, y, z] since the last segment's end
        self._marks: list[tuple[float, float, RGB, str]] = []
        self._color_state: list[bool | None] = [None] * len(self._red)  # as last logged
        self._send_indicator_colors([(0.0, self._red)])
        self._ended = False

    # ------------------------------------------------------------------ sends
    def _columns(self, entity: str, stamps_ns: Any, columns: Any) -> None:
        """Send ``columns`` at ``stamps_ns`` [ns] (or at a ``rr.TimeColumn`` made of them)."""
        assert self._rec is not None
        index = stamps_ns if isinstance(stamps_ns, rr.TimeColumn) else _time(stamps_ns)
        self._rec.send_columns(entity, indexes=[index], columns=columns)

    def _finish_rows(self) -> None:
        """The end of a run: every row kept, the trail closed, the sensitivities."""
        if self._ended:
            return
        self._ended = True
        self._flush()
        self._close_trail()
        self._send_sensitivities()

    def _flush(self) -> None:
        """Send every kept row, as columns: one ``send_columns`` per entity."""
        buf, events, red_changes, projected = (
            self._buf, self._events, self._red_changes, self._projected
        )  # fmt: skip
        self._buf, self._events, self._red_changes, self._projected = array("d"), [], [], []
        if not buf or self._rec is None:
            return
        a = np.frombuffer(buf, dtype=np.float64).reshape(-1, _NF)
        n = len(a)
        ns = np.rint(a[:, _T] * 1e9).astype(np.int64)
        every_step = _time(ns)  # one index for every per-step series
        for s in C.SERIES:
            self._columns(s.path, every_step, _scalars(a[:, s.index] * s.scale))
        limit = float(self.sim.loop.wheels.limit_nm)
        motors = np.empty((n, 5))
        motors[:, :3] = a[:, C.MOTORS.index]
        motors[:, 3], motors[:, 4] = limit, -limit
        self._columns(C.MOTORS.path, every_step, _scalars(motors))
        steps = a[:, _STEP].astype(np.int64)
        self._send_map(a, steps, ns, projected)
        self._trail(steps, ns, a[:, _X], a[:, _Y])
        if self._sens_keys:
            self._sample_sensitivities(int(ns[-1]), end=True)
        if events:
            self._log_events(events)
        if red_changes:
            self._send_indicator_colors(red_changes)
        self._last_pose = (int(ns[-1]), float(a[-1, _X]), float(a[-1, _Y]))

    def _send_map(
        self, a: np.ndarray, steps: np.ndarray, ns: np.ndarray, projected: list[Any]
    ) -> None:
        """Footprint, heading, clearance and projected obstacles every MAP_EVERY steps, and the
        send's last pose (so the run's final position is in)."""
        on_grid = steps % MAP_EVERY == 0
        k = np.flatnonzero(on_grid)
        if not on_grid[-1]:
            k = np.append(k, len(a) - 1)
        t = ns[k]
        xyz = np.column_stack([a[k, _X], a[k, _Y], np.full(len(k), Z_DEVICE)])
        psi = a[k, _PSI]
        arrow = HEADING_ARROW_M * np.column_stack([np.cos(psi), np.sin(psi), np.zeros(len(k))])
        self._columns(
            E.DEVICE,
            t,
            [
                *rr.Ellipsoids3D.columns(centers=xyz),
                *rr.Arrows3D.columns(origins=xyz, vectors=arrow),
            ],
        )
        self._columns(C.CLEARANCE.path, t, rr.Scalars.columns(scalars=a[k, C.COLUMN["clearance"]]))
        if not self._track_projected:
            return
        positions = projected + ([] if on_grid[-1] else [self._projected_last])
        p = np.array(positions, dtype=np.float64)  # (rows, obstacle, 2)
        for i, ob in enumerate(self.sim.course.projected_obstacles):
            centers = np.column_stack([p[:, i], np.full(len(p), Z_PROJECTED)])
            shape = rr.Ellipsoids3D if ob.shape == "circle" else rr.Boxes3D
            self._columns(E.projected_entity(i), t, shape.columns(centers=centers))

    def _trail(self, steps: np.ndarray, ns: np.ndarray, x: np.ndarray, y: np.ndarray) -> None:
        """Trail points every TRAIL_EVERY steps, sent as segments: a row every SEGMENT_EVERY
        steps holds the strip from the previous row's last point (the first: from the first
        frame) to this point; the blueprint shows every row up to the time cursor."""
        j = np.flatnonzero(steps % TRAIL_EVERY == 0)
        if not len(self._open) and steps[0] % TRAIL_EVERY:
            j = np.concatenate([[0], j])  # the trail begins where the recording does
        if not j.size:
            return
        new = np.column_stack([x[j], y[j], np.full(j.size, Z_TRAIL)])
        points = np.concatenate([self._open, new])
        base, start, rows, segments = len(self._open), 0, [], []
        for q in np.flatnonzero(steps[j] % SEGMENT_EVERY == 0):
            end = base + int(q) + 1  # points[start:end] is the segment up to this sample
            if end - start > 1:
                segments.append(points[start:end])
                rows.append(int(ns[j[q]]))
                start = end - 1  # the next segment starts where this one ends
        self._open = points[start:]
        self._send_segments(rows, segments)

    def _send_segments(self, rows: list[int], segments: list[np.ndarray]) -> None:
        if not rows:
            return
        # Segments of one length (the usual case) go as one (rows, points, 3) array: the SDK
        # converts that at once, a list strip by strip.
        same = len({len(s) for s in segments}) == 1
        strips = np.stack(segments) if same else segments
        self._columns(E.TRAIL, rows, rr.LineStrips3D.columns(strips=strips))

    def _close_trail(self) -> None:
        """At the end: the last segment, up to the final position."""
        if self._last_pose is None:
            return
        t_ns, x, y = self._last_pose
        end = np.array([[x, y, Z_TRAIL]])
        points = (
            self._open
            if len(self._open) and (self._open[-1] == end[0]).all()
            else np.concatenate([self._open, end])
        )
        if len(points) > 1:
            self._send_segments([t_ns], [points])
        self._open = end

    def _sample_sensitivities(self, t_ns: int, end: bool = False) -> None:
        """The scheme's sensitivities (they change seldom: practice keys), read every
        :data:`SENS_EVERY` steps: a row where they change (with the old values at the sample
        before, so the plot steps), and at the end of each send; a viewer gets them with each
        send, a file with the last."""
        sens = self.sim.loop.sensitivities()
        row = [float(sens.get(k, math.nan)) for k in self._sens_keys]
        rows, last = self._sens_rows, self._sens_last
        if last is None:
            rows.append((t_ns, row))
        elif row != last[1]:
            if not rows or rows[-1][0] < last[0]:
                rows.append(last)
            rows.append((t_ns, row))
        elif end and (not rows or rows[-1][0] < t_ns):
            rows.append((t_ns, row))
        self._sens_last = (t_ns, row)
        if end and self.target.live:
            self._send_sensitivities()

    def _send_sensitivities(self) -> None:
        rows, self._sens_rows = self._sens_rows, []
        if rows and self._rec is not None:
            values = np.array([r for _, r in rows], dtype=np.float64)
            self._columns(E.SENSITIVITIES, [t for t, _ in rows], _scalars(values))

    def _log_events(self, events: Sequence[Any]) -> None:
        infractions = [e for e in events if is_infraction(e.kind)]
        others = [e for e in events if not is_infraction(e.kind)]
        for entity, group in ((E.LOG_INFRACTIONS, infractions), (E.LOG_EVENTS, others)):
            if group:
                self._columns(
                    entity,
                    [C.ns(e.t) for e in group],
                    rr.TextLog.columns(
                        text=[event_text(e) for e in group], level=[level(e.kind) for e in group]
                    ),
                )
        marked = [e for e in events if e.kind not in QUIET_KINDS]
        if not marked:
            return
        rows, lengths = [], []
        for e in marked:
            self._marks.append((e.x, e.y, mark_color(e.kind), e.kind))
            rows.append(C.ns(e.t))
            lengths.append(len(self._marks))
        marks = [m for n in lengths for m in self._marks[:n]]  # row r: every mark up to event r
        columns = rr.Points3D.columns(
            positions=C.xyz([(m[0], m[1]) for m in marks], Z_MARKS),
            colors=[m[2] for m in marks],
            labels=[m[3] for m in marks],
        ).partition(lengths)
        self._columns(E.EVENT_MARKS, rows, columns)

    def _send_indicator_colors(self, changes: list[tuple[float, tuple[bool, ...]]]) -> None:
        """A colour row where an indicator's state changes (``changes`` are ``(t [s],
        states)``)."""
        for i, shown in enumerate(self._color_state):
            rows = []
            for t, state in changes:
                if state[i] != shown:
                    shown = state[i]
                    rows.append((C.ns(t), shown))
            self._color_state[i] = shown
            if rows:
                colors = [RED if red else GREEN for _, red in rows]
                self._columns(
                    E.indicator_entity(i),
                    [n for n, _ in rows],
                    rr.Ellipsoids3D.columns(colors=colors),
                )

    # ------------------------------------------------------------------ the end
    def _log_score_card(self, card: dict[str, Any]) -> None:
        assert self._rec is not None
        self._rec.send_property("score_card", rr.AnyValues(**score_card_properties(card)))
        self._rec.log(
            E.SCORE_CARD,
            rr.TextDocument(card_markdown(card), media_type=rr.MediaType.MARKDOWN),
            static=True,
        )
        # Infractions only the card knows (missed checkpoints) join the log and the map.
        late = late_infractions(card)
        if late:
            self._log_events(late)


def attach_rerun(
    sim: Any,
    target: str | RerunTarget,
    *,
    name: str | None = None,
    chunk_s: float | None = None,
) -> RerunSink:
    """Record ``sim`` to ``target`` (``PATH.rrd``, ``spawn`` or ``connect[=ADDR]``).

    Creates a :class:`RerunSink`, registers it with ``sim.add_observer`` and returns it; call
    its :meth:`~RerunSink.close` with the score card after the run.

    Parameters
    ----------
    sim : Simulation
        The run to record.
    target : str or RerunTarget
        Where to: see :func:`~pure_courses.telemetry.viewer.parse_target`.
    name : str, optional
        Recording name (default ``course · rider · scheme``).
    chunk_s : float, optional
        Simulated seconds per column send (default by target).

    Returns
    -------
    RerunSink

    Raises
    ------
    PureCoursesError
        A malformed target, a file that cannot be written, no viewer listening at a
        ``connect`` address, or a viewer that could not be started.
    """
    sink = RerunSink(sim, target, name=name, chunk_s=chunk_s)
    sim.add_observer(sink)
    return sink


def warm_up() -> None:
    """Pay the SDK's first-use cost in this process (a recording in memory with a blueprint,
    a static log and a column send): ``batch`` calls it once before its workers fork, so each
    run's recording costs only itself."""
    from pure_courses.course import load_course
    from pure_courses.paths import courses_dir

    rec = rr.RecordingStream(E.APP_ID, send_properties=False)
    rec.memory_recording()
    course = load_course(courses_dir() / "braking.yaml")
    rec.send_blueprint(_blueprint(course), make_active=False, make_default=True)
    log_course(rec, course, 0.2, ())
    rec.send_columns(
        E.SPEED, indexes=[_time([0, 5_000_000])], columns=rr.Scalars.columns(scalars=[0.0, 0.0])
    )
    rec.disconnect()
