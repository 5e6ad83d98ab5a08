"""World-to-screen mapping for the top-down view: metric scale and a camera that keeps the device in view.

Pure arithmetic (no pygame). World frame x east, y north (SPEC.md §2); screen y grows downward,
so a world point maps to::

    u = u_0 + s (x - x_c),    v = v_0 - s (y - y_c)

with ``s`` the scale [px/m], ``(x_c, y_c)`` the world point at the viewport centre
``(u_0, v_0)``. The scale fits the whole arena into the viewport when that keeps at least
``min_px_per_m``; otherwise the scale is held at ``min_px_per_m`` and the camera follows the
device, clamped so it does not show more than ``margin_m`` beyond the arena.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["MIN_PX_PER_M", "Camera"]

MIN_PX_PER_M = 60.0
"""Smallest scale [px/m]: the 0.23 m footprint is then ~28 px across (readable at 1280×720)."""


@dataclass
class Camera:
    """Metric top-down camera on a rectangular viewport.

    Parameters
    ----------
    arena_min, arena_max : (float, float)
        Arena corners [m].
    viewport : (int, int, int, int)
        ``(left, top, width, height)`` of the map area on the surface [px].
    min_px_per_m : float
        Smallest scale [px/m]; below it the camera follows the device instead of fitting.
    margin_m : float
        Floor shown around the arena when fitting [m].

    Examples
    --------
    >>> cam = Camera((0.0, 0.0), (7.0, 10.0), (0, 0, 880, 720))
    >>> round(cam.scale, 1), cam.follows
    (68.6, False)
    >>> cam.to_screen(3.5, 5.0)
    (440, 360)
    """

    arena_min: tuple[float, float]
    arena_max: tuple[float, float]
    viewport: tuple[int, int, int, int]
    min_px_per_m: float = MIN_PX_PER_M
    margin_m: float = 0.25

    def __post_init__(self) -> None:
        (x0, y0), (x1, y1) = self.arena_min, self.arena_max
        _, _, w, h = self.viewport
        span_x, span_y = x1 - x0 + 2 * self.margin_m, y1 - y0 + 2 * self.margin_m
        fit = min(w / span_x, h / span_y)
        self.scale = max(fit, self.min_px_per_m)  # [px/m]
        self.follows = fit < self.min_px_per_m
        self.center = ((x0 + x1) / 2.0, (y0 + y1) / 2.0)

    def follow(self, x: float, y: float) -> None:
        """Centre the view on the device at ``(x, y)`` [m] (only when the arena does not fit)."""
        if not self.follows:
            return
        self.center = (self._clamp(x, 0), self._clamp(y, 1))

    def _clamp(self, value: float, axis: int) -> float:
        lo, hi = self.arena_min[axis], self.arena_max[axis]
        half = self.viewport[2 + axis] / (2.0 * self.scale)
        lo_c, hi_c = lo - self.margin_m + half, hi + self.margin_m - half
        if lo_c > hi_c:  # this axis fits: keep it centred
            return (lo + hi) / 2.0
        return min(max(value, lo_c), hi_c)

    def to_screen(self, x: float, y: float) -> tuple[int, int]:
        """Pixel ``(u, v)`` of the world point ``(x, y)`` [m]."""
        left, top, w, h = self.viewport
        u = left + w / 2.0 + self.scale * (x - self.center[0])
        v = top + h / 2.0 - self.scale * (y - self.center[1])
        return round(u), round(v)

    def to_world(self, u: float, v: float) -> tuple[float, float]:
        """World point [m] under the pixel ``(u, v)`` (inverse of :meth:`to_screen`)."""
        left, top, w, h = self.viewport
        return (
            self.center[0] + (u - left - w / 2.0) / self.scale,
            self.center[1] - (v - top - h / 2.0) / self.scale,
        )

    def px(self, metres: float) -> int:
        """A length [m] in pixels (at least 1)."""
        return max(1, round(metres * self.scale))
