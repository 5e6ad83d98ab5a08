"""The route as a rider reads it: a smoothed, densely sampled path with clearance and speed limits.

The course route is a polyline with sharp vertices. A rider rounds each vertex with a circular
fillet, as large as the free space allows: an arc of radius ``R`` replaces the two tangent
lengths ``R tan(|theta|/2)`` either side of a vertex turning by ``theta``, and it is accepted
when its clearance (distance from the footprint's edge to the nearest wall or tape) is no worse
than that of the straight route it replaces, or at least :data:`GOOD_CLEARANCE_M`, and the path
still touches every checkpoint gate. In a mitred hallway of width ``w`` this finds the arc
centred near the inner corner, ``R ≈ w/2``, which keeps the straight's clearance through the
turn.

The smoothed path is sampled every :data:`SAMPLE_SPACING_M` with arc length ``s``, position,
tangent heading and signed curvature, and with its clearance, so that guidance needs only a
local nearest-sample search and table look-ups (numpy at build time, plain floats per tick).
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from pure_courses.course import Course

__all__ = [
    "FILLET_MAX_RADIUS_M",
    "GOOD_CLEARANCE_M",
    "SAMPLE_SPACING_M",
    "CrossingRegion",
    "Projection",
    "RiderRoute",
    "Stretch",
    "crossing_regions",
    "segment_distances",
]

SAMPLE_SPACING_M = 0.02  # [m] between route samples
FILLET_MAX_RADIUS_M = 1.5  # [m] largest corner arc tried
FILLET_MIN_RADIUS_M = 0.05  # [m] below this the vertex is left sharp
FILLET_SHRINK = 0.9  # factor between successive fillet radii tried
GOOD_CLEARANCE_M = 0.25  # [m] an arc with this much clearance is accepted regardless
CLEARANCE_TOLERANCE_M = 0.002  # [m] an arc may lose this much clearance against the straight
END_KEEP_M = 0.1  # [m] of a first or last segment kept straight at the route's end
GATE_TOUCH_FRACTION = 0.5  # a gate counts as kept if the path passes within this x footprint
SEARCH_AHEAD = 50  # samples the projection may move from its hint in one call (1 m)


def segment_distances(points: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """Distance [m] from each of ``points`` (N, 2) to the nearest of ``segments`` (M, 2, 2).

    Returns an (N,) array, ``inf`` when there are no segments.
    """
    if len(segments) == 0:
        return np.full(len(points), np.inf)
    a = segments[:, 0, :][None, :, :]
    d = (segments[:, 1, :] - segments[:, 0, :])[None, :, :]
    p = points[:, None, :]
    length2 = np.maximum((d * d).sum(axis=2), 1e-18)
    t = np.clip(((p - a) * d).sum(axis=2) / length2, 0.0, 1.0)
    closest = a + t[:, :, None] * d
    return np.sqrt(((p - closest) ** 2).sum(axis=2)).min(axis=1)


@dataclass(frozen=True)
class _Fillet:
    index: int  # route vertex
    radius: float  # [m]; 0 = sharp
    tangent: float  # [m] from the vertex to each tangent point


@dataclass(slots=True)
class Projection:
    """Where the device is relative to the path: sample ``i``, arc length ``s`` [m], signed
    cross-track error ``e`` [m] (positive to the left of travel), and the path's unit tangent
    ``(tx, ty)`` there."""

    i: int
    s: float
    e: float
    tx: float
    ty: float


class RiderRoute:
    """A course route smoothed with corner fillets and sampled for guidance.

    Parameters
    ----------
    course : Course
        Route, walls, tape and gates come from it; ``footprint_m`` sets the clearance.

    Attributes
    ----------
    s, x, y, heading, curvature, clearance : numpy.ndarray
        Per sample: arc length [m], position [m], tangent heading [rad], signed curvature
        [1/m] (positive turning left) and clearance [m] from the footprint's edge to the
        nearest wall or tape segment (negative when the footprint would overlap).
    length : float
        Arc length of the smoothed path [m].
    radii : list of float
        Fillet radius chosen at each interior route vertex [m] (0 = left sharp).

    Examples
    --------
    >>> from pure_courses.course import load_course
    >>> from pure_courses.paths import courses_dir
    >>> route = RiderRoute(load_course(courses_dir() / "turn-left-0.6.yaml"))
    >>> [round(r, 2) for r in route.radii]
    [0.28]
    >>> round(float(route.clearance.min()), 3)
    0.07
    """

    def __init__(self, course: Course):
        self.course = course
        self.footprint = course.footprint_m
        segs = [*course.solid_segments(), *course.tape_segments()]
        self._edges = np.array(segs, dtype=float).reshape(-1, 2, 2)
        self._gates = np.array(course.checkpoints, dtype=float).reshape(-1, 2, 2)
        pts = np.array(course.route, dtype=float)
        self._pts = pts
        fillets = [self._best_fillet(k) for k in range(1, len(pts) - 1)]
        fillets = self._keep_gates(fillets)
        self.radii = [f.radius for f in fillets]
        self._build(fillets)

    # ------------------------------------------------------------------ building
    def _clearance(self, points: np.ndarray) -> np.ndarray:
        return segment_distances(points, self._edges) - self.footprint

    def _available(self, k: int) -> float:
        """Longest tangent length [m] vertex ``k`` may use on its two segments."""
        pts = self._pts
        n = len(pts)
        out = math.inf
        for j, other_end in ((k - 1, k - 1), (k, k + 1)):
            length = float(np.hypot(*(pts[j + 1] - pts[j])))
            shared = 0 < other_end < n - 1  # the segment's other end is a vertex too
            out = min(out, 0.5 * length if shared else length - END_KEEP_M)
        return max(0.0, out)

    def _turn(self, k: int) -> tuple[float, np.ndarray, np.ndarray]:
        d1 = self._pts[k] - self._pts[k - 1]
        d2 = self._pts[k + 1] - self._pts[k]
        d1 = d1 / np.hypot(*d1)
        d2 = d2 / np.hypot(*d2)
        theta = math.atan2(d1[0] * d2[1] - d1[1] * d2[0], float(d1 @ d2))
        return theta, d1, d2

    def _arc(self, k: int, radius: float, n: int = 24) -> np.ndarray:
        theta, d1, _ = self._turn(k)
        tangent = radius * math.tan(abs(theta) / 2.0)
        a = self._pts[k] - d1 * tangent
        sign = 1.0 if theta > 0 else -1.0
        normal = np.array([-d1[1], d1[0]]) * sign
        centre = a + radius * normal
        start = math.atan2(a[1] - centre[1], a[0] - centre[0])
        angles = start + sign * np.linspace(0.0, abs(theta), n)
        return centre + radius * np.column_stack([np.cos(angles), np.sin(angles)])

    def _straight_clearance(self, k: int, tangent: float) -> float:
        """Clearance [m] of the sharp route within ``tangent`` of vertex ``k``."""
        _, d1, d2 = self._turn(k)
        u = np.linspace(0.0, tangent, 12)[:, None]
        pts = np.vstack([self._pts[k] - d1 * u, self._pts[k] + d2 * u])
        return float(self._clearance(pts).min())

    def _best_fillet(self, k: int, max_radius: float = FILLET_MAX_RADIUS_M) -> _Fillet:
        theta, _, _ = self._turn(k)
        half = math.tan(abs(theta) / 2.0)
        if half < 1e-6:
            return _Fillet(k, 0.0, 0.0)
        radius = min(max_radius, self._available(k) / half)
        while radius >= FILLET_MIN_RADIUS_M:
            tangent = radius * half
            arc = self._clearance(self._arc(k, radius)).min()
            straight = self._straight_clearance(k, tangent)
            if arc >= min(straight - CLEARANCE_TOLERANCE_M, GOOD_CLEARANCE_M):
                return _Fillet(k, radius, tangent)
            radius *= FILLET_SHRINK
        return _Fillet(k, 0.0, 0.0)

    def _keep_gates(self, fillets: list[_Fillet]) -> list[_Fillet]:
        """Shrink fillets until the path still passes every gate the sharp route passes."""
        reach = GATE_TOUCH_FRACTION * self.footprint
        for _ in range(40):
            self._build(fillets)
            pts = np.column_stack([self.x, self.y])
            missed = [g for g in self._gates if segment_distances(pts, g[None]).min() > reach]
            if not missed:
                return fillets
            gate = missed[0]
            mid = gate.mean(axis=0)
            k = min(
                (f for f in fillets if f.radius > 0),
                key=lambda f: float(np.hypot(*(self._pts[f.index] - mid))),
                default=None,
            )
            if k is None:
                return fillets
            fillets = [
                self._best_fillet(f.index, f.radius * FILLET_SHRINK) if f is k else f
                for f in fillets
            ]
        return fillets

    def _build(self, fillets: Sequence[_Fillet]) -> None:
        pts = self._pts
        pieces: list[np.ndarray] = []
        curv: list[np.ndarray] = []
        current = pts[0]
        for k in range(1, len(pts)):
            fillet = fillets[k - 1] if k < len(pts) - 1 else None
            d = pts[k] - pts[k - 1]
            d = d / np.hypot(*d)
            end = pts[k] - d * (fillet.tangent if fillet else 0.0)
            length = float(np.hypot(*(end - current)))
            n = max(1, math.ceil(length / SAMPLE_SPACING_M))
            u = np.linspace(0.0, 1.0, n, endpoint=False)[:, None]
            pieces.append(current + u * (end - current))
            curv.append(np.zeros(n))
            current = end
            if fillet and fillet.radius > 0:
                theta, _, _ = self._turn(k)
                arc_len = fillet.radius * abs(theta)
                m = max(2, math.ceil(arc_len / SAMPLE_SPACING_M))
                arc = self._arc(k, fillet.radius, m + 1)
                pieces.append(arc[:-1])
                curv.append(np.full(m, math.copysign(1.0 / fillet.radius, theta)))
                current = arc[-1]
        pieces.append(current[None, :])
        curv.append(np.zeros(1))
        xy = np.vstack(pieces)
        kappa = np.concatenate(curv)
        # Drop repeated points (a straight of zero length between two fillets).
        keep = np.concatenate([[True], np.hypot(*np.diff(xy, axis=0).T) > 1e-9])
        xy, kappa = xy[keep], kappa[keep]
        self.x, self.y = xy[:, 0].copy(), xy[:, 1].copy()
        steps = np.hypot(np.diff(self.x), np.diff(self.y))
        self.s = np.concatenate([[0.0], np.cumsum(steps)])
        self.length = float(self.s[-1])
        dx = np.gradient(self.x, self.s, edge_order=1)
        dy = np.gradient(self.y, self.s, edge_order=1)
        self.heading = np.unwrap(np.arctan2(dy, dx))
        self.curvature = kappa
        self.clearance = self._clearance(xy)
        self._xs, self._ys = self.x.tolist(), self.y.tolist()
        self._hs = self.heading.tolist()
        self._ss = self.s.tolist()
        self._ks = self.curvature.tolist()

    # ------------------------------------------------------------------ per tick
    def project(self, x: float, y: float, hint: int = 0) -> Projection:
        """Nearest point of the path to ``(x, y)`` [m], searched downhill from sample ``hint``
        (the previous projection's sample)."""
        xs, ys = self._xs, self._ys
        n = len(xs)
        best = min(max(hint, 0), n - 1)
        # Typed: C doubles where the module is compiled.
        ax: float = xs[best] - x
        ay: float = ys[best] - y
        best_d2: float = ax * ax + ay * ay
        d2: float
        # Walk downhill along the path from the hint (the device moves < 1 sample per tick).
        for step in (1, -1):
            i = best + step
            while 0 <= i < n and abs(i - hint) <= SEARCH_AHEAD:
                ax = xs[i] - x
                ay = ys[i] - y
                d2 = ax * ax + ay * ay
                if d2 >= best_d2:
                    break
                best, best_d2 = i, d2
                i += step
        # Refine on the segment to the next sample (or from the previous one).
        i = min(best, n - 2)
        bx: float
        by: float
        if best > 0 and i == best:
            ax, ay = xs[best - 1], ys[best - 1]
            bx, by = xs[best], ys[best]
            if (x - bx) * (bx - ax) + (y - by) * (by - ay) < 0.0:
                i = best - 1
        ax, ay, bx, by = xs[i], ys[i], xs[i + 1], ys[i + 1]
        dx: float = bx - ax
        dy: float = by - ay
        seg: float = math.hypot(dx, dy)
        tx: float = dx / seg
        ty: float = dy / seg
        u: float = (x - ax) * tx + (y - ay) * ty
        s: float = self._ss[i] + u
        e: float = -(x - ax) * ty + (y - ay) * tx
        return Projection(best, s, e, tx, ty)

    def index_at(self, s: float) -> int:
        """Index of the first sample at or beyond arc length ``s`` [m], clamped to the path."""
        return min(len(self._ss) - 1, bisect.bisect_left(self._ss, s))

    def curvature_at(self, s: float) -> float:
        """Signed curvature [1/m] at arc length ``s`` (positive turning left)."""
        return self._ks[self.index_at(s)]

    def heading_at(self, s: float) -> float:
        """Tangent heading [rad] at arc length ``s`` (unwrapped along the path)."""
        return self._hs[self.index_at(s)]


# --- projected obstacles: when each stretch of the route is swept -------------------------------

STRETCH_M = 0.3  # [m] a crossing is cut into stretches this long, each with its own timing
OCCUPANCY_DT_S = 0.02  # [s] sampling of an obstacle's cycle
BACK_OUT_M = 1.5  # [m] of the start tangent, behind the start, also checked


class Stretch:
    """A stretch ``[s_in, s_out]`` [m] of route (positions of the device centre) that projected
    obstacle ``obstacle`` can sweep, with when it does over one period (sampled every ``dt``)."""

    def __init__(self, obstacle: int, s_in: float, s_out: float, busy, dt: float, period: float):
        self.obstacle = obstacle
        self.s_in, self.s_out = s_in, s_out
        self.dt, self.period = dt, period
        self.n = len(busy)
        # Prefix counts over two periods: any occupancy in a window is one subtraction.
        self._count = np.concatenate([[0], np.cumsum(np.tile(np.asarray(busy, bool), 2))]).tolist()

    def is_blocked(self, t0: float, t1: float) -> bool:
        """Whether the obstacle occupies the stretch at any time in ``[t0, t1]`` [s]."""
        if t1 < t0:
            return False
        k0 = math.floor((t0 % self.period) / self.dt)
        count = math.ceil((t1 - t0) / self.dt) + 1
        if count >= self.n:
            return self._count[self.n] > 0
        return self._count[k0 + count] - self._count[k0] > 0


class CrossingRegion:
    """Stretches close enough together that nobody could wait between them: the device waits
    before ``s_in`` [m] and, once it commits, rides through to ``s_out``."""

    def __init__(self, stretches: list[Stretch]):
        self.stretches = sorted(stretches, key=lambda z: z.s_in)
        self.s_in = min(z.s_in for z in stretches)
        self.s_out = max(z.s_out for z in stretches)
        self.committed = False

    @property
    def obstacles(self) -> tuple[int, ...]:
        return tuple(sorted({z.obstacle for z in self.stretches}))

    def is_blocked(self, t0: float, t1: float) -> bool:
        """Whether any obstacle occupies any of the region's stretches in ``[t0, t1]`` [s]."""
        return any(z.is_blocked(t0, t1) for z in self.stretches)


def _occupied(ob, pts: np.ndarray, grow: float, times: np.ndarray) -> np.ndarray:
    """(len(pts), len(times)) booleans: the obstacle's shape grown by ``grow`` [m] covers the
    point at that time (a circle's radius grows; a box becomes a rounded box)."""
    centres = np.array([ob.position(float(t)) for t in times])  # (T, 2)
    dx = pts[:, None, 0] - centres[None, :, 0]
    dy = pts[:, None, 1] - centres[None, :, 1]
    if ob.shape == "circle":
        return dx * dx + dy * dy < (ob.radius + grow) ** 2
    w, h = ob.size
    ex = np.maximum(np.abs(dx) - w / 2.0, 0.0)
    ey = np.maximum(np.abs(dy) - h / 2.0, 0.0)
    return ex * ex + ey * ey < grow * grow


def crossing_regions(
    route: RiderRoute,
    obstacles,
    grow_m: float,
    merge_gap_m: float,
    stretch_m: float = STRETCH_M,
    dt: float = OCCUPANCY_DT_S,
) -> list[CrossingRegion]:
    """Where and when projected obstacles sweep the route, as regions in route order.

    For each obstacle (its known track, speed and phase) the route samples whose distance to
    the shape, grown by ``grow_m`` (footprint + margin) [m], falls below zero at some time of
    its period are found, cut into stretches of ``stretch_m`` [m] with their occupancy over the
    period; stretches of every obstacle that overlap or lie less than ``merge_gap_m`` apart
    (no room to wait between them) form one :class:`CrossingRegion`.
    """
    # The route, and its start tangent extended backwards: room to back out to when the start
    # itself is on a swept stretch (arc lengths there are negative, as project() gives them).
    back = np.arange(BACK_OUT_M, 0.0, -SAMPLE_SPACING_M)[:, None]
    tangent = np.array([math.cos(route.heading[0]), math.sin(route.heading[0])])
    pts = np.vstack(
        [np.array([route.x[0], route.y[0]]) - back * tangent, np.column_stack([route.x, route.y])]
    )
    s_all = np.concatenate([-back[:, 0], route.s])
    stretches: list[Stretch] = []
    for j, ob in enumerate(obstacles):
        bound = ob.radius if ob.shape == "circle" else 0.5 * math.hypot(*ob.size)
        track = np.array(ob.track, dtype=float)
        if ob.motion == "loop":
            track = np.vstack([track, track[:1]])
        segs = np.stack([track[:-1], track[1:]], axis=1)
        near = np.flatnonzero(segment_distances(pts, segs) < bound + grow_m)
        if len(near) == 0:
            continue
        period = ob.period_s
        times = np.arange(0.0, period, dt)
        occ = np.zeros((len(near), len(times)), dtype=bool)
        for k in range(0, len(near), 256):  # in chunks: memory stays small on long stretches
            occ[k : k + 256] = _occupied(ob, pts[near[k : k + 256]], grow_m, times)
        hit = occ.any(axis=1)
        idx = near[hit]
        occ = occ[hit]
        if len(idx) == 0:
            continue
        runs = np.split(np.arange(len(idx)), np.flatnonzero(np.diff(idx) > 1) + 1)
        for run in runs:
            s_run = s_all[idx[run]]
            edges = np.arange(s_run[0], s_run[-1] + stretch_m, stretch_m)
            piece = np.clip(np.searchsorted(edges, s_run, side="right") - 1, 0, None)
            for q in np.unique(piece):
                rows = run[piece == q]
                s_lo, s_hi = float(s_all[idx[rows[0]]]), float(s_all[idx[rows[-1]]])
                stretches.append(Stretch(j, s_lo, s_hi, occ[rows].any(axis=0), dt, period))
    stretches.sort(key=lambda z: z.s_in)
    groups: list[list[Stretch]] = []
    for z in stretches:
        if groups and z.s_in - max(g.s_out for g in groups[-1]) < merge_gap_m:
            groups[-1].append(z)
        else:
            groups.append([z])
    return [CrossingRegion(g) for g in groups]
