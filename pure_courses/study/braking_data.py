"""The braking study's settings, the rider's bounds and the results of one condition
(:mod:`pure_courses.study.braking` solves them)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from pure_courses.body import RiderProfile
from pure_courses.model import OmniwheelMap
from pure_courses.model.params import BallbotParams
from pure_courses.study.options import StudyError

__all__ = ["COLLOCATIONS", "ConditionResult", "Cruise", "RiderBounds", "StudyConfig", "Trajectory"]

COLLOCATIONS = ("trapezoidal", "hermite-simpson")

# Decision-variable scales [phi rad, theta rad, zeta rad, phi_dot rad/s, theta_dot, zeta_dot].


@dataclass(frozen=True)
class StudyConfig:
    """Formulation and solver settings of the braking study (SPEC §14).

    Attributes
    ----------
    cruise_speed_mps : float
        Speed at the red light [m/s].
    t_min_s, t_max_s : float
        Bounds of the free final time [s].
    nodes_per_second : float
        Collocation intervals per second of ``t_max_s`` [1/s]: ``N = ceil(nps * t_max)``.
    collocation : {"trapezoidal", "hermite-simpson"}
    lane_length_m : float
        Desired braking distance, ``phi_max = lane_length_m / r`` in J [m].
    stop_speed_mps : float
        Braking ends at the first instant the speed is below this [m/s] (SPEC §10).
    fall_tilt_deg : float
        Bound on the chassis tilt (the fall criterion of SPEC §9) [deg].
    hip_torque_max_nm : float, optional
        Override of the hip-torque bound ``|tau_R| <= tau_R_max`` [N m] (default: the
        profile's maximum torso torque). Only the constraint changes; ``R`` keeps the profile's
        maximum torque.
    max_iter : int
        IPOPT iteration limit.
    tol : float
        IPOPT convergence tolerance.
    """

    cruise_speed_mps: float = 1.4
    t_min_s: float = 0.5
    t_max_s: float = 6.0
    nodes_per_second: float = 20.0
    collocation: str = "trapezoidal"
    lane_length_m: float = 4.8
    stop_speed_mps: float = 0.05
    fall_tilt_deg: float = 25.0
    hip_torque_max_nm: float | None = None
    max_iter: int = 1000
    tol: float = 1e-8

    def __post_init__(self) -> None:
        if self.collocation not in COLLOCATIONS:
            raise StudyError(
                f"unknown collocation {self.collocation!r}; valid: {', '.join(COLLOCATIONS)}"
            )
        if not self.nodes_per_second > 0:
            raise StudyError(f"nodes per second must be > 0, got {self.nodes_per_second}")
        if not 0 < self.t_min_s < self.t_max_s:
            raise StudyError(f"need 0 < t_min < t_max, got {self.t_min_s}, {self.t_max_s}")

    @property
    def intervals(self) -> int:
        """Number of collocation intervals ``N``."""
        return max(2, math.ceil(self.nodes_per_second * self.t_max_s - 1e-9))


@dataclass(frozen=True)
class RiderBounds:
    """The rider's bounds and J weights, from a profile (SPEC §10, §14). SI units."""

    lean_min_rad: float  # -lean_backward
    lean_max_rad: float  # +lean_forward
    tau_R_max_nm: float  # tau_R,max in R (the profile's maximum torso torque)
    hip_torque_bound_nm: float  # the constraint |tau_R| <= bound (default tau_R_max_nm)
    tau_max_nm: float  # single-axis planar motor limit
    tau_p_ref_nm: float  # normalises tau_tilde
    zeta_rom_rad: float  # Q weight of zeta
    zeta_dot_max_rad_s: float  # Q weight of zeta_dot
    phi_max_rad: float  # Q weight of phi - phi_0

    @classmethod
    def from_profile(
        cls,
        profile: RiderProfile,
        params: BallbotParams,
        lane_length_m: float = 4.8,
        hip_torque_bound_nm: float | None = None,
    ) -> RiderBounds:
        """Bounds of ``profile`` on ``params``; ``hip_torque_bound_nm`` overrides the hip-torque
        constraint (default: the profile's maximum torso torque)."""
        lo, hi = profile.sagittal_range_rad
        tau_max = profile.torso.max_torque_nm
        return cls(
            lean_min_rad=lo,
            lean_max_rad=hi,
            tau_R_max_nm=tau_max,
            hip_torque_bound_nm=tau_max if hip_torque_bound_nm is None else hip_torque_bound_nm,
            tau_max_nm=OmniwheelMap(params).single_axis_limit_nm,
            tau_p_ref_nm=profile.tau_p_ref_nm,
            zeta_rom_rad=profile.lean_rom_rad,
            zeta_dot_max_rad_s=profile.torso.max_lean_rate_rad_s,
            phi_max_rad=lane_length_m / params.planar.r,
        )


@dataclass(frozen=True)
class Cruise:
    """Steady cruise at ``phi_dot`` with all accelerations zero (``tau = 0`` without friction)."""

    theta: float  # chassis tilt [rad]
    zeta: float  # torso lean [rad]
    tau_R: float  # hip torque [N m]
    phi_dot: float  # ball rate [rad/s]
    feasible: bool
    reason: str = ""


@dataclass
class Trajectory:
    """An optimal braking trajectory on the collocation points.

    ``x`` has rows ``[phi, theta, zeta, phi_dot, theta_dot, zeta_dot]`` per point; ``tau_R`` and
    ``tau`` are the hip and drivetrain torques [N m] at the points, ``t`` the times [s];
    ``tau_R_cruise`` is the hip torque of the cruise before the red light (the hip torque may
    jump at ``t = 0``: the rider reacts at once, and no torque-rate limit is modelled).
    """

    t: np.ndarray
    x: np.ndarray
    tau_R: np.ndarray
    tau: np.ndarray
    collocation: str
    tau_R_cruise: float
    ball_radius_m: float

    @property
    def position_m(self) -> np.ndarray:
        """Ball travel ``s = r (phi - phi_0)`` [m]."""
        return self.ball_radius_m * self.x[:, 0]

    @property
    def speed_mps(self) -> np.ndarray:
        """Ball speed ``r phi_dot`` [m/s]."""
        return self.ball_radius_m * self.x[:, 3]

    def hip_torque_at(self, t: float) -> float:
        """Hip torque [N m] at time ``t`` [s], interpolated as the transcription assumes:
        piecewise linear (trapezoidal) or piecewise quadratic through knot, midpoint and knot
        (Hermite–Simpson); held at the end value after ``T``."""
        tt, u = self.t, self.tau_R
        if t >= tt[-1]:
            return float(u[-1])
        if t <= tt[0]:
            return float(u[0])
        if self.collocation == "trapezoidal":
            return float(np.interp(t, tt, u))
        k = min(int(np.searchsorted(tt[::2], t, side="right")) - 1, (len(tt) - 1) // 2 - 1)
        t0, t2 = tt[2 * k], tt[2 * k + 2]
        s = (t - t0) / (t2 - t0)
        u0, um, u2 = u[2 * k], u[2 * k + 1], u[2 * k + 2]
        return float(u0 * (2 * s - 1) * (s - 1) + 4 * um * s * (1 - s) + u2 * s * (2 * s - 1))


@dataclass
class ConditionResult:
    """One condition (scheme x sensitivity) of the study: a row of ``conditions.csv``.

    ``failed`` is ``""`` when feasible, ``"cruise"`` when the cruise is outside the rider's
    bounds and ``"stop"`` when no stop within the bounds was found. Metrics are NaN when
    infeasible. ``rom_deg`` is ``max zeta - min zeta`` (the cruise lean included; the extremes are
    ``lean_forward_deg`` and ``lean_back_deg``), ``max_tau_p_nm`` is ``max |tau_p| = max |tau_R|``
    (the cruise included). Braking distance and time run to the first instant the speed is below
    ``stop_speed_mps``; J is integrated to the free final time ``final_time_s``. ``start`` tells
    whether the kept solution came from a neighbour (``warm``) or the cold guess.
    """

    scheme: str
    nu: float
    feasible: bool
    failed: str = ""
    reason: str = ""
    J: float = math.nan
    rom_deg: float = math.nan
    lean_forward_deg: float = math.nan
    lean_back_deg: float = math.nan
    max_tau_p_nm: float = math.nan
    braking_distance_m: float = math.nan
    braking_time_s: float = math.nan
    final_time_s: float = math.nan
    cruise_lean_deg: float = math.nan
    cruise_tilt_deg: float = math.nan
    cruise_tau_p_nm: float = math.nan
    max_tilt_deg: float = math.nan
    max_lean_rate_deg_s: float = math.nan
    max_tau_nm: float = math.nan
    active_bounds: str = ""
    status: str = ""
    start: str = ""
    iterations: int = 0
    solve_time_s: float = 0.0
    trajectory: Trajectory | None = field(default=None, repr=False)
    _warm: dict[str, np.ndarray] | None = field(default=None, repr=False)

    CSV_FIELDS = (
        "scheme",
        "nu",
        "feasible",
        "failed",
        "J",
        "rom_deg",
        "lean_forward_deg",
        "lean_back_deg",
        "max_tau_p_nm",
        "braking_distance_m",
        "braking_time_s",
        "final_time_s",
        "cruise_lean_deg",
        "cruise_tilt_deg",
        "cruise_tau_p_nm",
        "max_tilt_deg",
        "max_lean_rate_deg_s",
        "max_tau_nm",
        "active_bounds",
        "status",
        "start",
        "iterations",
        "solve_time_s",
        "reason",
    )

    def row(self) -> dict[str, Any]:
        """The CSV row: the fields of :attr:`CSV_FIELDS`."""
        return {k: getattr(self, k) for k in self.CSV_FIELDS}
