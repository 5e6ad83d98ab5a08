"""PNG snapshots of chosen moments of a run (``--snapshot t=SECONDS:PATH``, ``t=end:PATH``).

:class:`SnapshotObserver` is an observer for any run (``pure-courses run`` or a script calling
``sim.run()``): it keeps its own :class:`~pure_courses.view.render.Renderer` fed with frames and,
at the first frame at or after each requested simulated time, paints it off-screen and saves it.
A request at ``end`` (or at a time the run never reaches) is painted at the end of the run with the
score card, as the practice window's end screen shows it.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pure_courses.errors import PureCoursesError

__all__ = ["SnapshotObserver", "SnapshotRequest", "due", "parse_snapshot_spec", "snapshot_observer"]

_EPS_S = 1e-9


END_LISTED = 20  # infractions listed (and numbered on the map) in an end image


@dataclass(frozen=True)
class SnapshotRequest:
    """Save the frame at simulated time ``t`` [s] (``math.inf``: the end screen) to ``path``."""

    t: float
    path: Path

    @property
    def at_end(self) -> bool:
        return math.isinf(self.t)


def parse_snapshot_spec(text: str) -> SnapshotRequest:
    """Parse ``t=SECONDS:PATH`` or ``t=end:PATH`` (PATH ends in ``.png``).

    Examples
    --------
    >>> parse_snapshot_spec("t=2.5:docs/start.png")
    SnapshotRequest(t=2.5, path=PosixPath('docs/start.png'))
    >>> parse_snapshot_spec("t=end:out/end.png").at_end
    True
    """
    hint = "expected t=SECONDS:PATH.png or t=end:PATH.png, e.g. t=2.5:start.png"
    if not text.startswith("t=") or ":" not in text:
        raise PureCoursesError(f"--snapshot {text!r}: {hint}")
    when, _, path = text[2:].partition(":")
    if when.strip().lower() == "end":
        t = math.inf
    else:
        try:
            t = float(when)
        except ValueError:
            raise PureCoursesError(
                f"--snapshot {text!r}: time {when!r} is not a number; {hint}"
            ) from None
        if not math.isfinite(t) or t < 0.0:
            raise PureCoursesError(f"--snapshot {text!r}: time must be ≥ 0 s; {hint}")
    if not path.lower().endswith(".png"):
        raise PureCoursesError(f"--snapshot {text!r}: the file must end in .png; {hint}")
    return SnapshotRequest(t, Path(os.path.expanduser(path)))


def due(requests: list[SnapshotRequest], t: float) -> list[SnapshotRequest]:
    """Remove and return the timed requests due at simulated time ``t`` [s]."""
    ready = [r for r in requests if not r.at_end and t >= r.t - _EPS_S]
    for r in ready:
        requests.remove(r)
    return ready


class SnapshotObserver:
    """Observer that saves PNG snapshots of a run at requested simulated times.

    Parameters
    ----------
    requests : iterable of SnapshotRequest or str
        ``SnapshotRequest`` s or ``t=SECONDS:PATH`` strings.
    size : (int, int)
        Image size [px].
    card : callable, optional
        Returns the run's score card at the end (the run's
        :class:`~pure_courses.scoring.ScoreKeeper` owns it and observes before this observer):
        an ``end`` image shows it beside the map; without it the end image is the map alone.

    Notes
    -----
    The renderer is built at ``on_start(sim)`` (``sim.run()`` calls it), from the simulation's
    course, rider and drivetrain. :attr:`saved` lists the files written.

    Examples
    --------
    >>> obs = SnapshotObserver(["t=1.0:/tmp/a.png", "t=end:/tmp/b.png"])
    >>> [r.t for r in obs.pending]
    [1.0, inf]
    """

    def __init__(self, requests, size: tuple[int, int] | None = None, card: Any = None):
        self.card = card
        self.pending = [
            r if isinstance(r, SnapshotRequest) else parse_snapshot_spec(r) for r in requests
        ]
        self.size = size
        self.saved: list[Path] = []
        self.renderer = None
        self._sim = None

    def on_start(self, sim: Any) -> None:
        from pure_courses.view.render import SIZE_PX, Renderer

        self._sim = sim
        self.renderer = Renderer.for_simulation(sim, self.size or SIZE_PX)

    def on_frame(self, frame: Any) -> None:
        if self.renderer is None:
            raise RuntimeError("SnapshotObserver.on_start(sim) was not called (use sim.run())")
        self.renderer.on_frame(frame)
        for request in due(self.pending, frame.t):
            self._save(request, None)

    def on_end(self, sim: Any, result: Any) -> None:
        if self.renderer is None or not self.pending:
            return
        card = self.card() if self.card is not None else None
        for request in list(self.pending):
            self._save(request, card, at_end=True)
        self.pending.clear()

    def _save(self, request: SnapshotRequest, card: Any, at_end: bool = False) -> None:
        from pure_courses.view.card import card_lines, card_title
        from pure_courses.view.render import HudState

        if card is not None:  # the end: the whole trajectory, the card beside the map
            lines = card_lines(card, listed=END_LISTED)
            shown = card.infractions[:END_LISTED]
            self.saved.append(
                self.renderer.end_snapshot(request.path, card_title(card), lines, shown)
            )
            return
        hud = None if at_end else HudState.from_sim(self._sim)  # the end without a card: the map
        self.saved.append(self.renderer.snapshot(request.path, hud=hud))


def snapshot_observer(
    sim: Any, specs, size: tuple[int, int] | None = None, card: Any = None
) -> SnapshotObserver:
    """A :class:`SnapshotObserver` for ``sim`` from ``t=SECONDS:PATH`` / ``t=end:PATH`` strings
    (``run --snapshot``), showing the run's ``card()`` at the end; add it with
    ``sim.add_observer`` after the run's score keeper and before ``sim.run()``."""
    observer = SnapshotObserver(specs, size, card)
    observer.on_start(sim)
    return observer
