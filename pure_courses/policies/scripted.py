"""The scripted rider (SPEC.md §6.3): route following, speed plan, gap acceptance, braking test.

A feedback rider on what it perceives (own pose and speed, the course, the indicator colour and
the projected obstacles), deciding a desired torso lean and twist at 100 Hz; the torso layer
(§6.2) then gives it the same body as every other policy. Its parts, with the gains of
:class:`ScriptedGains`:

* **Route** — the course route with its corners rounded by the largest fillet the free space
  allows (:class:`~pure_courses.policies.route.RiderRoute`); ``s`` is the arc length along it and
  ``e`` the cross-track error (positive to the left of travel).
* **Speed plan** ``v_plan(s) = min(v_cruise, v_curve, v_clear)`` with the curve limit
  ``v_curve = min(sqrt(a_lat R), omega_max R)`` (``omega_max`` also kept to half of what the
  rider's twist range can spin), the clearance limit ``v_clear = c / T_clear`` (``c``: free space
  from the footprint's edge to the nearest wall or tape on the route), a stop at the route's end
  (the goal), and a backward pass ``v(s)^2 <= v(s')^2 + 2 a_plan (s' - s)`` so the rider slows
  *before* corners, narrow parts and the goal. The device answers a lean only after about a
  second (the ballbot first rolls back to tip forward), so the plan is read ``v T_preview``
  ahead, and the speed asked for rises at most at ``a_start``.
* **Translation** (path frame, then rotated into the body frame — the device answers a lean the
  same way in both planes): along the path ``u_s = K_p (v_ref - v_s) + g v_ref``, where ``g``
  [rad per m/s] is the cruise lean the rider has learnt so far (``dg/dt = K_i clip(v_ref - v_s)
  / max(v_ref, v_floor)``, only inside the range of motion: an integral that scales with the
  speed asked for, so it neither winds up while starting nor holds a forward lean while
  braking); across it a PD on the cross-track error ``u_n = -K_v (v_n + e / T_lat)``. The lean
  vector ``(u_s, u_n)`` rotated by the heading gives the sagittal and frontal lean, each clipped
  to its range. Gains are for the nominal rider and scale with the rider's forward range
  (``zeta_fwd / 22°``): the same speed error asks for the same share of the range.
* **Heading** — ``route_heading: follow``: the twist spins the device along the path, and the
  body-frame velocity turns with it (a coordinated turn). Feed-forward of the path's yaw rate
  ``kappa v`` at ``s + v T_lag`` plus feedback on the heading error predicted one lag ahead:
  ``delta = kappa v / G_z + K_psi wrap(psi_path(s + v T_lag) - psi - T_lag psi_dot)``, with
  ``G_z`` the yaw rate per held twist (:data:`YAW_RATE_PER_TWIST`), ``T_lag = T_reaction +
  0.6 T_twist`` and ``K_psi = 0.5 / (G_z (T_reaction + T_twist))`` from the profile; clipped to
  the twist range. ``hold``: the start heading is kept and the route is ridden sideways.
* **Gap acceptance** for projected obstacles, on tracks at any angle to the route: at reset,
  from each obstacle's known track, speed and phase, the route is cut into stretches of
  :data:`~pure_courses.policies.route.STRETCH_M` where the obstacle's shape grown by the footprint
  and ``gap_margin`` can cover the device centre, each with *when* it does over one period;
  stretches closer than ``merge_gap`` (no room to wait between them) form one region
  (:func:`~pure_courses.policies.route.crossing_regions`). Within ``commit_distance`` of a region
  the rider commits only if, leaving now, every stretch stays free from the earliest time it
  could get there (no dead time, ``gap_fast_accel`` to cruise) to the latest it could be off it
  (a dead time, then ``gap_accel`` to ``gap_slow_factor`` x the planned speed), with
  ``gap_time_margin`` either side. Until then it plans to stop ``wait_backoff`` short of the
  region and holds that point (a position hold that backs out of the region if it has crept
  in): it never waits on a stretch an obstacle will sweep.
* **Braking test** (``finish: stop_after_indicator``): lean fully forward to get going, then
  ride the speed loop toward ``1.15 x`` the indicator's threshold so the speed creeps over it;
  when the light turns red lean back to the end of the range of motion (as hard as the body
  allows) until stopped, then sit upright and hold still. If the end of the route comes within
  the stopping distance ``v^2 / (2 a_abort)`` plus a margin before the light has turned red (a
  scheme that cannot reach the threshold in the lane), the rider brakes the same way anyway
  rather than leave the lane. This is the idealised rider (``braking="ideal"``); by default
  the braking test is ridden by the human braking model of :mod:`pure_courses.body.human`
  (reaction time, self-selected acceleration, a share of the range).

During the first :data:`SETTLE_S` the rider sits upright (the seat tares its load cell then).
Lean noise with the profile's standard deviation, from the run's seeded generator, is added to
both leans (kept within the range of motion).

Examples
--------
>>> from pure_courses.course import load_course
>>> from pure_courses.paths import courses_dir
>>> from pure_courses.body import nominal_profile
>>> from pure_courses.policies import make_policy
>>> from pure_courses.loop.sim import Simulation
>>> sim = Simulation(load_course(courses_dir() / "turn-left-0.9.yaml"), nominal_profile(),
...                  make_policy("scripted"))
>>> result = sim.run()
>>> result.reason, result.gates_passed
('goal', [0, 1])
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass, replace

import numpy as np

from pure_courses.body.human import human_brake_lean, start_human_braking
from pure_courses.body.profile import RiderProfile
from pure_courses.loop.perception import Perception, Policy
from pure_courses.policies.route import CrossingRegion, RiderRoute, crossing_regions

__all__ = ["ScriptedGains", "ScriptedPolicy"]

SETTLE_S = 0.5  # [s] upright at the start while the seat tares (SensorConfig.tare_s)
RIDER_DT_S = 0.01  # [s] nominal decision period (100 Hz); the actual one is measured
NOMINAL_LEAN_FORWARD_RAD = math.radians(22.0)  # the tuning rider's forward range of motion
# Steady yaw rate per held twist under the spin law, nu_z k1z / (nu_z k2z + b_z) ≈ 2.9 (rad/s)/rad
# for nu_z 0.7-1 (SPEC.md §5.3): what a rider has learnt about spinning the device.
YAW_RATE_PER_TWIST = 2.9  # [(rad/s) / rad]


@dataclass(frozen=True)
class ScriptedGains:
    """Named gains and limits of the scripted rider (SI units; see the module docstring)."""

    # Speed plan
    a_plan_mps2: float = 0.45  # [m/s^2] deceleration the plan allows
    a_lat_mps2: float = 0.5  # [m/s^2] lateral acceleration in curves
    yaw_rate_max_rad_s: float = 0.8  # [rad/s] yaw rate the rider is willing to turn at
    clearance_time_s: float = 0.2  # [s] T_clear: v_clear = clearance / T_clear
    a_start_mps2: float = 1.0  # [m/s^2] the speed asked for rises at most this fast
    v_min_mps: float = 0.12  # [m/s] the plan never asks for less, except to stop
    preview_s: float = 0.8  # [s] how far ahead (times speed) the plan is read
    stop_speed_mps: float = 0.03  # [m/s] below this the rider is stopped
    # Path loop
    lateral_time_s: float = 1.0  # [s] T_lat: cross-track PD zero, K_e = K_v / T_lat
    kv_cross_rad_per_mps: float = 0.2  # [rad / (m/s)] K_v, cross-track speed
    # Velocity loops, for the nominal forward range of motion
    kp_rad_per_mps: float = 0.22  # [rad / (m/s)]
    ki_rad_per_m: float = 0.2  # [rad / m] learning rate of the cruise lean (at 1 m/s)
    learn_band_mps: float = 0.15  # [m/s] speed errors are clipped to this while learning
    learn_speed_floor_mps: float = 0.3  # [m/s]
    cruise_gain_max: float = 0.15  # [rad / (m/s)] most cruise lean per speed learnt
    # Heading loop: crossover omega_c = bandwidth_factor / (reaction delay + twist time const.)
    heading_bandwidth_factor: float = 0.5
    heading_predict: float = 1.0  # share of the lag the heading is predicted ahead
    twist_use_fraction: float = 0.5  # the plan keeps the feed-forward twist within this x range
    twist_lag_share: float = 0.6  # of the twist time constant, counted in the heading lag
    # Gap acceptance
    gap_margin_m: float = 0.15  # [m] extra distance kept from a projected obstacle
    gap_time_margin_s: float = 0.6  # [s] the zone must stay free this much longer
    gap_dead_time_s: float = 0.6  # [s] before the device answers a lean (prediction)
    gap_accel_mps2: float = 0.7  # [m/s^2] acceleration assumed in the prediction
    wait_backoff_m: float = 0.2  # [m] stop this far before a crossing zone
    a_wait_mps2: float = 0.2  # [m/s^2] deceleration planned for a stop before a zone
    wait_reaction_s: float = 0.6  # [s] times speed: distance lost before the device slows
    commit_distance_m: float = 1.5  # [m] decide to cross only this close to the zone
    merge_gap_m: float = 1.0  # [m] crossing stretches closer than this are one region
    gap_fast_accel_mps2: float = 1.0  # [m/s^2] the earliest the device could reach a stretch
    gap_slow_factor: float = 0.85  # of the planned speed: the latest it could leave one
    gap_slow_floor_mps: float = 0.3  # [m/s] the slow estimate never assumes less
    hold_gain_per_s: float = 2.0  # [1/s] speed asked per metre past the waiting point
    back_speed_mps: float = 0.5  # [m/s] most speed asked backwards to get out of a region
    # Braking test
    brake_test_speed_factor: float = 1.15  # ride at this x the indicator threshold
    brake_test_lean_fraction: float = 1.0  # of the forward range, at least, ...
    brake_test_firm_until: float = 0.7  # ... until this x the threshold speed
    abort_decel_mps2: float = 0.6  # [m/s^2] braking assumed when checking the lane ahead
    abort_margin_m: float = 0.3  # [m] brake anyway when the lane left is this near the limit


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class ScriptedPolicy(Policy):
    """Route-following feedback rider; see the module docstring for its loops.

    Parameters
    ----------
    cruise_speed_mps : float, optional
        Overrides the profile's preferred cruise speed [m/s].
    gains : ScriptedGains, optional
        Overrides the default gains.
    braking : {"human", "ideal"}
        On the braking test: the human braking model (:mod:`pure_courses.body.human`,
        default) or the idealised rider (no reaction time, full backward lean).
    **overrides
        Single gains by name, e.g. ``ScriptedPolicy(a_plan_mps2=0.2)``.

    Attributes
    ----------
    phase : str
        ``settle``, ``ride``, ``wait`` (short of a crossing zone), ``brake``, ``abort`` (the
        braking test's lane ran out before the light turned red) or ``stopped``.
    """

    name = "scripted"

    def __init__(
        self,
        cruise_speed_mps: float | None = None,
        gains: ScriptedGains | None = None,
        braking: str = "human",
        **overrides: float,
    ):
        if braking not in ("human", "ideal"):
            raise ValueError(f"braking: expected 'human' or 'ideal', got {braking!r}")
        self.braking_model = braking
        self.cruise_override = cruise_speed_mps
        self.gains = replace(gains or ScriptedGains(), **overrides)
        self._route_cache: dict[int, tuple[object, RiderRoute]] = {}
        self.phase = "settle"

    # ------------------------------------------------------------------ setup
    def reset(self, perception: Perception, profile: RiderProfile, rng: random.Random) -> None:
        """Build the route, speed plan and crossing zones for the course; derive the gains from
        the profile."""
        g = self.gains
        course = perception.course
        self.profile = profile
        self.rng = rng if rng is not None else random.Random(0)
        cached = self._route_cache.get(id(course))
        if cached is None or cached[0] is not course:
            cached = (course, RiderRoute(course))
            self._route_cache = {id(course): cached}
        self.route = route = cached[1]
        self.course = course
        self.braking_test = course.finish == "stop_after_indicator" and bool(course.indicators)
        cruise = self.cruise_override or profile.cruise_speed_mps
        if self.braking_test:
            threshold = max(ind.threshold_mps for ind in course.indicators)
            cruise = max(cruise, g.brake_test_speed_factor * threshold)
            self.threshold = threshold
        else:
            self.threshold = math.inf
        self.cruise = cruise
        self.human = None
        if self.braking_test and self.braking_model == "human":
            self.human = start_human_braking(profile, self.rng, self.threshold)
        yaw_rate_max = min(
            g.yaw_rate_max_rad_s,
            g.twist_use_fraction * profile.torso.twist_rad * YAW_RATE_PER_TWIST,
        )
        self.plan = self._speed_plan(route, cruise, yaw_rate_max)
        self.zones = self._regions(route)
        scale = profile.torso.lean_forward_rad / NOMINAL_LEAN_FORWARD_RAD
        self.kp = g.kp_rad_per_mps * scale
        self.ki = g.ki_rad_per_m * scale
        self.kv_cross = g.kv_cross_rad_per_mps * scale
        self.ke_cross = g.kv_cross_rad_per_mps * scale / g.lateral_time_s
        self.sag_lo, self.sag_hi = profile.sagittal_range_rad
        self.fro_lo, self.fro_hi = profile.frontal_range_rad
        self.twist_max = profile.torso.twist_rad
        twist_tc = profile.torso.twist_time_constant_s
        self.k_psi = g.heading_bandwidth_factor / (
            YAW_RATE_PER_TWIST * (profile.reaction_delay_s + twist_tc)
        )
        # [s] from a decision to the spin answering: the heading is read this far ahead.
        self.yaw_lag = profile.reaction_delay_s + g.twist_lag_share * twist_tc
        self.noise = profile.noise.lean_rad
        self.hold_heading = course.route_heading == "hold"
        self.psi0 = course.start.heading_rad
        self.cruise_gain = 0.0
        self.hint = 0
        self.t_last = None
        self.phase = "settle"
        self.s = 0.0
        self.e = 0.0
        self.v_ref = 0.0

    def _speed_plan(self, route: RiderRoute, cruise: float, yaw_rate_max: float) -> list[float]:
        g = self.gains
        kappa = np.abs(route.curvature)
        radius = np.where(kappa > 1e-9, 1.0 / np.maximum(kappa, 1e-9), np.inf)
        v_curve = np.minimum(np.sqrt(g.a_lat_mps2 * radius), yaw_rate_max * radius)
        v_clear = np.maximum(route.clearance, 0.0) / g.clearance_time_s
        v = np.minimum.reduce([np.full_like(route.s, cruise), v_curve, v_clear])
        v = np.maximum(v, g.v_min_mps)
        if not self.braking_test:
            v[-1] = 0.0  # stop at the goal
        for i in range(len(v) - 2, -1, -1):  # never faster than braking to what lies ahead
            ds = route.s[i + 1] - route.s[i]
            v[i] = min(v[i], math.sqrt(v[i + 1] ** 2 + 2.0 * g.a_plan_mps2 * ds))
        return v.tolist()

    def _regions(self, route: RiderRoute) -> list[CrossingRegion]:
        """Where and when the projected obstacles (their known tracks and motion) sweep the
        route, grown by the footprint and the margin (:func:`crossing_regions`)."""
        g = self.gains
        return crossing_regions(
            route,
            self.course.projected_obstacles,
            self.course.footprint_m + g.gap_margin_m,
            g.merge_gap_m,
        )

    # ------------------------------------------------------------------ per tick
    def decide(self, p: Perception) -> tuple[float, float, float]:
        """Desired ``(lean_f, lean_l, twist)`` [rad] for this tick."""
        dt = RIDER_DT_S if self.t_last is None else max(1e-6, p.t - self.t_last)
        self.t_last = p.t
        if p.t < SETTLE_S:
            self.phase = "settle"
            return (0.0, 0.0, 0.0)
        route, g = self.route, self.gains
        proj = route.project(p.x, p.y, self.hint)
        self.hint = proj.i
        self.s, self.e = proj.s, proj.e
        # Typed: C doubles where the module is compiled.
        tx: float = proj.tx
        ty: float = proj.ty
        nx: float = -ty
        ny: float = tx
        vx: float = p.vx
        vy: float = p.vy
        v_along: float = vx * tx + vy * ty
        v_cross: float = vx * nx + vy * ny
        speed: float = max(0.0, v_along)
        v_ref: float = min(self._v_ref(p, proj.s, speed), self.v_ref + g.a_start_mps2 * dt)
        self.v_ref = v_ref
        # Along the path: proportional on the speed error plus the learnt cruise lean.
        # Across it: PD on the cross-track error.
        err: float = v_ref - v_along
        u_along: float = self.kp * err + self.cruise_gain * v_ref
        u_cross: float = -self.kv_cross * v_cross - self.ke_cross * proj.e
        # The device answers a lean the same way in both planes: rotate the lean vector from
        # the path frame into the body frame.
        ux: float = u_along * tx + u_cross * nx
        uy: float = u_along * ty + u_cross * ny
        psi: float = p.psi
        c: float = math.cos(psi)
        s: float = math.sin(psi)
        want_f: float = c * ux + s * uy
        want_l: float = -s * ux + c * uy
        lean_f: float = min(self.sag_hi, max(self.sag_lo, want_f))
        lean_l: float = min(self.fro_hi, max(self.fro_lo, want_l))
        if lean_f == want_f and lean_l == want_l and v_ref > g.v_min_mps:
            # Learn the lean a speed takes (anti-windup: only inside the range of motion, and
            # from a clipped error, so start-up transients do not wind it up).
            band = g.learn_band_mps
            rate = self.ki * max(-band, min(band, err)) / max(v_ref, g.learn_speed_floor_mps)
            self.cruise_gain = max(0.0, min(g.cruise_gain_max, self.cruise_gain + rate * dt))
        if self.human is not None:
            lean_f = human_brake_lean(self, p, lean_f, dt)
        elif self.braking_test:
            lean_f = self._braking(p, lean_f)
        twist = self._twist(p, proj.s, speed)
        if self.noise > 0.0:  # the rider's own unsteadiness, kept within the range of motion
            lean_f = min(self.sag_hi, max(self.sag_lo, lean_f + self.rng.gauss(0.0, self.noise)))
            lean_l = min(self.fro_hi, max(self.fro_lo, lean_l + self.rng.gauss(0.0, self.noise)))
        return (lean_f, lean_l, twist)

    def _v_ref(self, p: Perception, s: float, speed: float) -> float:
        g = self.gains
        if self.phase in ("brake", "abort", "stopped"):
            return 0.0
        ahead = s + speed * g.preview_s
        v = self.plan[self.route.index_at(ahead)]
        self.phase = "ride"
        for region in self.zones:
            if region.committed or s > region.s_out:
                continue
            if s >= region.s_in - g.commit_distance_m and self._gap_ok(p, region, s, speed):
                region.committed = True
                continue
            v = min(v, self._hold_before(region, s, speed))
            break
        return v

    def _hold_before(self, region: CrossingRegion, s: float, speed: float) -> float:
        """Speed [m/s] that stops the device ``wait_backoff`` short of ``region`` and holds it
        there: an approach that can still stop, then a position hold that backs out of the
        region (never waits on it)."""
        g = self.gains
        stop_at = region.s_in - g.wait_backoff_m
        room = stop_at - s - speed * g.wait_reaction_s
        if s >= stop_at - g.wait_backoff_m:
            self.phase = "wait"
        if room >= 0.0:
            return math.sqrt(2.0 * g.a_wait_mps2 * room)
        return max(-g.back_speed_mps, g.hold_gain_per_s * room)

    def _gap_ok(self, p: Perception, region: CrossingRegion, s: float, speed: float) -> bool:
        """Whether the device, leaving now, is off every stretch of the region whenever its
        obstacle sweeps it: each stretch must stay free from the earliest time the device could
        reach it to the latest it could leave it, with the time margin either side."""
        g = self.gains
        i0 = self.route.index_at(s)
        i1 = self.route.index_at(region.s_out)
        v_plan = min(self.plan[i0 : i1 + 1], default=self.cruise)
        v_slow = max(g.gap_slow_floor_mps, g.gap_slow_factor * min(self.cruise, v_plan))
        v_fast = max(self.cruise, speed)
        for z in region.stretches:
            if z.s_out < s:
                continue
            t_in = self._time_to_reach(z.s_in - s, speed, v_fast)
            t_out = self._time_to_cover(z.s_out - s, speed, v_slow)
            if z.is_blocked(p.t + t_in - g.gap_time_margin_s, p.t + t_out + g.gap_time_margin_s):
                return False
        return True

    def _time_to_reach(self, d: float, v0: float, v_max: float) -> float:
        """Earliest time [s] to travel ``d`` [m] from speed ``v0``: no dead time, accelerating
        at ``gap_fast_accel`` to ``v_max`` [m/s]."""
        if d <= 0.0:
            return 0.0
        a = self.gains.gap_fast_accel_mps2
        d_acc = max(0.0, v_max**2 - v0**2) / (2.0 * a)
        if d <= d_acc:
            return (math.sqrt(v0**2 + 2.0 * a * d) - v0) / a
        return max(0.0, v_max - v0) / a + (d - d_acc) / v_max

    def _time_to_cover(self, d: float, v0: float, v_max: float) -> float:
        """Conservative time [s] to travel ``d`` [m] from speed ``v0``: a dead time at ``v0``,
        then constant acceleration to ``v_max`` [m/s]."""
        g = self.gains
        t = g.gap_dead_time_s
        d -= v0 * t
        if d <= 0.0:
            return t
        a = g.gap_accel_mps2
        v_max = max(v_max, v0)
        d_acc = (v_max**2 - v0**2) / (2.0 * a)
        if d <= d_acc:
            return t + (math.sqrt(v0**2 + 2.0 * a * d) - v0) / a
        return t + (v_max - v0) / a + (d - d_acc) / v_max

    def _braking(self, p: Perception, lean_f: float) -> float:
        g = self.gains
        if self.phase == "stopped":
            return lean_f
        if not any(p.indicator_red) and self.phase != "abort":
            remaining = self.route.length - self.s
            if remaining > p.speed**2 / (2.0 * g.abort_decel_mps2) + g.abort_margin_m:
                # Accelerate past the threshold: a firm lean to get going, then the speed loop,
                # so that the speed creeps over the threshold rather than shooting past it.
                if p.speed < g.brake_test_firm_until * self.threshold:
                    return max(lean_f, g.brake_test_lean_fraction * self.sag_hi)
                return lean_f
            self.phase = "abort"  # the lane runs out before the light turned red: stop anyway
        if self.phase != "abort":
            self.phase = "brake"
        if p.speed > g.stop_speed_mps:
            return self.sag_lo  # as hard as the body allows
        self.phase = "stopped"  # upright, then the speed loop holds it still
        return 0.0

    def _twist(self, p: Perception, s: float, speed: float) -> float:
        g = self.gains
        lag: float = self.yaw_lag
        yaw_rate_ff: float = 0.0
        psi_d: float
        if self.hold_heading:
            psi_d = self.psi0
        else:
            s_ff: float = s + lag * speed
            psi_d = self.route.heading_at(s_ff)
            yaw_rate_ff = self.route.curvature_at(s_ff) * speed
        # Compare where the heading will be one lag from now with where the path will be.
        psi_pred: float = p.psi + g.heading_predict * lag * p.psi_dot
        twist: float = yaw_rate_ff / YAW_RATE_PER_TWIST + self.k_psi * _wrap(psi_d - psi_pred)
        tmax: float = self.twist_max
        return tmax if twist > tmax else (-tmax if twist < -tmax else twist)
