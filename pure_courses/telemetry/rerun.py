"""Rerun sink: a run's frames to an ``.rrd`` file or a viewer (SPEC.md §11).

:class:`RerunSink` is an observer of :class:`~pure_courses.sim.Simulation`. When it is attached it
opens a recording (:mod:`~pure_courses.telemetry.sdk`: the SDK's native module, no ``import
rerun``) with the default blueprint (:mod:`~pure_courses.telemetry.blueprint`) and logs, once and
static, the course, the recording properties (:mod:`~pure_courses.telemetry.properties`) and the
series styles; the blueprint and the static course are built once and kept on disk as native
chunks (:mod:`~pure_courses.telemetry.prebuilt`). During the run it keeps each frame's numbers,
not the frame (:class:`~pure_courses.telemetry.framerows.FrameRows`, compiled with the hot
path), and every ``chunk_s`` of simulated time sends the buffered rows as columns: a native chunk
per entity, with Arrow arrays built from numpy (:mod:`~pure_courses.telemetry.columns`), all of a
send's chunks handed to the SDK in one call (a ``log`` per step costs ~100 µs and would dominate
a run). Short chunks for a viewer (:data:`LIVE_CHUNK_S`) keep it updating live, long ones for a
file (:data:`FILE_CHUNK_S`: every chunk costs the SDK the same per entity, whatever its rows). At
the end it logs the score card and closes the recording (a file gets its footer). The sink only
reads frames: it changes nothing in the run.

Entity paths and the timeline are those of :mod:`~pure_courses.telemetry.entities`; times are
the frames' ``t`` rounded to the nanosecond on the ``sim_time`` duration timeline.

Cost: ``benchmarks/bench_telemetry.py``, ``benchmarks/RESULTS.md`` (section Telemetry).

>>> from pure_courses.telemetry import attach_rerun                       # doctest: +SKIP
>>> sink = attach_rerun(sim, "out/run.rrd")                               # doctest: +SKIP
>>> sim.run()                                                             # doctest: +SKIP
"""

from __future__ import annotations

import atexit
import math
import time
import uuid
import weakref
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import rerun_bindings as bindings

from pure_courses.telemetry import columns as C
from pure_courses.telemetry import entities as E
from pure_courses.telemetry.entities import (
    GREEN,
    HEADING_ARROW_M,
    RED,
    RGB,
    TRAIL_COLOR,
    TRAIL_RADIUS_M,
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
from pure_courses.telemetry.framerows import FrameRows
from pure_courses.telemetry.prebuilt import (
    blueprint_chunks,
    chunks_of,
    course_chunks,
    property_chunks,
)
from pure_courses.telemetry.properties import recording_properties, score_card_properties
from pure_courses.telemetry.sdk import Recording
from pure_courses.telemetry.viewer import RerunTarget, parse_target, require_viewer, spawn_viewer

__all__ = ["FILE_CHUNK_S", "LIVE_CHUNK_S", "RerunSink", "attach_rerun"]

FILE_CHUNK_S = 30.0  # [s of simulated time] rows per column send, to a file
LIVE_CHUNK_S = 0.5  # [s] ... to a viewer (it updates at least this often in simulated time)
MAP_EVERY = 4  # [steps] between logged poses of the device and projections (50 Hz at 200 Hz)
TRAIL_EVERY = 10  # [steps] between trail points (20 Hz)
RECENT_EVERY = 20  # [steps] between updates of the open trail piece (10 Hz)
PIECE_STEPS = 1000  # [steps] per closed trail piece (5 s): one entity (a chunk) each
SENS_EVERY = 100  # [steps] between reads of the sensitivities (0.5 s)
FLUSH_TIMEOUT_S = 10.0  # [s] wait for a viewer to take the last rows

ScoreCardSource = dict[str, Any] | Callable[[], Any] | Any

_STEP, _T, _X, _Y, _PSI = (C.COLUMN[k] for k in ("step", "t", "x", "y", "psi"))

_PIECE_STYLE = {  # a closed trail piece's colour and width, sent with its strip
    C.STRIP_COLORS: C.colors([TRAIL_COLOR]),
    C.STRIP_RADII: C.partition(C.floats([TRAIL_RADIUS_M]), [1]),
}

_OPEN: weakref.WeakSet[RerunSink] = weakref.WeakSet()  # recordings not closed yet


@atexit.register
def _close_open_recordings() -> None:
    """A run that never ended (a window closed, Ctrl-C) still leaves a complete file."""
    for sink in list(_OPEN):
        try:
            sink.close()
        except Exception:  # at exit, one failing sink must not keep the others open
            pass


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
    score_card : dict, object with ``to_dict()``, or callable returning one, optional
        The run's score card, read when the sink closes. Without it, the first observer of
        ``sim`` with a ready ``card`` (a :class:`~pure_courses.scoring.ScoreKeeper` attached
        before this sink) is used; :meth:`set_score_card` sets it any time before the sink closes.

    Notes
    -----
    The sink closes its recording at the end of the run (``on_end``). A restart (``on_start``
    again, or a frame whose step goes back, as after ``sim.reset()``) closes it and begins a new
    recording; a file target then gets ``NAME-2.rrd``, ``NAME-3.rrd``... (:attr:`paths`). When a
    run has no end (a window closed), call :meth:`close`; recordings still open when the
    interpreter exits are closed then.
    """

    def __init__(
        self,
        sim: Any,
        target: str | RerunTarget,
        *,
        name: str | None = None,
        chunk_s: float | None = None,
        score_card: ScoreCardSource | None = None,
    ):
        self.sim = sim
        self.target = parse_target(target) if isinstance(target, str) else target
        self.name = name
        if chunk_s is None:
            chunk_s = LIVE_CHUNK_S if self.target.live else FILE_CHUNK_S
        self.chunk_rows = max(1, round(chunk_s / sim.config.dt))
        self._frames = FrameRows(self, self.chunk_rows, MAP_EVERY, SENS_EVERY)
        self.on_frame = self._frames.on_frame  # what the loop calls: no Python frame between
        self._score_card: ScoreCardSource | None = score_card
        self.paths: list[Path] = []
        self.viewer_pid: int | None = None
        self._rec: Recording | None = None
        self._track_projected = bool(sim.course.projected_obstacles)
        self._run = 0
        self._begin()

    # ------------------------------------------------------------------ observer protocol
    def on_start(self, sim: Any) -> None:
        """A run begins; after earlier frames (a restart) a new recording begins."""
        if self._rec is None or self._frames.seen >= 0:
            self._restart()

    def on_frame(self, frame: Any) -> None:
        """Keep the frame's numbers (not the frame); send the chunk when it is
        full (:meth:`FrameRows.on_frame <pure_courses.telemetry.framerows.FrameRows.on_frame>`,
        which the loop calls directly). Keeping the frames themselves and reading them in bulk at
        the send costs the loop more than it saves here: ~2000 live frames per chunk keep the
        allocator from reusing the memory of the last step's frame, and every step of the loop
        then runs on cold memory (slalom: +25 ms of the interpreter's CPU in the loop, measured)."""
        self._frames.on_frame(frame)

    def on_end(self, sim: Any, result: Any) -> None:
        """Send what is left and the score card; close the recording."""
        self.close()

    # ------------------------------------------------------------------ public
    @property
    def recording(self) -> Recording | None:
        """The open recording stream (``None`` once closed)."""
        return self._rec

    def set_score_card(self, card: ScoreCardSource | None) -> None:
        """Set the score card (a dict, an object with ``to_dict()``, or a callable returning one)."""
        self._score_card = card

    set_score_source = set_score_card  # the name the run command looks for

    def close(self) -> None:
        """Send the buffered rows and the score card, then close the recording (idempotent)."""
        if self._rec is None:
            return
        rec = self._rec
        try:
            self._flush()
            self._close_trail()
            self._send_sensitivities()
            self._submit()
            card = self._resolve_score_card()
            if card is not None:
                self._log_score_card(card)
                self._submit()  # late infractions
        finally:
            self._rec = None
            self._frames.close()  # a frame after the close begins a new recording
            _OPEN.discard(self)
            try:
                if self.target.live:  # a viewer gets at most FLUSH_TIMEOUT_S to take the rows
                    rec.flush(timeout_sec=FLUSH_TIMEOUT_S)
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
        # No default properties: the start time goes with the name (one chunk, not two).
        rec = Recording(E.APP_ID, uuid.uuid4())
        start_ns = time.time_ns()
        if t.kind == "file":
            path = self._file_path()
            rec.save(path)
            self.paths.append(path)
        else:
            if t.kind == "spawn" and self._run == 0:
                self.viewer_pid = spawn_viewer(t.port)
            else:
                require_viewer(t.url)
            rec.connect_grpc(t.url)
        # What ``default_blueprint=`` of save/connect_grpc does (the app's default blueprint, not
        # the active one), without waiting for the sink to take the blueprint.
        rec.send_blueprint(blueprint_chunks(sim.course), make_default=True)
        self._rec = rec
        _OPEN.add(self)
        self._sens_keys = tuple(sorted(sim.loop.sensitivities()))
        red = tuple(False for _ in sim.course.indicators)
        self._frames.begin(red, self._track_projected, bool(self._sens_keys))
        self._pending: list[Any] = []  # native chunks not handed to the SDK yet
        self._sens_rows: list[tuple[int, list[float]]] = []  # (ns, values) not sent yet
        self._sens_last: tuple[int, list[float]] | None = None  # the last sample
        self._last_pose: tuple[int, float, float] | None = None  # (ns, x, y) of the last row sent
        self._piece = 0
        self._open = np.empty((0, 3))  # points [x, y, z] of the open trail piece
        self._marks: list[tuple[float, float, RGB, str]] = []
        name = self.name or f"{sim.course.name} · {sim.profile.name} · {sim.loop.scheme_name}"
        rec.send_recording_start_time_nanos(start_ns)
        rec.send_recording_name(name if self._run == 0 else f"{name} · run {self._run + 1}")
        # The properties and the static course (prebuilt once per course), in one call.
        radius = float(sim.loop.params.footprint_radius_m)
        static = course_chunks(sim.course, radius, self._sens_keys)
        self._color_state: list[bool | None] = [None] * len(red)  # as last logged
        self._send_indicator_colors([(0.0, red)])
        rec.send_chunks([*property_chunks(recording_properties(sim)), *static, *self._pending])
        self._pending = []

    # ------------------------------------------------------------------ chunks
    def _send(self, entity: str, times: C.Array, components: dict[Any, C.Array]) -> None:
        """One chunk of ``entity``: rows at ``times`` (``sim_time``), ``{descriptor: column}``
        (what ``send_columns`` sends, without its per-call conversion); handed to the SDK with
        the others of its send (:meth:`_submit`)."""
        self._pending.append(
            bindings.ChunkInternal.from_columns(entity, {E.TIMELINE: times}, components)
        )

    def _submit(self) -> None:
        """Hand the chunks of this send to the SDK, in one call."""
        if self._pending and self._rec is not None:
            self._rec.send_chunks(self._pending)
        self._pending = []

    def _flush(self) -> None:
        """Send the chunk: every buffered row, as columns, a native chunk per entity."""
        a, events, red_changes, projected = self._frames.take()
        if not len(a) or self._rec is None:
            return
        ns = np.rint(a[:, _T] * 1e9).astype(np.int64)
        times = C.times(ns)
        for s in C.SERIES:
            self._send(s.path, times, {C.SCALARS: C.scalars(a[:, s.index] * s.scale)})
        limit = float(self.sim.loop.wheels.limit_nm)
        motors = np.empty((len(a), 5))
        motors[:, :3] = a[:, C.MOTORS.index]
        motors[:, 3], motors[:, 4] = limit, -limit
        self._send(C.MOTORS.path, times, {C.SCALARS: C.scalars(motors)})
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
        self._submit()

    def _send_map(
        self, a: np.ndarray, steps: np.ndarray, ns: np.ndarray, projected: list[Any]
    ) -> None:
        """Footprint, heading, clearance and projected obstacles every MAP_EVERY steps, and the
        chunk's last pose (so the run's final position is in)."""
        on_grid = steps % MAP_EVERY == 0
        k = np.flatnonzero(on_grid)
        if not on_grid[-1]:
            k = np.append(k, len(a) - 1)
        times = C.times(ns[k])
        xyz = np.column_stack([a[k, _X], a[k, _Y], np.full(len(k), Z_DEVICE)])
        centers = C.vec3s(xyz)
        psi = a[k, _PSI]
        arrow = HEADING_ARROW_M * np.column_stack([np.cos(psi), np.sin(psi), np.zeros(len(k))])
        device = {C.ELLIPSOID_CENTERS: centers, C.ARROW_ORIGINS: centers}
        self._send(E.DEVICE, times, {**device, C.ARROW_VECTORS: C.vec3s(arrow)})
        clearance = C.CLEARANCE
        self._send(clearance.path, times, {C.SCALARS: C.scalars(a[np.ix_(k, clearance.index)])})
        if not self._track_projected:
            return
        positions = projected + ([] if on_grid[-1] else [self._frames.projected_last])
        p = np.array(positions, dtype=np.float64)  # (rows, obstacle, 2)
        for i, ob in enumerate(self.sim.course.projected_obstacles):
            xyz = np.column_stack([p[:, i], np.full(len(p), Z_PROJECTED)])
            desc = C.ELLIPSOID_CENTERS if ob.shape == "circle" else C.BOX_CENTERS
            self._send(E.projected_entity(i), times, {desc: C.vec3s(xyz)})

    def _trail(self, steps: np.ndarray, ns: np.ndarray, x: np.ndarray, y: np.ndarray) -> None:
        """Trail points every TRAIL_EVERY steps; a closed piece (an entity of its own) every
        PIECE_STEPS; the open piece, from the last closed one to the device, every RECENT_EVERY."""
        j = np.flatnonzero(steps % TRAIL_EVERY == 0)
        if not j.size:
            return
        new = np.column_stack([x[j], y[j], np.full(j.size, Z_TRAIL)])
        points = np.concatenate([self._open, new])
        sample_steps, sample_ns, base = steps[j], ns[j], len(self._open)
        start, rows, ranges = 0, [], []
        for q in np.flatnonzero(sample_steps % RECENT_EVERY == 0):
            end = base + int(q) + 1  # points[start:end] is the open piece up to this sample
            if sample_steps[q] % PIECE_STEPS == 0 and end - start > 1:
                self._send_piece(points[start:end], int(sample_ns[q]))
                start = end - 1  # the next piece starts where this one ends
            rows.append(int(sample_ns[q]))
            ranges.append((start, end))
        self._open = points[start:]
        if rows:
            self._send(E.TRAIL_RECENT, C.times(rows), {C.STRIPS: C.strips(points, ranges)})

    def _send_piece(self, points: np.ndarray, t_ns: int) -> None:
        strip = {C.STRIPS: C.strips(points, [(0, len(points))]), **_PIECE_STYLE}
        self._send(E.trail_piece_entity(self._piece), C.times([t_ns]), strip)
        self._piece += 1

    def _close_trail(self) -> None:
        """At the end: the open piece up to the final position becomes a closed piece."""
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
            self._send_piece(points, t_ns)
            self._send(E.TRAIL_RECENT, C.times([t_ns]), {C.STRIPS: C.strips(end, [(0, 1)])})
        self._open = end

    def _sample_sensitivities(self, t_ns: int, end: bool = False) -> None:
        """The scheme's sensitivities (they change seldom: practice keys), read every
        :data:`SENS_EVERY` steps: a row where they change (with the old values at the sample
        before, so the plot steps), and at the end of each chunk; a viewer gets them with each
        chunk, a file with the last (one chunk, not one per send)."""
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
        if rows:
            values = np.array([r for _, r in rows], dtype=np.float64)
            self._send(
                E.SENSITIVITIES, C.times([t for t, _ in rows]), {C.SCALARS: C.scalars(values)}
            )

    def _log_events(self, events: Sequence[Any]) -> None:
        infractions = [e for e in events if is_infraction(e.kind)]
        others = [e for e in events if not is_infraction(e.kind)]
        for entity, group in ((E.LOG_INFRACTIONS, infractions), (E.LOG_EVENTS, others)):
            if group:
                self._send(
                    entity,
                    C.times([C.ns(e.t) for e in group]),
                    {
                        C.TEXT: C.texts([event_text(e) for e in group]),
                        C.LEVEL: C.texts([level(e.kind) for e in group]),
                    },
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
        positions = C.xyz([(m[0], m[1]) for m in marks], Z_MARKS)
        self._send(
            E.EVENT_MARKS,
            C.times(rows),
            {
                C.POINT_POSITIONS: C.partition(C.vec3(positions), lengths),
                C.POINT_COLORS: C.partition(C.color_values([m[2] for m in marks]), lengths),
                C.POINT_LABELS: C.partition(C.strings([m[3] for m in marks]), lengths),
            },
        )

    def _send_indicator_colors(self, changes: list[tuple[float, tuple[bool, ...]]]) -> None:
        for chunk in self._indicator_colors(changes):
            self._send(*chunk)

    def _indicator_colors(self, changes: list[tuple[float, tuple[bool, ...]]]) -> list[tuple]:
        """A colour row where an indicator's state changes (``changes`` are ``(t [s], states)``):
        the chunks ``(entity, times, components)`` to send."""
        chunks = []
        for i, shown in enumerate(self._color_state):
            rows = []
            for t, state in changes:
                if state[i] != shown:
                    shown = state[i]
                    rows.append((C.ns(t), shown))
            self._color_state[i] = shown
            if rows:
                chunks.append(
                    (
                        E.indicator_entity(i),
                        C.times([n for n, _ in rows]),
                        {C.ELLIPSOID_COLORS: C.colors([RED if red else GREEN for _, red in rows])},
                    )
                )
        return chunks

    # ------------------------------------------------------------------ the end
    def _resolve_score_card(self) -> dict[str, Any] | None:
        card = self._score_card
        if callable(card) and not hasattr(card, "to_dict"):
            card = card()
        if card is None:
            for ob in self.sim.observers:
                ready = getattr(ob, "card", None)
                if ready is not None and hasattr(ready, "to_dict"):
                    card = ready
                    break
        if card is not None and hasattr(card, "to_dict"):
            card = card.to_dict()
        return card

    def _log_score_card(self, card: dict[str, Any]) -> None:
        assert self._rec is not None
        doc = {
            C.DOCUMENT_TEXT: C.texts([card_markdown(card)]),  # one row each
            C.DOCUMENT_MEDIA_TYPE: C.texts(["text/markdown"]),
        }
        chunks = property_chunks({"score_card": score_card_properties(card)})
        self._rec.send_chunks([*chunks, *chunks_of([(E.SCORE_CARD, doc, True)])])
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
    score_card: ScoreCardSource | None = None,
) -> RerunSink:
    """Record ``sim`` to ``target`` (``PATH.rrd``, ``spawn`` or ``connect[=ADDR]``).

    Creates a :class:`RerunSink`, registers it with ``sim.add_observer`` and returns it. Attach it
    after the score keeper, or pass ``score_card``, for the card to be in the recording.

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
    score_card : optional
        See :class:`RerunSink`.

    Returns
    -------
    RerunSink

    Raises
    ------
    PureCoursesError
        A malformed target, a missing directory, or a viewer that could not be started.
    """
    sink = RerunSink(sim, target, name=name, chunk_s=chunk_s, score_card=score_card)
    sim.add_observer(sink)
    return sink
