"""The replay rider (SPEC.md §6.3): plays a recorded target timeline back at the same ticks.

Each decision of the recorded run is stored with the control step it was taken at
(:mod:`pure_courses.recording.record`). The replay policy counts its own decisions — the simulation
asks it at every rider tick, ``rider_every`` control steps apart, from step 0 — and returns the
recorded target of the latest recorded step at or before the current one (a zero-order hold, so a
sparse timeline works too); after the last entry the last target holds. With the same course,
profile, scheme, seed and package version (:func:`~pure_courses.recording.record.
simulation_from_recording`) the run is reproduced exactly.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from pure_courses.loop.perception import Perception, Policy
from pure_courses.recording.file import Recording, load_recording

__all__ = ["ReplayPolicy"]

UPRIGHT = (0.0, 0.0, 0.0)


class ReplayPolicy(Policy):
    """Play back recorded ``(lean_f, lean_l, twist)`` targets [rad].

    Parameters
    ----------
    recording : Recording, str or Path, optional
        A recording, or the file of one.
    steps, targets : sequences, optional
        Instead of a recording: the step index of each target and the targets.
    rider_every : int, optional
        Control steps per decision (default: the recording's, else 2).

    Examples
    --------
    >>> policy = ReplayPolicy(steps=[0, 4], targets=[(0.0, 0.0, 0.0), (0.1, 0.0, 0.0)])
    >>> policy.reset(None, None, None)
    >>> [policy.decide(None) for _ in range(4)]
    [(0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.1, 0.0, 0.0), (0.1, 0.0, 0.0)]
    """

    name = "replay"

    def __init__(
        self,
        recording: Recording | str | Path | None = None,
        steps: Sequence[int] | None = None,
        targets: Sequence[Sequence[float]] | None = None,
        rider_every: int | None = None,
    ):
        if recording is not None:
            rec = recording if isinstance(recording, Recording) else load_recording(recording)
            steps, targets = rec.steps, rec.targets
            rider_every = rider_every or rec.rider_every
        if steps is None or targets is None:
            raise ValueError("give a recording, or steps and targets")
        if len(steps) != len(targets):
            raise ValueError("steps and targets differ in length")
        self.steps = [int(s) for s in steps]
        self.targets = [(float(a), float(b), float(c)) for a, b, c in targets]
        self.rider_every = int(rider_every or 2)
        self.reset(None, None, None)

    def reset(self, perception: Perception | None, profile, rng) -> None:
        """Rewind to the first recorded target."""
        self._decision = 0
        self._i = -1

    def decide(self, p: Perception | None) -> tuple[float, float, float]:
        step = self._decision * self.rider_every
        self._decision += 1
        steps = self.steps
        while self._i + 1 < len(steps) and steps[self._i + 1] <= step:
            self._i += 1
        return self.targets[self._i] if self._i >= 0 else UPRIGHT

    @property
    def finished(self) -> bool:
        """Whether every recorded target has been played."""
        return self._i >= len(self.steps) - 1
