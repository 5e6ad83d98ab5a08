# cython: boundscheck=False, wraparound=False
"""The Rerun sink's work at every frame: keep the frame's numbers, note what changed.

:class:`FrameRows` is what :class:`~pure_courses.telemetry.rerun.RerunSink` registers as its
``on_frame``: it runs at the control rate, so it is part of the compiled hot path (``setup.py``
compiles this module from this source; ``framerows.pxd`` types its attributes) and imports
nothing of Rerun. It keeps each frame's numbers (:data:`FIELDS`), not the frame: compiled, as C
doubles written into a block of memory that every chunk reuses (no object per frame); run as
Python, as float64 bytes (one ``struct.pack``). Keeping the frames, or an object per frame, costs
the loop more than the copying: ~2000 live objects per chunk keep the allocator from reusing the
memory of the last step's, and every step then runs on cold memory (a bytes object per frame:
~1.3 µs per frame in the loop against ~0.7 µs alone, measured). It also collects the events, the
indicator changes and the projected obstacles' positions, and calls back into the sink only when
something is due: a restart (a frame whose step goes back), a sensitivity sample, a full chunk.
"""

from __future__ import annotations

import math
import struct
from typing import Any

import numpy as np

try:
    import cython
except ImportError:  # Cython is only needed to build; the source runs without it
    COMPILED = False
else:
    COMPILED = cython.compiled  # True in the compiled module, False running this source

__all__ = ["BLOCK_ROWS", "COLUMN", "COMPILED", "FIELDS", "FrameRows", "rows_array"]

FIELDS = (
    *("step", "t", "x", "y", "psi", "speed", "speed_cmd", "psi_dot", "twist", "clearance"),
    *("theta_f", "zeta_f", "theta_l", "zeta_l"),
    *("lean_target_f", "lean_target_l", "twist_target", "tau_R_f", "tau_R_l", "tau_p_f", "tau_p_l"),
    *("tau_f", "tau_l", "tau_z", "m1", "m2", "m3", "f_wall_f", "f_wall_l"),
)
"""What a frame contributes to a chunk (SI units, as in :class:`~pure_courses.sim.Frame`)."""

COLUMN = {name: i for i, name in enumerate(FIELDS)}
"""Column of each field in a chunk's array."""

BLOCK_ROWS = 1024
"""Rows per block of the compiled build's buffer (a chunk of more rows takes more blocks)."""

_pack = struct.Struct(f"<{len(FIELDS)}d").pack


def rows_array(rows: list) -> np.ndarray:
    """``(len(rows), len(FIELDS))`` array of rows packed with :data:`FIELDS`' ``struct``."""
    return np.frombuffer(b"".join(rows), dtype="<f8").reshape(len(rows), len(FIELDS))


def _block() -> np.ndarray:
    return np.empty((BLOCK_ROWS, len(FIELDS)), dtype=np.float64)


class FrameRows:
    """The per-frame part of a sink (see the module docstring).

    Parameters
    ----------
    sink : object
        Called back: ``_restart()`` when a frame's step does not follow the last one,
        ``_sample_sensitivities(t_ns)`` every ``sens_every`` steps, ``_flush()`` when
        ``chunk_rows`` rows are kept.
    chunk_rows : int
        Rows per chunk.
    map_every : int
        Steps between kept positions of the projected obstacles.
    sens_every : int
        Steps between sensitivity samples.
    """

    def __init__(self, sink: Any, chunk_rows: int, map_every: int, sens_every: int):
        self.sink = sink
        self.chunk_rows = chunk_rows
        self.map_every = map_every
        self.sens_every = sens_every
        self.block = _block()  # compiled: where the rows are written (reused every chunk)
        self.compiled = COMPILED  # read per frame: a C field, not a module-global lookup
        self.block_rows = BLOCK_ROWS
        self.begin((), False, False)

    def begin(self, red: tuple, track_projected: bool, sample_sensitivities: bool) -> None:
        """A new recording: nothing kept, no frame seen; ``red`` the indicators' states."""
        self.seen = -1.0  # step of the last frame (inf once the recording is closed)
        self.count = 0  # rows kept in the chunk
        self.n = 0  # ... of them in the current block (compiled)
        self.full: list = []  # full blocks of the chunk (compiled)
        self.rows: list = []  # the chunk's rows, packed (running as Python)
        self.events: list = []  # the chunk's events
        self.red = red  # the indicators' states in the last frame
        self.red_changes: list = []  # (t, states) where they changed
        self.track_projected = track_projected
        self.projected: list = []  # positions of the projected obstacles every map_every steps
        self.projected_last: Any = None  # ... and in the last frame
        self.sens_next = 0.0 if sample_sensitivities else math.inf  # step of the next sample

    def close(self) -> None:
        """The recording is closed: the next frame begins a new one."""
        self.seen = math.inf

    def take(self) -> tuple[np.ndarray, list, list, list]:
        """``(rows, events, indicator changes, projected positions)`` kept since the last call;
        ``rows`` is a ``(rows, len(FIELDS))`` array (a copy)."""
        if self.compiled:
            a = np.concatenate([*self.full, np.asarray(self.block)[: self.n]])
            self.full = []
            self.n = 0
        else:
            a = rows_array(self.rows)
            self.rows = []
        out = (a, self.events, self.red_changes, self.projected)
        self.events, self.red_changes, self.projected = [], [], []
        self.count = 0
        return out

    def _next_block(self) -> None:
        self.full.append(np.asarray(self.block))
        self.block = _block()
        self.n = 0

    def on_frame(self, f: Any) -> None:
        """Keep the frame's numbers; call back the sink when something is due."""
        step = f.step
        if step <= self.seen:  # the run was reset, or the recording closed
            self.sink._restart()
        self.seen = step
        pf = f.plane_f  # [phi, theta, zeta, phi_dot, theta_dot, zeta_dot]
        pl = f.plane_l
        target = f.target
        tau_r = f.tau_R
        tau_p = f.tau_p
        tau = f.tau
        motors = f.motors
        f_wall = f.f_wall
        if self.compiled:  # C doubles into the block, in FIELDS' order
            if self.n == self.block_rows:
                self._next_block()
            i = self.n
            b = self.block
            # fmt: off
            b[i, 0] = step; b[i, 1] = f.t; b[i, 2] = f.x; b[i, 3] = f.y; b[i, 4] = f.psi  # noqa: E702
            b[i, 5] = f.speed; b[i, 6] = f.speed_cmd; b[i, 7] = f.psi_dot  # noqa: E702
            b[i, 8] = f.twist; b[i, 9] = f.clearance  # noqa: E702
            b[i, 10] = pf[1]; b[i, 11] = pf[2]; b[i, 12] = pl[1]; b[i, 13] = pl[2]  # noqa: E702
            b[i, 14] = target[0]; b[i, 15] = target[1]; b[i, 16] = target[2]  # noqa: E702
            b[i, 17] = tau_r[0]; b[i, 18] = tau_r[1]; b[i, 19] = tau_p[0]; b[i, 20] = tau_p[1]  # noqa: E702
            b[i, 21] = tau[0]; b[i, 22] = tau[1]; b[i, 23] = tau[2]  # noqa: E702
            b[i, 24] = motors[0]; b[i, 25] = motors[1]; b[i, 26] = motors[2]  # noqa: E702
            b[i, 27] = f_wall[0]; b[i, 28] = f_wall[1]  # noqa: E702
            # fmt: on
            self.n = i + 1
        else:  # one struct.pack of the same numbers
            # fmt: off
            self.rows.append(_pack(
                step, f.t, f.x, f.y, f.psi, f.speed, f.speed_cmd, f.psi_dot, f.twist, f.clearance,
                pf[1], pf[2], pl[1], pl[2],
                target[0], target[1], target[2], tau_r[0], tau_r[1], tau_p[0], tau_p[1],
                tau[0], tau[1], tau[2], motors[0], motors[1], motors[2], f_wall[0], f_wall[1],
            ))
            # fmt: on
        self.count += 1
        events = f.events
        if events:
            self.events.extend(events)
        red = f.indicator_red
        if red != self.red:
            self.red_changes.append((f.t, red))
            self.red = red
        if self.track_projected:
            self.projected_last = f.projected
            if step % self.map_every == 0:
                self.projected.append(f.projected)
        if step >= self.sens_next:
            self.sens_next = step + self.sens_every
            self.sink._sample_sensitivities(round(f.t * 1e9))
        if self.count >= self.chunk_rows:
            self.sink._flush()
