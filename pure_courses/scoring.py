"""Score cards of runs (SPEC.md §10): metrics, infractions, braking effort and one aggregate score.

A :class:`ScoreKeeper` is an observer on the simulation loop; it accumulates what it needs from
every frame (no frame is kept) and turns into a :class:`ScoreCard` at the end. The card can also be
computed from any sequence of frames (:func:`score_frames`), which is how the tests check it on
hand-built runs.

The aggregate (SPEC §10 as amended), as driving leaderboards do (route completion × infraction
penalties × a failure penalty)::

    score = 100 × route_completion × Π_infractions (1 − p_kind) × failure_factor

Every card has a ``status``: ``completed``, ``fall``, ``timeout``, ``stopped`` (the time limit
came with the device at rest: the rider gave up) or ``quit`` (a person or a caller ended it).
``route_completion`` is 1 for a completed run, otherwise the fraction of the route's length reached
(the furthest point along the route), counted only up to the first checkpoint gate not passed in
order. Each infraction multiplies by ``1 − p`` with ``p`` from the course's ``scoring.penalties``
(tape_crossing 0.05, wall_contact 0.10, projected_hit 0.20, missed_checkpoint 0.10 by default).
``failure_factor`` is 1 for a completed or quit run, ``1 − p_fall`` (0.5) after a fall and
``1 − p_timeout`` (0.7) after a timeout or a stop at rest. On a course that ends with a stop
after the indicator (the braking test), a run not at rest by the end is a timeout. So a failed
run never scores above the same run completed with the same infractions. The card always shows
the terms.

Braking (courses with an indicator): from the moment the light turns red to the first instant the
speed is below ``stop_speed_mps``: distance, time and the braking effort::

    J = ∫ (ŝᵀ Q ŝ + ûᵀ R û) dt,   ŝ = [ζ, θ, φ − φ_0, ζ̇, θ̇, φ̇],  û = [τ_R, τ]
    Q = diag(1/ζ_ROM², 0, 1/φ_max², 1/ζ̇_max², 0, 0),  R = diag(1/τ_R,max², 0)

in the sagittal plane, with ζ_ROM (sagittal range of motion), ζ̇_max (max lean rate), τ_R,max (max
torso torque) from the rider profile and φ_max = braking_lane_m / r; trapezoid rule over the 5 ms
frames. J is also given per second of braking.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable
from dataclasses import asdict, dataclass, field
from typing import Any

from pure_courses.body.profile import RiderProfile
from pure_courses.course import Course

__all__ = ["STATUSES", "Infraction", "ScoreCard", "ScoreKeeper", "score_frames", "status_of"]

STATUSES = ("completed", "fall", "timeout", "stopped", "quit")
FAILURE_DEFAULTS = {"fall": 0.5, "timeout": 0.3}  # penalties p: factors 0.5 and 0.7

INFRACTION_EVENTS = {
    "tape_enter": "tape_crossing",
    "wall_contact": "wall_contact",
    "projected_hit": "projected_hit",
    "fall": "fall",
    "timeout": "timeout",
}
PENALISED = ("tape_crossing", "wall_contact", "projected_hit", "missed_checkpoint")
ROUTE_EVERY = 4  # frames between route projections (lateral error, progress): 50 Hz at 200 Hz

# Units of every metric, for the README table and the terminal card.
METRIC_UNITS = {
    "time_s": "s",
    "path_length_m": "m",
    "mean_speed_mps": "m/s",
    "max_speed_mps": "m/s",
    "min_clearance_m": "m",
    "route_rms_lateral_m": "m",
    "max_tilt_deg": "deg",
    "torso_rom_deg": "deg",
    "torso_rom_frontal_deg": "deg",
    "max_phri_nm": "N m",
    "smoothness_nm_s": "N m/s",
    "braking_distance_m": "m",
    "braking_time_s": "s",
    "braking_effort": "1",
    "braking_effort_per_s": "1/s",
}


@dataclass(frozen=True)
class Infraction:
    """An infraction with its time [s] and place [m]."""

    kind: str
    t: float
    x: float
    y: float
    detail: str = ""
    value: float = 0.0


@dataclass
class ScoreCard:
    """The result of one run. ``metrics`` values are SI (names carry units); None when the
    metric does not apply (e.g. braking on a course without an indicator)."""

    completed: bool
    reason: str
    time_s: float
    score: float
    terms: dict[str, float]
    infractions: list[Infraction]
    metrics: dict[str, float | None]
    run: dict[str, Any] = field(default_factory=dict)  # course, rider, scheme, seed...
    status: str = ""  # one of STATUSES (derived from completed/reason when left empty)

    def __post_init__(self) -> None:
        if not self.status:
            self.status = status_of(self.reason, self.completed)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (the ``run --json`` file)."""
        return {
            "status": self.status,
            "completed": self.completed,
            "reason": self.reason,
            "time_s": self.time_s,
            "score": self.score,
            "terms": dict(self.terms),
            "infractions": [asdict(i) for i in self.infractions],
            "metrics": dict(self.metrics),
            **self.run,
        }

    def counts(self) -> dict[str, int]:
        """Number of infractions of each kind."""
        out = dict.fromkeys((*PENALISED, "fall", "timeout"), 0)
        for inf in self.infractions:
            out[inf.kind] = out.get(inf.kind, 0) + 1
        return out


def status_of(reason: str, completed: bool, at_rest: bool = False) -> str:
    """The run's status from how it ended: ``goal``/``stopped`` (completed) -> completed;
    ``fall``; ``timeout`` or ``max-time`` -> timeout, or stopped when the device was at rest;
    ``request``/``quit`` -> quit."""
    if completed:
        return "completed"
    if reason == "fall":
        return "fall"
    if reason in ("timeout", "max-time"):
        return "stopped" if at_rest else "timeout"
    return "quit"


def _closest_on_route(route, x: float, y: float) -> tuple[float, float]:
    """(arc length along the route of the closest point [m], distance to it [m])."""
    # Typed: C doubles where the module is compiled.
    best_d2: float = math.inf
    best_s: float = 0.0
    s0: float = 0.0
    ax: float
    ay: float
    bx: float
    by: float
    for (ax, ay), (bx, by) in itertools.pairwise(route):
        dx: float = bx - ax
        dy: float = by - ay
        seg2: float = dx * dx + dy * dy
        u: float = (
            0.0 if seg2 == 0.0 else max(0.0, min(1.0, ((x - ax) * dx + (y - ay) * dy) / seg2))
        )
        px: float = ax + u * dx
        py: float = ay + u * dy
        d2: float = (x - px) ** 2 + (y - py) ** 2
        if d2 < best_d2:
            best_d2, best_s = d2, s0 + u * math.sqrt(seg2)
        s0 += math.sqrt(seg2)
    return best_s, math.sqrt(best_d2)


class ScoreKeeper:
    """Observer that scores a run as it goes. Attach with ``sim.add_observer(keeper)``; after the
    run ``keeper.card`` holds the :class:`ScoreCard`.

    Parameters
    ----------
    course, profile
        The course (route, penalties, braking options) and the rider (braking-effort weights).
    ball_radius_m : float
        Ball radius ``r`` (ball travel = r phi).
    run_info : dict, optional
        Copied into the card (course name, rider, scheme, sensitivities, seed...).
    """

    def __init__(
        self,
        course: Course,
        profile: RiderProfile,
        ball_radius_m: float,
        run_info: dict[str, Any] | None = None,
    ):
        self.course = course
        self.profile = profile
        self.r = ball_radius_m
        self.run_info = dict(run_info or {})
        self.card: ScoreCard | None = None
        self.end_reason: str | None = None  # a front end's reason for a requested end
        route = course.route
        self._route = route
        self._route_len = sum(math.dist(a, b) for a, b in itertools.pairwise(route)) or 1.0
        # Arc length along the route of each gate's middle: credit stops at the first gate missed.
        self._gate_s = [
            _closest_on_route(route, (a[0] + b[0]) / 2, (a[1] + b[1]) / 2)[0]
            for a, b in course.checkpoints
        ]
        self._stops_at_indicator = getattr(course, "finish", "goal") == "stop_after_indicator"
        rom = profile.lean_rom_rad
        self._q_zeta = 1.0 / rom**2
        self._q_phi = 1.0 / (course.scoring.braking_lane_m / ball_radius_m) ** 2
        self._q_zeta_dot = 1.0 / profile.torso.max_lean_rate_rad_s**2
        self._r_tau_R = 1.0 / profile.torso.max_torque_nm**2
        self.reset()

    @classmethod
    def for_simulation(cls, sim, run_info: dict[str, Any] | None = None) -> ScoreKeeper:
        """A keeper for ``sim``, with the run's identity filled in."""
        info = {
            "course": sim.course.name,
            "rider": sim.profile.name,
            "scheme": sim.loop.scheme_name,
            "sensitivities": sim.loop.sensitivities(),
            "seed": sim.seed,
        }
        info.update(run_info or {})
        return cls(sim.course, sim.profile, sim.loop.r, info)

    # ------------------------------------------------------------------ observer protocol
    def on_start(self, sim) -> None:
        self.reset()

    def reset(self) -> None:
        self.card = None
        self.n = 0
        self.t = 0.0
        self.prev = None  # (t, x, y, tau_f, tau_l)
        self.path = 0.0
        self.speed_sum = 0.0
        self.max_speed = 0.0
        self.min_clearance = math.inf
        self.lat2_sum = 0.0
        self.n_lat = 0
        self.progress = 0.0
        self.max_tilt = 0.0
        self.lean = [math.inf, -math.inf, math.inf, -math.inf]  # sag min/max, front min/max
        self.max_phri = 0.0
        self._max_phri2 = 0.0
        self.dtau2_sum = 0.0
        self.n_dtau = 0
        self.infractions: list[Infraction] = []
        self.gates: dict[int, float] = {}  # gate index -> time first passed [s]
        self.speed = 0.0
        self.red_t = None  # braking: when the light turned red
        self.red_xy = (0.0, 0.0)
        self.red_phi = 0.0
        self.stop_t = None
        self.stop_xy = (0.0, 0.0)
        self.J = 0.0
        self._j_prev = None

    def on_frame(self, f) -> None:
        # Per-frame work is kept to comparisons and a few multiplications: this runs 200 times
        # per simulated second in every batch run.
        self.n += 1
        # Typed: C doubles where the module is compiled.
        x: float = f.x
        y: float = f.y
        t: float = f.t
        prev = self.prev
        tau = f.tau
        tau_f: float = tau[0]
        tau_l: float = tau[1]
        if prev is not None:
            t0: float
            x0: float
            y0: float
            tf0: float
            tl0: float
            t0, x0, y0, tf0, tl0 = prev
            dx: float = x - x0
            dy: float = y - y0
            self.path += math.sqrt(dx * dx + dy * dy)
            dt: float = t - t0
            if dt > 0:
                rf: float = (tau_f - tf0) / dt
                rl: float = (tau_l - tl0) / dt
                self.dtau2_sum += rf * rf + rl * rl
                self.n_dtau += 1
        self.prev = (t, x, y, tau_f, tau_l)
        self.t = t
        speed: float = f.speed
        self.speed = speed
        self.speed_sum += speed
        if speed > self.max_speed:
            self.max_speed = speed
        if f.clearance < self.min_clearance:
            self.min_clearance = f.clearance
        if self.n % ROUTE_EVERY == 1:  # the route geometry at 50 Hz is plenty
            s, d = _closest_on_route(self._route, x, y)
            if s > self.progress:
                self.progress = s
            self.lat2_sum += d * d
            self.n_lat += 1
        pf, pl = f.plane_f, f.plane_l
        tilt = pf[1] if pf[1] > -pf[1] else -pf[1]
        if tilt > self.max_tilt:
            self.max_tilt = tilt
        tilt = pl[1] if pl[1] > -pl[1] else -pl[1]
        if tilt > self.max_tilt:
            self.max_tilt = tilt
        lean = self.lean
        zf, zl = pf[2], pl[2]
        if zf < lean[0]:
            lean[0] = zf
        if zf > lean[1]:
            lean[1] = zf
        if zl < lean[2]:
            lean[2] = zl
        if zl > lean[3]:
            lean[3] = zl
        tr = f.tau_R
        phri2 = tr[0] * tr[0] + tr[1] * tr[1]
        if phri2 > self._max_phri2:
            self._max_phri2 = phri2
            self.max_phri = math.sqrt(phri2)
        if f.events:
            for e in f.events:
                kind = INFRACTION_EVENTS.get(e.kind)
                if kind is not None:
                    self.infractions.append(Infraction(kind, e.t, e.x, e.y, e.detail, e.value))
                elif e.kind == "checkpoint":
                    self.gates.setdefault(e.index, e.t)
                elif e.kind == "indicator_red" and self.red_t is None:
                    self.red_t, self.red_xy, self.red_phi = e.t, (e.x, e.y), pf[0]
        if self.red_t is not None and self.stop_t is None:
            self._braking(f)

    def _braking(self, f) -> None:
        ph = f.plane_f
        s_cost = (
            self._q_zeta * ph[2] ** 2
            + self._q_phi * (ph[0] - self.red_phi) ** 2
            + self._q_zeta_dot * ph[5] ** 2
            + self._r_tau_R * f.tau_R[0] ** 2
        )
        if self._j_prev is not None:
            t0, c0 = self._j_prev
            self.J += 0.5 * (s_cost + c0) * (f.t - t0)
        self._j_prev = (f.t, s_cost)
        if f.speed < self.course.scoring.stop_speed_mps and f.t > self.red_t:
            self.stop_t, self.stop_xy = f.t, (f.x, f.y)

    def on_end(self, sim, result) -> None:
        reason = result.reason
        if reason == "request":  # a requested end: the front end's name for it, else quit
            reason = self.end_reason or "quit"
        self.card = self.finish(reason, result.completed)

    # ------------------------------------------------------------------ the card
    def route_credit(self) -> float:
        """Route length credited [m]: the furthest point reached, but no further than the first
        checkpoint gate not passed in order (a gate passed before the one ahead of it on the
        route does not count)."""
        cap = math.inf
        last_t = -math.inf
        for i, s_gate in enumerate(self._gate_s):
            t_gate = self.gates.get(i)
            if t_gate is None or t_gate < last_t:
                cap = s_gate
                break
            last_t = t_gate
        return min(self.progress, cap)

    def finish(self, reason: str, completed: bool) -> ScoreCard:
        """Build the card (also usable without a Simulation, after feeding frames).

        ``reason`` is how the run ended (the simulation's ``goal``, ``stopped``, ``fall``,
        ``timeout``, or a front end's ``quit``/``max-time``; ``request`` reads as ``quit``).
        """
        course = self.course
        if reason == "request":
            reason = "quit"
        if self.prev is not None:  # the last position counts for progress
            self.progress = max(self.progress, _closest_on_route(self._route, *self.prev[1:3])[0])
        stop_speed = course.scoring.stop_speed_mps
        at_rest = self.n > 0 and self.speed < stop_speed
        if completed and self._stops_at_indicator and not (self.stop_t is not None or at_rest):
            completed = False  # the braking test: not at rest by the end is a timeout
            reason = "timeout"
        status = status_of(reason, completed, at_rest)
        infractions = list(self.infractions)
        if status != "quit":  # a run a person ended is not judged on the gates ahead
            for i, (a, b) in enumerate(course.checkpoints):
                if i not in self.gates:
                    mx, my = (a[0] + b[0]) / 2, (a[1] + b[1]) / 2
                    infractions.append(
                        Infraction("missed_checkpoint", self.t, mx, my, f"gate {i + 1}")
                    )
        infractions.sort(key=lambda inf: inf.t)
        completion = 1.0 if completed else min(1.0, self.route_credit() / self._route_len)
        pens = course.scoring.penalties
        terms: dict[str, float] = {"route_completion": round(completion, 6)}
        score = 100.0 * completion
        for kind in PENALISED:
            count = sum(1 for inf in infractions if inf.kind == kind)
            factor = (1.0 - getattr(pens, kind)) ** count
            terms[kind] = factor
            score *= factor
        failure = {"fall": "fall", "timeout": "timeout", "stopped": "timeout"}.get(status)
        factor = 1.0
        if failure is not None:
            factor = 1.0 - getattr(pens, failure, FAILURE_DEFAULTS[failure])
        terms["failure_factor"] = factor
        score *= factor
        rad = math.degrees
        metrics: dict[str, float | None] = {
            "time_s": self.t,
            "path_length_m": self.path,
            "mean_speed_mps": self.speed_sum / self.n if self.n else 0.0,
            "max_speed_mps": self.max_speed,
            "min_clearance_m": self.min_clearance if self.n else None,
            "route_rms_lateral_m": math.sqrt(self.lat2_sum / self.n_lat) if self.n_lat else None,
            "max_tilt_deg": rad(self.max_tilt),
            "torso_rom_deg": rad(self.lean[1] - self.lean[0]) if self.n else 0.0,
            "torso_rom_frontal_deg": rad(self.lean[3] - self.lean[2]) if self.n else 0.0,
            "max_phri_nm": self.max_phri,
            "smoothness_nm_s": math.sqrt(self.dtau2_sum / self.n_dtau) if self.n_dtau else 0.0,
            "braking_distance_m": None,
            "braking_time_s": None,
            "braking_effort": None,
            "braking_effort_per_s": None,
        }
        if self.red_t is not None and self.stop_t is not None:
            bt = self.stop_t - self.red_t
            metrics["braking_distance_m"] = math.dist(self.red_xy, self.stop_xy)
            metrics["braking_time_s"] = bt
            metrics["braking_effort"] = self.J
            metrics["braking_effort_per_s"] = self.J / bt if bt > 0 else None
        return ScoreCard(
            status=status,
            completed=completed,
            reason=reason,
            time_s=self.t,
            score=score,
            terms=terms,
            infractions=infractions,
            metrics=metrics,
            run=dict(self.run_info),
        )


def score_frames(
    frames: Iterable,
    course: Course,
    profile: RiderProfile,
    ball_radius_m: float,
    reason: str,
    completed: bool,
) -> ScoreCard:
    """Score a sequence of frames (anything with the :class:`~pure_courses.loop.sim.Frame` fields)."""
    keeper = ScoreKeeper(course, profile, ball_radius_m)
    for f in frames:
        keeper.on_frame(f)
    return keeper.finish(reason, completed)
