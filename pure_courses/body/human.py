"""A human braking model for the scripted rider on the braking test (SPEC.md §6.3, issue 17).

The idealised rider reacts to the red light at once and leans back to the end of its range. A
person does not: the light is seen a visual reaction time later (which varies from trial to
trial), the green phase is ridden at a self-selected acceleration (a held forward lean, so the
speed overshoots 1.4 m/s by what the device gains during the reaction), and the stop is a
controlled one — the rider aims at a deceleration and leans back as far as needed to keep to it,
up to a share of the backward range (the effort), moving the torso at a share of the body's
lean rate (which sets the hip torque used). The parameters (:class:`HumanBraking`) are named with
units; their defaults are the experienced pilot riders' (calibrated on the published pilot
facts only, rider_models/README.md), and :func:`derive_braking` gives novice values from stated
rules. The torso layer (§6.2) still adds the profile's ``reaction_delay_s`` to every decision.

Per run, :class:`BrakingRider` is the state machine the scripted policy calls once per tick on
the braking course: ``green`` → ``react`` (red, not yet seen) → ``brake`` → ``stopped``, or
``abort`` when the lane left is no more than the rider's own estimate of its stopping distance
(:meth:`BrakingRider.stop_distance`) before the light has turned red; ``cue`` records which of
the two began the stop.

A profile may carry an optional ``human`` section (:func:`parse_human_section`)::

    human:
      light_reaction_s: 0.30        # any HumanBraking field, overriding the derived value
      tuned:                        # written by `pure-courses tune`
        hacs3: {nu_p: 0.55, nu_i: 0.12, nu_z: 0.9}

Examples
--------
>>> exp = derive_braking("able_bodied", "experienced")
>>> nov = derive_braking("able_bodied", "novice")
>>> nov.light_reaction_s > exp.light_reaction_s, nov.brake_effort < exp.brake_effort
(True, True)
"""

from __future__ import annotations

import math
import random
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

__all__ = [
    "NOVICE_RULES",
    "WHEELCHAIR_RULES",
    "BrakingRider",
    "HumanBraking",
    "HumanSection",
    "age_reaction_s",
    "braking_for_profile",
    "derive_braking",
    "human_brake_lean",
    "start_human_braking",
]

NOMINAL_LEAN_FORWARD_RAD = math.radians(22.0)  # the tuning rider's forward range (gain scale)
TUNABLE = ("nu", "nu_p", "nu_i", "nu_z")
ACCEL_FILTER_S = 0.2  # [s] time constant of the acceleration the rider feels


@dataclass(frozen=True)
class HumanBraking:
    """How a rider rides the braking test. Defaults: the experienced pilot riders.

    Attributes
    ----------
    light_reaction_s : float
        Mean visual reaction time to the light turning red [s], before the decision to brake
        (the torso layer then adds the profile's ``reaction_delay_s``).
    light_reaction_sd_s : float
        Trial-to-trial standard deviation of that reaction time [s] (drawn from the run's seed).
    min_reaction_s : float
        Floor of a drawn reaction time [s] (no anticipation of the light).
    accel_mps2 : float
        Self-selected acceleration [m/s²]: while green the rider leans further (at
        ``accel_build_per_s``) only as long as the acceleration it feels (speed change,
        low-passed over :data:`ACCEL_FILTER_S`) is below this; a scheme that answers briskly
        is ridden with less lean.
    accel_lean_fraction : float
        Forward lean the rider starts from while green, as a share of the forward range [1].
    accel_ease_at : float
        Share of the threshold speed at which the rider eases off the firm lean (to
        ``accel_ease_hold`` of it, or the scripted speed loop's lean toward 1.15 x the
        threshold if more); with the reaction time and the device's lag this sets the
        overshoot past the threshold [1].
    accel_build_per_s : float
        How fast the rider leans further while it does not feel ``accel_mps2``, as a share of
        the forward range per second (up to the whole range); after ``accel_patience_s`` of
        green the same is added to what the speed loop asks (so a scheme that answers slowly
        still gets over the threshold) [1/s].
    accel_ease_hold : float
        Share of its lean the rider keeps once eased off (or the speed loop's, if more) [1].
    accel_stall_mps2 : float
        Once eased off, a felt acceleration below this before the light turns red makes the
        rider lean further (at ``accel_build_per_s``) [m/s²].
    accel_patience_s : float
        Green time after which the rider adds to the speed loop's lean [s].
    accel_lean_rate_fraction : float
        Share of the maximum lean rate used to lean into the acceleration [1].
    brake_decel_mps2 : float
        Deceleration the rider aims at once braking [m/s²].
    brake_effort : float
        Most backward lean used while braking, as a share of the backward range [1].
    brake_gain_rad_per_mps : float
        Backward lean per m/s of speed above the aimed-at speed profile, for the nominal
        forward range (scaled with the rider's range like the scripted speed loop) [rad/(m/s)].
    brake_lean_rate_fraction : float
        Share of the maximum lean rate the brake lean moves at; sets the hip torque used [1].
    lane_decel_mps2 : float
        Deceleration the rider counts on, once the device answers, when judging the lane left
        [m/s²] (see :meth:`BrakingRider.stop_distance`).
    device_lag_s : float
        Time the rider has learnt the device takes to answer a backward lean [s]: the ballbot
        first rolls on (faster) to tip back, so the speed does not fall for about this long.
    lane_margin_m : float
        Lane the rider keeps in hand beyond its own stopping-distance estimate [m].
    stop_speed_mps : float
        Below this speed the rider counts itself stopped and sits upright [m/s].
    """

    light_reaction_s: float = 0.24
    light_reaction_sd_s: float = 0.04
    min_reaction_s: float = 0.12
    accel_mps2: float = 0.4
    accel_lean_fraction: float = 0.5
    accel_ease_at: float = 0.95
    accel_stall_mps2: float = 0.2
    accel_ease_hold: float = 0.8
    accel_patience_s: float = 3.0
    accel_build_per_s: float = 0.3
    accel_lean_rate_fraction: float = 0.5
    brake_decel_mps2: float = 1.5
    brake_effort: float = 0.8
    brake_gain_rad_per_mps: float = 0.6
    brake_lean_rate_fraction: float = 0.7
    lane_decel_mps2: float = 1.5
    device_lag_s: float = 0.8
    lane_margin_m: float = 0.3
    stop_speed_mps: float = 0.05


# Units and allowed interval of every field (the profile's `human` section checks against them).
FIELD_RANGES: dict[str, tuple[str, float, float]] = {
    "light_reaction_s": ("s", 0.0, 2.0),
    "light_reaction_sd_s": ("s", 0.0, 0.5),
    "min_reaction_s": ("s", 0.0, 1.0),
    "accel_mps2": ("m/s^2", 0.05, 5.0),
    "accel_lean_fraction": ("1", 0.05, 1.0),
    "accel_ease_at": ("1", 0.0, 1.5),
    "accel_stall_mps2": ("m/s^2", 0.0, 5.0),
    "accel_ease_hold": ("1", 0.0, 1.0),
    "accel_patience_s": ("s", 0.0, 30.0),
    "accel_build_per_s": ("1/s", 0.0, 2.0),
    "accel_lean_rate_fraction": ("1", 0.05, 1.0),
    "brake_decel_mps2": ("m/s^2", 0.05, 5.0),
    "brake_effort": ("1", 0.05, 1.0),
    "brake_gain_rad_per_mps": ("rad/(m/s)", 0.0, 5.0),
    "brake_lean_rate_fraction": ("1", 0.05, 1.0),
    "lane_decel_mps2": ("m/s^2", 0.05, 5.0),
    "device_lag_s": ("s", 0.0, 3.0),
    "lane_margin_m": ("m", 0.0, 2.0),
    "stop_speed_mps": ("m/s", 0.005, 0.5),
}

# Novice = experienced pilot values changed by these factors (less practice: slower, less
# decisive). Stated rules, not fitted: see rider_models/README.md for the reasoning.
NOVICE_RULES: dict[str, float] = {
    "light_reaction_s": 1.25,  # unpractised stimulus-response mapping
    "light_reaction_sd_s": 1.5,  # less consistent from trial to trial
    "accel_mps2": 0.8,  # a more cautious acceleration
    "accel_lean_fraction": 0.8,
    "accel_lean_rate_fraction": 0.8,
    "brake_decel_mps2": 0.8,  # a gentler stop aimed at
    "brake_effort": 0.85,  # less of the range dared
    "brake_lean_rate_fraction": 0.75,  # slower, less decisive lean
}
# Manual wheelchair users: the same shares of their own, smaller, range, rate and torque (the
# body model carries the difference). An earlier gentler-acceleration rule left them short of
# 1.4 m/s in the lane (rider_models/README.md); no rule is needed for the pilot facts now.
WHEELCHAIR_RULES: dict[str, float] = {}
AGE_REACTION_FROM_Y = 50.0  # [y] simple reaction time changes little before this age ...
AGE_REACTION_S_PER_Y = 0.0015  # [s/y] ... and slows by about this much per year after it


def derive_braking(group: str, experience: str, base: HumanBraking | None = None) -> HumanBraking:
    """Braking parameters for a group and experience from the experienced pilot values.

    Wheelchair users get :data:`WHEELCHAIR_RULES` (otherwise the same shares of their own,
    smaller, range, rate and torque: the body model carries the difference); novices then get
    :data:`NOVICE_RULES` on top.
    """
    out = base or HumanBraking()
    if group == "manual_wheelchair_user":
        out = _scaled(out, WHEELCHAIR_RULES)
    if experience == "novice":
        out = _scaled(out, NOVICE_RULES)
    return out


def _scaled(params: HumanBraking, factors: Mapping[str, float]) -> HumanBraking:
    values = {}
    for key, factor in factors.items():
        _, lo, hi = FIELD_RANGES[key]
        values[key] = min(hi, max(lo, getattr(params, key) * factor))
    return replace(params, **values)


def age_reaction_s(age_y: float) -> float:
    """Extra visual reaction time [s] at ``age_y`` [y] (0 below :data:`AGE_REACTION_FROM_Y`)."""
    return max(0.0, age_y - AGE_REACTION_FROM_Y) * AGE_REACTION_S_PER_Y


# --------------------------------------------------------------------------------------------
# The profile section


@dataclass(frozen=True)
class HumanSection:
    """A profile's optional ``human`` section: braking overrides and tuned sensitivities.

    Attributes
    ----------
    overrides : tuple of (name, value)
        :class:`HumanBraking` fields given in the file (the rest are derived).
    tuned : tuple of (scheme, ((sensitivity, value), ...))
        Sensitivities ``pure-courses tune`` found for a scheme; runs with that scheme use them
        unless the CLI or a batch grid gives others.
    """

    overrides: tuple[tuple[str, float], ...] = ()
    tuned: tuple[tuple[str, tuple[tuple[str, float], ...]], ...] = ()

    def tuned_for(self, scheme: str) -> dict[str, float]:
        """The tuned sensitivities for ``scheme`` (lower case), or ``{}``."""
        return dict(dict(self.tuned).get(scheme.lower(), ()))

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = dict(self.overrides)
        if self.tuned:
            out["tuned"] = {s: dict(v) for s, v in self.tuned}
        return out


def braking_for_profile(profile: Any) -> HumanBraking:
    """The profile's braking parameters: derived from its group and experience, then the
    ``human`` section's overrides."""
    params = derive_braking(profile.group, profile.experience)
    section = getattr(profile, "human", None)
    if section is not None and section.overrides:
        params = replace(params, **dict(section.overrides))
    return params


# --------------------------------------------------------------------------------------------
# The per-run behaviour


class BrakingRider:
    """The braking test as a person rides it; one per run, called every rider tick.

    Parameters
    ----------
    params : HumanBraking
    profile : RiderProfile
    rng : random.Random
        The run's seeded generator; one draw gives this trial's reaction time.
    threshold_mps : float
        The indicator's speed threshold [m/s].
    """

    names = ("green", "react", "brake", "abort", "stopped")

    def __init__(
        self, params: HumanBraking, profile: Any, rng: random.Random, threshold_mps: float
    ):
        self.params = params
        self.threshold = threshold_mps
        lo, hi = profile.sagittal_range_rad
        self.lean_back_max = -params.brake_effort * (-lo)
        self.lean_back_body = lo
        self.rate_body = profile.torso.max_lean_rate_rad_s
        self.lean_accel = params.accel_lean_fraction * hi
        self.lean_fwd_max = hi
        rate = profile.torso.max_lean_rate_rad_s
        self.accel_rate = params.accel_lean_rate_fraction * rate
        self.brake_rate = params.brake_lean_rate_fraction * rate
        self.gain = params.brake_gain_rad_per_mps * hi / NOMINAL_LEAN_FORWARD_RAD
        self.delay = profile.reaction_delay_s
        draw = rng.gauss(params.light_reaction_s, params.light_reaction_sd_s)
        self.reaction_s = max(params.min_reaction_s, draw)
        self.state = "green"
        self.lean = 0.0  # the rider's own lean target, rate limited
        self.t_go: float | None = None
        self.t_last: float | None = None
        self.v_last = 0.0
        self.accel_f = 0.0  # [m/s²] the acceleration the rider feels (low-pass)
        self.extra = 0.0  # [share of the forward range] added to the firm lean while green
        self.late = 0.0  # ... and to the speed loop's lean after accel_patience_s
        self.lean_eased: float | None = None  # [rad] the lean kept once eased off
        self.cue: str | None = None  # what started the stop: "light" (red seen) or "lane"
        self.t_red: float | None = None
        self.t_brake: float | None = None
        self.v_brake = 0.0

    def stop_distance(self, speed: float) -> float:
        """The rider's own estimate of the lane [m] it needs to stop from ``speed`` [m/s]:
        rolling on through its reaction delay and the device's lag, then slowing at
        ``lane_decel_mps2``, plus ``lane_margin_m``."""
        p = self.params
        dead = self.delay + p.device_lag_s
        return speed * dead + speed**2 / (2.0 * p.lane_decel_mps2) + p.lane_margin_m

    def _toward(self, target: float, rate: float, dt: float) -> float:
        step = rate * dt
        d = target - self.lean
        self.lean += step if d > step else (-step if d < -step else d)
        return self.lean

    def lean_f(
        self,
        t: float,
        speed: float,
        red: bool,
        room: bool,
        lane_m: float,
        cruise_lean: float,
        dt: float,
    ) -> float:
        """Desired sagittal lean [rad] at time ``t`` [s] and ``speed`` [m/s].

        ``room``: the lane still leaves room to stop; ``lane_m`` [m]: what is left of it;
        ``cruise_lean`` [rad]: what the policy's speed loop asks for. Returns NaN once stopped
        (the caller's speed loop then holds still)."""
        p = self.params
        if self.state == "stopped":
            return math.nan
        if self.t_last is not None and t > self.t_last:  # felt acceleration, filtered
            a = (speed - self.v_last) / (t - self.t_last)
            self.accel_f += (a - self.accel_f) * min(1.0, (t - self.t_last) / ACCEL_FILTER_S)
        self.t_last, self.v_last = t, speed
        if self.state == "green":
            if red:
                self.state, self.t_red = "react", t
            elif not room:
                self.state, self.t_brake, self.v_brake = "abort", t, speed
                self.cue = "lane"
        if self.state == "react" and t - self.t_red >= self.reaction_s:
            self.state, self.t_brake, self.v_brake = "brake", t, speed
            self.cue = "light"
        if self.state in ("green", "react"):
            if self.t_go is None:
                self.t_go = t
            eased = speed >= p.accel_ease_at * self.threshold
            if self.state == "green":
                if self.accel_f < p.accel_mps2:  # not yet going as briskly as the rider likes
                    self.extra += p.accel_build_per_s * dt
                # Lean further when the speed stops growing short of the light (or a scheme
                # answers slowly): a person waiting for red does not settle below it.
                stalled = eased and self.accel_f < p.accel_stall_mps2
                if stalled or t - self.t_go > p.accel_patience_s:
                    self.late += p.accel_build_per_s * dt
            if not eased:
                firm = min(1.0, p.accel_lean_fraction + self.extra) * self.lean_fwd_max
                return self._toward(max(cruise_lean, firm), self.accel_rate, dt)
            if self.lean_eased is None:
                self.lean_eased = p.accel_ease_hold * self.lean
            # Eased: keep a share of the lean that got it here (the speed loop alone would
            # settle short of the light), plus what a stalled speed has added.
            ride = max(cruise_lean, self.lean_eased) + self.late * self.lean_fwd_max
            return self._toward(min(self.lean_fwd_max, ride), self.accel_rate, dt)
        if speed < p.stop_speed_mps:
            self.state = "stopped"
            return math.nan
        lane_short = lane_m < self.stop_distance(speed)
        if self.state == "abort" or lane_short:
            # The lane's end comes nearer than the aimed-at stop: as hard as the body allows.
            return self._toward(self.lean_back_body, self.rate_body, dt)
        # Keep to the aimed-at deceleration: lean back by the speed in excess of the plan.
        v_plan = max(0.0, self.v_brake - p.brake_decel_mps2 * (t - self.t_brake))
        target = max(self.lean_back_max, min(0.0, -self.gain * (speed - v_plan)))
        return self._toward(target, self.brake_rate, dt)


# --------------------------------------------------------------------------------------------
# The scripted policy's two hooks (kept here so scripted.py changes by two calls)

_PHASE = {
    "green": "ride",
    "react": "ride",
    "brake": "brake",
    "abort": "abort",
    "stopped": "stopped",
}


def start_human_braking(profile: Any, rng: random.Random, threshold_mps: float) -> BrakingRider:
    """The braking state machine for a run of ``profile`` (called from the policy's reset)."""
    return BrakingRider(braking_for_profile(profile), profile, rng, threshold_mps)


def human_brake_lean(policy: Any, p: Any, lean_f: float, dt: float) -> float:
    """The scripted policy's sagittal lean [rad] on the braking test this tick.

    ``lean_f`` is what the policy's speed loop asks for; it is kept once the rider has stopped
    (the loop then holds still at zero speed). The policy's ``phase`` follows the state.
    """
    remaining = policy.route.length - policy.s
    human: BrakingRider = policy.human
    room = remaining > human.stop_distance(p.speed)
    lean = human.lean_f(p.t, p.speed, any(p.indicator_red), room, remaining, lean_f, dt)
    policy.phase = _PHASE[human.state]
    return lean_f if math.isnan(lean) else lean
