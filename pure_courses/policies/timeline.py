"""A prescribed timeline of desired lean and twist (for tests, scripted experiments and replay)."""

from __future__ import annotations

import bisect
from collections.abc import Sequence

from pure_courses.loop.perception import Perception, Policy

__all__ = ["TimelinePolicy"]


class TimelinePolicy(Policy):
    """Desired ``(lean_f, lean_l, twist)`` [rad] from ``points = [(t, lean_f, lean_l, twist), ...]``.

    ``interpolate=True`` interpolates linearly between points; otherwise each point holds until the
    next (a zero-order hold, exact for replaying sampled targets). Before the first point and after
    the last the end values hold.
    """

    name = "timeline"

    def __init__(self, points: Sequence[Sequence[float]], interpolate: bool = True):
        if not points:
            raise ValueError("a timeline needs at least one point")
        pts = sorted((tuple(float(v) for v in p) for p in points), key=lambda p: p[0])
        if any(len(p) != 4 for p in pts):
            raise ValueError("timeline points are (t, lean_f, lean_l, twist)")
        self.times = [p[0] for p in pts]
        self.values = [p[1:] for p in pts]
        self.interpolate = interpolate

    def decide(self, p: Perception) -> tuple[float, float, float]:
        t = p.t
        i = bisect.bisect_right(self.times, t)
        if i == 0:
            return self.values[0]
        if i == len(self.times) or not self.interpolate:
            return self.values[i - 1]
        t0, t1 = self.times[i - 1], self.times[i]
        a, b = self.values[i - 1], self.values[i]
        w = (t - t0) / (t1 - t0)
        return (a[0] + w * (b[0] - a[0]), a[1] + w * (b[1] - a[1]), a[2] + w * (b[2] - a[2]))
