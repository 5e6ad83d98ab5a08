"""Braking study (SPEC §14): the rider's optimal torso torque to stop from a cruise, by direct
collocation in CasADi + IPOPT, for each scheme and sensitivity.

For a scheme (HICS1, HICS2, HACS1) and a sensitivity ``nu`` the controller of SPEC §5 is fixed and
the rider's hip torque ``tau_R(t)`` is the free input of the sagittal closed loop
``x_dot = f(x, tau_R; nu)`` (:mod:`pure_courses.study.symbolic`: frictionless, PI off, no TES
filter). The optimal control problem::

    minimise   J = int_0^T (s_hat' Q s_hat + u_hat' R u_hat) dt        (raw J, SPEC §10)
               s_hat = [zeta, theta, phi - phi_0, zeta_dot, theta_dot, phi_dot],  u_hat = [tau_R, tau]
               Q = diag(1/zeta_ROM^2, 0, 1/phi_max^2, 1/zeta_dot_max^2, 0, 0)
               R = diag(1/tau_R_max^2, 0),   phi_max = lane length / r
    over       x(t), tau_R(t), T and the cruise (theta_c, zeta_c, tau_Rc)
    subject to x_dot = f(x, tau_R; nu)                   (closed loop, at every collocation point)
               x(0) = [0, theta_c, zeta_c, v_c / r, 0, 0],  f(x(0), tau_Rc)[3:] = 0   (cruise)
               x(T)[3:] = 0,  f(x(T), tau_R(T))[3:] = 0                            (at rest)
               T in [t_min, t_max]
               zeta in [-lean_backward, lean_forward],  |tau_R| <= tau_R_max   (rider)
               |tau(x, tau_R)| <= tau_max (single-axis motor limit), |theta| <= 25 deg (fall)

The cruise is part of the decision variables (node 0 with all accelerations zero under its own
hip torque ``tau_Rc``). The hip torque may jump at the red light (``tau_R(0+) != tau_Rc``): no
torque-rate limit is modelled, and forcing continuity would put a one-interval ramp at ``t = 0``
whose cost is an O(h) artefact of the mesh (J then converged at first order). Before the
optimisation the cruise is also solved alone (three equations in three unknowns): a cruise
outside the rider's bounds is reported as ``failed="cruise"``, a failed optimisation as
``failed="stop"``; neither is an error.

Transcription: trapezoidal collocation by default, Hermite–Simpson available. Trapezoidal pairs
with the trapezoid weights of J the SPEC asks for; it is A-stable for the stiff tilt mode of the
balance loop (about -37 1/s) with no spurious modes; it keeps 7 unknowns per node and the solves
short. Its mesh error, and the gap to replaying the optimal hip torque through the 200 Hz
simulator (:func:`replay`; set by the simulator's zero-order hold rather than by the mesh), are
measured in benchmarks/RESULTS.md (Braking study). The number of intervals is fixed,
``N = ceil(nodes_per_second * t_max)``, so any free final time gets at least
``nodes_per_second`` nodes per second.

Sweeps (:func:`solve_chain`) continue along the sensitivity grid, each condition warm-started
(primal and dual) from its neighbour, forward then backward, keeping the lower J: HICS-2 has
several local optima. The NLP is built once per scheme with ``nu`` as a parameter.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from pure_courses.body import RiderProfile, load_profile
from pure_courses.control import BalancePlane, PIConfig, make_scheme, nominal_designs
from pure_courses.control.lqr import BalanceDesign
from pure_courses.model import OmniwheelMap, PlanarModel, params_for_rider
from pure_courses.model.params import BallbotParams
from pure_courses.study.options import DEFAULT_GRID, STUDY_SCHEMES, StudyError
from pure_courses.study.symbolic import closed_loop_functions

__all__ = [
    "COLLOCATIONS",
    "BrakingProblem",
    "ConditionResult",
    "Cruise",
    "ReplayResult",
    "RiderBounds",
    "StudyConfig",
    "StudyResult",
    "Trajectory",
    "replay",
    "run_study",
    "solve_chain",
]

COLLOCATIONS = ("trapezoidal", "hermite-simpson")

_SENSITIVITY_NAME = {"baseline": None, "hics1": "nu", "hics2": "nu", "hacs1": "nu_p"}
_OK_STATUS = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
# Decision-variable scales [phi rad, theta rad, zeta rad, phi_dot rad/s, theta_dot, zeta_dot].
_X_SCALE = np.array([10.0, 0.1, 0.3, 10.0, 1.0, 1.0])
_U_SCALE = 50.0  # hip torque scale [N m]
_ACC_SCALE = 10.0  # scale of the rest and cruise acceleration residuals [rad/s^2]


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


class BrakingProblem:
    """The braking NLP of one scheme, built once with the sensitivity as a parameter.

    Parameters
    ----------
    scheme : {"hics1", "hics2", "hacs1", "baseline"}
    profile : RiderProfile, optional
        The rider whose body and bounds are used (default: the nominal profile).
    config : StudyConfig
    params, design : optional
        Model parameters (default: from the profile's mass and height, frictionless) and the
        balance design (default: the nominal one; the controller is never re-tuned).

    Examples
    --------
    >>> prob = BrakingProblem("hacs1", config=StudyConfig(nodes_per_second=4))
    >>> res = prob.solve(1.0)
    >>> res.feasible, res.braking_time_s < 3.0
    (True, True)
    """

    def __init__(
        self,
        scheme: str,
        profile: RiderProfile | None = None,
        config: StudyConfig | None = None,
        params: BallbotParams | None = None,
        design: BalanceDesign | None = None,
    ):
        if scheme not in _SENSITIVITY_NAME:
            valid = ", ".join(_SENSITIVITY_NAME)
            raise StudyError(f"unknown study scheme {scheme!r}; valid: {valid}")
        self.scheme = scheme
        self.profile = profile or load_profile("nominal")
        self.config = config or StudyConfig()
        self.params = params or params_for_rider(
            self.profile.mass_kg, self.profile.height_m, friction=False
        )
        self.design = design or nominal_designs()[0]
        self.r = self.params.planar.r
        self.phi_dot_max = self.params.drivetrain.max_ball_rate_rad_s
        self.bounds = RiderBounds.from_profile(
            self.profile, self.params, self.config.lane_length_m, self.config.hip_torque_max_nm
        )
        self.funcs = closed_loop_functions(
            scheme, self.params, self.design, self.bounds.tau_p_ref_nm, self.phi_dot_max
        )
        self._build()

    # ------------------------------------------------------------------ cruise
    def cruise(self, nu: float) -> Cruise:
        """Solve the steady cruise ``f(x_c, tau_R)[3:] = 0`` at the cruise speed, then check it
        against the rider's bounds (``tau = 0`` at a frictionless cruise, so the motors are
        never the limit).

        Unknowns ``theta, zeta, tau_R`` with ``phi_dot = v_c / r`` and ``theta_dot = zeta_dot =
        0``; Newton's method from upright (the solution is unique for these schemes).
        """
        b = self.bounds
        phi_dot = self.config.cruise_speed_mps / self.r
        y = np.zeros(3)
        for _ in range(50):
            res, jac = self._cruise_newton(y, phi_dot, nu)
            res, jac = np.asarray(res, dtype=float).ravel(), np.asarray(jac, dtype=float)
            try:
                step = np.linalg.solve(jac, res)
            except np.linalg.LinAlgError:
                return Cruise(math.nan, math.nan, math.nan, phi_dot, False, "no cruise exists")
            y = y - step
            if np.abs(step).max() < 1e-13:
                break
        if np.abs(np.asarray(self._cruise_newton(y, phi_dot, nu)[0])).max() > 1e-8:
            return Cruise(math.nan, math.nan, math.nan, phi_dot, False, "no cruise exists")
        theta, zeta, tau_R = (float(v) for v in y)
        reason = ""
        fall = math.radians(self.config.fall_tilt_deg)
        if zeta > b.lean_max_rad or zeta < b.lean_min_rad:
            reason = (
                f"cruise lean {math.degrees(zeta):.1f} deg outside the range "
                f"[{math.degrees(b.lean_min_rad):.1f}, {math.degrees(b.lean_max_rad):.1f}] deg"
            )
        elif abs(tau_R) > b.hip_torque_bound_nm:
            reason = f"cruise hip torque {abs(tau_R):.1f} N m above {b.hip_torque_bound_nm:.1f} N m"
        elif abs(theta) > fall:
            reason = f"cruise tilt {math.degrees(theta):.1f} deg beyond the fall limit"
        return Cruise(theta, zeta, tau_R, phi_dot, not reason, reason)

    # ------------------------------------------------------------------ NLP
    def _build(self) -> None:
        """Transcribe the problem once (``nu`` a parameter) and create the IPOPT solvers.

        Decision vector ``w = [T, tau_Rc, x_0 .. x_P, tau_R,0 .. tau_R,P]`` over the ``P + 1``
        collocation points, scaled by ``_X_SCALE`` and ``_U_SCALE``. Built in MX with the node
        functions mapped over the points: much quicker to build and differentiate than an SX graph of
        every node, and it solves nearly as fast.
        """
        cfg = self.config
        n = cfg.intervals
        hs = cfg.collocation == "hermite-simpson"
        npts = 2 * n + 1 if hs else n + 1
        self._npts, self._hs = npts, hs
        self._times = np.linspace(0.0, 1.0, npts)
        self._tau_all = self.funcs.drive_torque.map(npts)
        nu = ca.MX.sym("nu")
        w = ca.MX.sym("w", 2 + 7 * npts)
        g, lbg, ubg = self._constraints(w, nu)
        nlp = {"x": w, "p": nu, "f": self._objective(w), "g": g}
        self._lbx, self._ubx = self._variable_bounds()
        self._lbg, self._ubg = lbg, ubg
        opts = {
            "print_time": False,
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "ipopt.max_iter": cfg.max_iter,
            "ipopt.tol": cfg.tol,
        }
        self._solver = ca.nlpsol("braking", "ipopt", nlp, opts)
        warm = {
            "ipopt.warm_start_init_point": "yes",
            "ipopt.mu_init": 1e-5,
            "ipopt.warm_start_bound_push": 1e-6,
            "ipopt.warm_start_mult_bound_push": 1e-6,
        }
        self._warm_solver = ca.nlpsol("braking_warm", "ipopt", nlp, opts | warm)
        # Cruise residual and Jacobian in (theta, zeta, tau_R) for Newton's method.
        y = ca.SX.sym("y", 3)
        phd, nu_s = ca.SX.sym("phi_dot"), ca.SX.sym("nu")
        res = self.funcs.dynamics(ca.vertcat(0, y[0], y[1], phd, 0, 0), y[2], nu_s)[3:]
        self._cruise_newton = ca.Function("cruise", [y, phd, nu_s], [res, ca.jacobian(res, y)])

    def _split(self, w: ca.MX) -> tuple[ca.MX, ca.MX, ca.MX, ca.MX, ca.MX]:
        """``T``, ``tau_Rc`` [N m], scaled states ``zx`` (6 x P+1), states ``xs``, hip torques."""
        npts = self._npts
        zx = ca.reshape(w[2 : 2 + 6 * npts], 6, npts)
        xs = ca.diag(ca.DM(_X_SCALE)) @ zx
        return w[0], _U_SCALE * w[1], zx, xs, _U_SCALE * w[2 + 6 * npts :].T

    def _constraints(self, w: ca.MX, nu: ca.MX) -> tuple[ca.MX, np.ndarray, np.ndarray]:
        """Cruise, collocation defects and rest (equalities), then the motor limit.

        Trapezoidal: ``x_k+1 - x_k = h/2 (f_k + f_k+1)``. Hermite–Simpson (separated):
        ``x_m = (x_k + x_k+1)/2 + h/8 (f_k - f_k+1)`` and
        ``x_k+1 - x_k = h/6 (f_k + 4 f_m + f_k+1)``. ``h = T / N``.
        """
        npts, b = self._npts, self.bounds
        t_final, tau_R_cruise, zx, xs, us = self._split(w)
        f = self.funcs.dynamics.map(npts)
        fz = ca.diag(ca.DM(1.0 / _X_SCALE)) @ f(xs, us, nu)  # scaled rates, 6 x P+1
        h = t_final / self.config.intervals
        cruise = self.funcs.dynamics(xs[:, 0], tau_R_cruise, nu)[3:] / _ACC_SCALE
        if self._hs:
            k0, km, k1 = zx[:, 0:-1:2], zx[:, 1::2], zx[:, 2::2]
            f0, fm, f1 = fz[:, 0:-1:2], fz[:, 1::2], fz[:, 2::2]
            defects = ca.vertcat(
                ca.vec(km - 0.5 * (k0 + k1) - (h / 8.0) * (f0 - f1)),
                ca.vec(k1 - k0 - (h / 6.0) * (f0 + 4 * fm + f1)),
            )
        else:
            defects = ca.vec(zx[:, 1:] - zx[:, :-1] - (h / 2.0) * (fz[:, :-1] + fz[:, 1:]))
        rest = fz[3:, -1] * (_X_SCALE[3:, None] / _ACC_SCALE)  # at rest: accelerations zero
        equalities = ca.vertcat(cruise, defects, rest)
        motor = self._tau_all(xs, us, nu).T / b.tau_max_nm
        neq = equalities.numel()
        lbg = np.concatenate([np.zeros(neq), -np.ones(npts)])
        ubg = np.concatenate([np.zeros(neq), np.ones(npts)])
        return ca.vertcat(equalities, motor), lbg, ubg

    def _objective(self, w: ca.MX) -> ca.MX:
        """Raw J with trapezoid weights (Simpson weights for Hermite–Simpson)."""
        npts, b = self._npts, self.bounds
        t_final, _, _, xs, us = self._split(w)
        if self._hs:
            wts = np.full(npts, 2.0 / 6.0)
            wts[1::2] = 4.0 / 6.0
            wts[0] = wts[-1] = 1.0 / 6.0
        else:
            wts = np.ones(npts)
            wts[0] = wts[-1] = 0.5
        run = (
            (xs[2, :] / b.zeta_rom_rad) ** 2
            + (xs[0, :] / b.phi_max_rad) ** 2
            + (xs[5, :] / b.zeta_dot_max_rad_s) ** 2
            + (us / b.tau_R_max_nm) ** 2
        )
        return (t_final / self.config.intervals) * ca.dot(ca.DM(wts), run.T)

    def _variable_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Scaled bounds: ``T``, hip torques, lean range, fall tilt, cruise start, rest end."""
        cfg, b, npts = self.config, self.bounds, self._npts
        size = 2 + 7 * npts
        lbx, ubx = np.full(size, -np.inf), np.full(size, np.inf)
        lbx[0], ubx[0] = cfg.t_min_s, cfg.t_max_s
        hip = b.hip_torque_bound_nm / _U_SCALE
        lbx[1], ubx[1] = -hip, hip
        lbx[2 + 6 * npts :], ubx[2 + 6 * npts :] = -hip, hip
        xl, xu = np.full((6, npts), -np.inf), np.full((6, npts), np.inf)
        fall = math.radians(cfg.fall_tilt_deg)
        xl[1, :], xu[1, :] = -fall, fall
        xl[2, :], xu[2, :] = b.lean_min_rad, b.lean_max_rad
        xl[0, 0] = xu[0, 0] = 0.0  # phi_0
        xl[3, 0] = xu[3, 0] = cfg.cruise_speed_mps / self.r
        xl[4:, 0] = xu[4:, 0] = 0.0
        xl[3:, -1] = xu[3:, -1] = 0.0  # at rest
        lbx[2 : 2 + 6 * npts] = (xl / _X_SCALE[:, None]).ravel(order="F")
        ubx[2 : 2 + 6 * npts] = (xu / _X_SCALE[:, None]).ravel(order="F")
        return lbx, ubx

    def _unpack(self, wv: np.ndarray) -> tuple[float, float, np.ndarray, np.ndarray]:
        npts = self._npts
        x = wv[2 : 2 + 6 * npts].reshape(npts, 6) * _X_SCALE
        u = wv[2 + 6 * npts :] * _U_SCALE
        return float(wv[0]), float(wv[1]) * _U_SCALE, x, u

    def _pack(self, t_final: float, tau_R_cruise: float, x: np.ndarray, u: np.ndarray):
        head = [t_final, tau_R_cruise / _U_SCALE]
        return np.concatenate((head, (x / _X_SCALE).ravel(), u / _U_SCALE))

    def initial_guess(self, cruise: Cruise, t_final: float = 2.5) -> np.ndarray:
        """A smooth guess from the cruise to rest over ``t_final`` [s]: lean, tilt and hip
        torque fade with ``1 - (3 s^2 - 2 s^3)``, the speed likewise; ``s = t / T``."""
        s = self._times
        fade = 1.0 - (3 * s**2 - 2 * s**3)
        dfade = -(6 * s - 6 * s**2) / t_final
        phi_dot = cruise.phi_dot * fade
        # phi = int phi_dot dt = phi_dot_c T (s - s^3 + s^4 / 2)
        phi = cruise.phi_dot * t_final * (s - s**3 + 0.5 * s**4)
        x = np.column_stack(
            [
                phi,
                cruise.theta * fade,
                cruise.zeta * fade,
                phi_dot,
                cruise.theta * dfade,
                cruise.zeta * dfade,
            ]
        )
        return self._pack(t_final, cruise.tau_R, x, cruise.tau_R * fade)

    def solve(self, nu: float, warm: ConditionResult | None = None) -> ConditionResult:
        """Solve one condition.

        Parameters
        ----------
        nu : float
            The scheme's sensitivity (``nu`` of HICS, ``nu_p`` of HACS1; ignored by baseline).
        warm : ConditionResult, optional
            A neighbour's solution: its primal-dual point starts IPOPT in warm-start mode.
            Without it, or if the warm start fails, IPOPT starts from :meth:`initial_guess`.

        Returns
        -------
        ConditionResult
            Feasible with its metrics and trajectory, or ``failed="cruise"`` (the cruise is
            outside the rider's bounds; not optimised) or ``failed="stop"`` (no start
            converged). Never raises for an infeasible condition.
        """
        nu = float(nu)
        t0 = time.perf_counter()
        cruise = self.cruise(nu)
        base = ConditionResult(self.scheme, nu, False)
        if math.isfinite(cruise.zeta):
            base.cruise_lean_deg = math.degrees(cruise.zeta)
            base.cruise_tilt_deg = math.degrees(cruise.theta)
            base.cruise_tau_p_nm = 0.0 - cruise.tau_R
        if not cruise.feasible:
            base.failed, base.reason, base.status = "cruise", cruise.reason, "not solved"
            base.solve_time_s = time.perf_counter() - t0
            return base
        starts: list[dict[str, np.ndarray] | None] = []
        if warm is not None and warm._warm is not None:
            starts.append(warm._warm)
        starts.append(None)
        best = None
        for start in starts:
            sol, status, iters = self._run(nu, cruise, start)
            base.iterations += iters
            if status in _OK_STATUS:
                best = (sol, status, "warm" if start is not None else "cold")
                break
            base.status = status
        if best is None:
            base.failed = "stop"
            base.reason = f"no stop within the bounds found (IPOPT: {base.status})"
            base.solve_time_s = time.perf_counter() - t0
            return base
        sol, base.status, base.start = best
        wv = np.asarray(sol["x"]).ravel()
        base._warm = {
            "x": wv,
            "lam_x": np.asarray(sol["lam_x"]).ravel(),
            "lam_g": np.asarray(sol["lam_g"]).ravel(),
        }
        self._fill_metrics(base, wv, float(sol["f"]), nu)
        base.solve_time_s = time.perf_counter() - t0
        return base

    def _run(
        self, nu: float, cruise: Cruise, start: dict[str, np.ndarray] | None
    ) -> tuple[dict[str, Any], str, int]:
        """One IPOPT run: from a neighbour's primal-dual solution, or from the cold guess."""
        bounds = {"lbx": self._lbx, "ubx": self._ubx, "lbg": self._lbg, "ubg": self._ubg}
        if start is None:
            solver = self._solver
            sol = solver(x0=self.initial_guess(cruise), p=nu, **bounds)
        else:
            solver = self._warm_solver
            sol = solver(
                x0=start["x"], lam_x0=start["lam_x"], lam_g0=start["lam_g"], p=nu, **bounds
            )
        stats = solver.stats()
        return sol, str(stats["return_status"]), int(stats.get("iter_count", 0))

    def _fill_metrics(self, res: ConditionResult, wv: np.ndarray, J: float, nu: float) -> None:
        t_final, tau_R_cruise, x, u = self._unpack(wv)
        t = self._times * t_final
        tau = np.asarray(self._tau_all(x.T, u[None, :], nu)).ravel()
        traj = Trajectory(t, x, u, tau, self.config.collocation, tau_R_cruise, self.r)
        res.trajectory = traj
        res.feasible = True
        res.J = J
        res.final_time_s = t_final
        res.rom_deg = math.degrees(float(np.ptp(x[:, 2])))
        res.lean_forward_deg = math.degrees(float(x[:, 2].max()))
        res.lean_back_deg = math.degrees(float(x[:, 2].min()))
        res.max_tau_p_nm = max(float(np.abs(u).max()), abs(tau_R_cruise))
        res.max_tilt_deg = math.degrees(float(np.abs(x[:, 1]).max()))
        res.max_lean_rate_deg_s = math.degrees(float(np.abs(x[:, 5]).max()))
        res.max_tau_nm = float(np.abs(tau).max())
        res.braking_time_s, res.braking_distance_m = _stop_point(
            t, self.r * x[:, 3], self.r * x[:, 0], self.config.stop_speed_mps
        )
        res.active_bounds = self._active(t_final, x, u, tau)

    def _active(self, t_final: float, x: np.ndarray, u: np.ndarray, tau: np.ndarray) -> str:
        b, cfg, eps = self.bounds, self.config, 1e-4
        names = []
        if x[:, 2].min() < b.lean_min_rad + eps:
            names.append("lean_back")
        if x[:, 2].max() > b.lean_max_rad - eps:
            names.append("lean_forward")
        if np.abs(u).max() > b.hip_torque_bound_nm * (1 - eps):
            names.append("hip_torque")
        if np.abs(tau).max() > b.tau_max_nm * (1 - eps):
            names.append("motor")
        if np.abs(x[:, 1]).max() > math.radians(cfg.fall_tilt_deg) - eps:
            names.append("tilt")
        if t_final < cfg.t_min_s + 1e-6:
            names.append("t_min")
        if t_final > cfg.t_max_s - 1e-6:
            names.append("t_max")
        return " ".join(names)


def _stop_point(t: np.ndarray, v: np.ndarray, s: np.ndarray, stop: float) -> tuple[float, float]:
    """First instant ``|v| < stop`` (linear interpolation between points) and the travel there."""
    below = np.flatnonzero(np.abs(v) < stop)
    if below.size == 0:
        return math.nan, math.nan
    j = int(below[0])
    if j == 0:
        return 0.0, float(s[0])
    a = (abs(v[j - 1]) - stop) / (abs(v[j - 1]) - abs(v[j]))
    return float(t[j - 1] + a * (t[j] - t[j - 1])), float(s[j - 1] + a * (s[j] - s[j - 1]))


# ---------------------------------------------------------------------------- sweeps


def solve_chain(
    scheme: str,
    nus: Sequence[float],
    profile: RiderProfile | None = None,
    config: StudyConfig | None = None,
) -> list[ConditionResult]:
    """Solve ``nus`` of one scheme by continuation.

    Forward, each condition warm-started from the previous feasible one; then backward, each
    re-solved from its successor's solution, keeping the lower J. The backward pass matters:
    HICS-2 has several local optima and a one-way continuation can follow a poorer branch for a
    few conditions. Iterations and solve times add up over both passes.

    Parameters
    ----------
    scheme : str
        A study scheme (or ``baseline``).
    nus : sequence of float
        Sensitivities, in the order to continue along (normally increasing).
    profile : RiderProfile, optional
        Rider (default nominal).
    config : StudyConfig, optional

    Returns
    -------
    list of ConditionResult
        In the order of ``nus``.
    """
    prob = BrakingProblem(scheme, profile, config)
    out: list[ConditionResult] = []
    warm: ConditionResult | None = None
    for nu in nus:
        res = prob.solve(nu, warm)
        warm = res if res.feasible else warm
        out.append(res)
    for i in range(len(out) - 2, -1, -1):
        nxt, cur = out[i + 1], out[i]
        if not nxt.feasible or cur.failed == "cruise":
            continue
        res = prob.solve(cur.nu, nxt)
        res.iterations += cur.iterations
        res.solve_time_s += cur.solve_time_s
        if res.feasible and (not cur.feasible or res.J < cur.J - 1e-9):
            out[i] = res
        else:
            cur.iterations, cur.solve_time_s = res.iterations, res.solve_time_s
    return out


def _chain_task(args: tuple[str, list[float], RiderProfile, StudyConfig]):
    scheme, nus, profile, config = args
    return solve_chain(scheme, nus, profile, config)


@dataclass
class StudyResult:
    """All conditions of a study, in scheme then sensitivity order."""

    results: list[ConditionResult]
    config: StudyConfig
    profile: RiderProfile
    wall_time_s: float = 0.0

    def for_scheme(self, scheme: str) -> list[ConditionResult]:
        """The conditions of ``scheme`` by increasing sensitivity."""
        return [r for r in self.results if r.scheme == scheme]

    def best(self, scheme: str) -> ConditionResult | None:
        """The feasible condition of ``scheme`` with the smallest J (None if none)."""
        ok = [r for r in self.for_scheme(scheme) if r.feasible]
        return min(ok, key=lambda r: r.J) if ok else None

    @property
    def schemes(self) -> list[str]:
        """The schemes of the study, in the requested order."""
        return list(dict.fromkeys(r.scheme for r in self.results))


def run_study(
    schemes: Iterable[str] = STUDY_SCHEMES,
    grid: Sequence[float] = DEFAULT_GRID,
    profile: RiderProfile | None = None,
    config: StudyConfig | None = None,
    jobs: int | None = None,
    progress: Callable[[ConditionResult], None] | None = None,
) -> StudyResult:
    """Run the braking study: every scheme at every sensitivity of ``grid``.

    Parameters
    ----------
    schemes : iterable of str
        Study schemes (``hics1``, ``hics2``, ``hacs1``).
    grid : sequence of float
        Sensitivities in [0, 1].
    profile : RiderProfile, optional
        Rider whose body and bounds are used (default nominal).
    config : StudyConfig, optional
    jobs : int, optional
        Worker processes (default: ``min(2, cpu count)``); 1 runs in this process.
    progress : callable, optional
        Called with each finished condition.

    Returns
    -------
    StudyResult
        Every condition (scheme-major, then by sensitivity) and the wall time.

    Notes
    -----
    One continuation chain (:func:`solve_chain`) per scheme; with ``jobs > 1`` the chains run
    in worker processes (3 chains on 2 workers take about two chains' time).
    """
    t0 = time.perf_counter()
    profile = profile or load_profile("nominal")
    config = config or StudyConfig()
    schemes = list(schemes)
    jobs = jobs if jobs is not None else min(2, os.cpu_count() or 1)
    # One continuation chain per scheme (splitting a chain would lose its backward pass).
    tasks = [(s, sorted(grid)) for s in schemes]
    results: list[ConditionResult] = []
    if jobs <= 1:
        for scheme, nus in tasks:
            for res in solve_chain(scheme, nus, profile, config):
                results.append(res)
                if progress:
                    progress(res)
    else:
        with ProcessPoolExecutor(max_workers=min(jobs, len(tasks))) as pool:
            for chain in pool.map(_chain_task, [(s, n, profile, config) for s, n in tasks]):
                for res in chain:
                    results.append(res)
                    if progress:
                        progress(res)
    rank = {s: i for i, s in enumerate(schemes)}
    results.sort(key=lambda r: (rank[r.scheme], r.nu))
    return StudyResult(results, config, profile, time.perf_counter() - t0)


# ---------------------------------------------------------------------------- cross-check


@dataclass(frozen=True)
class ReplayResult:
    """The optimal hip torque replayed through the 200 Hz time-stepping simulator.

    ``t, x`` are the simulated times [s] and states; ``final_*`` compare with the collocation
    result at its final time and after ``settle_s`` more seconds of holding still.
    """

    t: np.ndarray
    x: np.ndarray
    tau_R: np.ndarray
    travel_error_m: float  # |s_sim(T) - s_opt(T)|
    max_speed_error_mps: float  # max |v_sim - v_opt| over [0, T]
    final_speed_mps: float  # |v_sim| after settling
    settled_travel_error_m: float  # |s_sim(T + settle) - s_opt(T)|


def replay(
    result: ConditionResult,
    profile: RiderProfile | None = None,
    stabiliser: tuple[float, float] = (150.0, 15.0),
    settle_s: float = 1.0,
) -> ReplayResult:
    """Cross-check: replay ``result``'s hip torque through the time-stepping simulator.

    :class:`~pure_courses.model.PlanarModel` (RK4, one step per 5 ms period) under
    :class:`~pure_courses.control.BalancePlane` with the condition's scheme at 200 Hz with a
    zero-order hold (PI off, friction off, ``tau_tilde`` from the applied hip torque without the
    TES filter, motor saturation applied), from the optimal cruise state.

    Parameters
    ----------
    result : ConditionResult
        A feasible condition with its trajectory.
    profile : RiderProfile, optional
        The rider the condition was solved for (default nominal).
    stabiliser : (float, float)
        ``(kp [N m/rad], kd [N m s/rad])`` of a light torso stabiliser,
        ``tau_R = tau_R*(t) + kp (zeta*(t) - zeta) + kd (zeta_dot*(t) - zeta_dot)``. The torso
        is an inverted pendulum on the hip (time constant ~0.23 s), so a purely open-loop
        replay, ``(0, 0)``, drifts off within a second.
    settle_s : float
        After ``T`` the final hip torque and the stabiliser hold the final lean this long [s].

    Returns
    -------
    ReplayResult
    """
    if not result.feasible or result.trajectory is None:
        raise ValueError("replay needs a feasible condition with its trajectory")
    profile = profile or load_profile("nominal")
    params = params_for_rider(profile.mass_kg, profile.height_m, friction=False)
    design = nominal_designs()[0]
    model = PlanarModel(params)
    wheels = OmniwheelMap(params)
    name = _SENSITIVITY_NAME[result.scheme]
    sens = {name: result.nu} if name else {}
    scheme = make_scheme(result.scheme, params.drivetrain.max_ball_rate_rad_s, **sens)
    plane = BalancePlane(design, scheme, PIConfig(enabled=False))
    traj = result.trajectory
    dt = design.dt
    r = params.planar.r
    t_final = float(traj.t[-1])
    steps = round((t_final + settle_s) / dt)
    x = tuple(float(v) for v in traj.x[0])
    kp, kd = stabiliser
    ts, xs, us = [0.0], [x], []
    for i in range(steps):
        tm = (i + 0.5) * dt  # hold the mid-period value over the period
        ref_ze = float(np.interp(tm, traj.t, traj.x[:, 2]))
        ref_zd = float(np.interp(tm, traj.t, traj.x[:, 5])) if tm < t_final else 0.0
        tau_R = traj.hip_torque_at(tm) + kp * (ref_ze - x[2]) + kd * (ref_zd - x[5])
        tau_R = max(-profile.torso.max_torque_nm, min(profile.torso.max_torque_nm, tau_R))
        tau_tilde = max(-1.0, min(1.0, -tau_R / profile.tau_p_ref_nm))
        cmd = plane.update(x[1], x[4], x[3], tau_tilde)
        tau = wheels.saturate(cmd, 0.0, 0.0)[0][0]
        x = model.step(x, tau, tau_R, 0.0, dt, 1, "rk4")
        ts.append((i + 1) * dt)
        xs.append(x)
        us.append(tau_R)
    t_arr, x_arr = np.array(ts), np.array(xs)
    in_t = t_arr <= t_final + 1e-9
    v_opt = np.interp(t_arr[in_t], traj.t, traj.x[:, 3]) * r
    k_final = int(np.flatnonzero(in_t)[-1])
    s_opt_final = r * float(traj.x[-1, 0])
    return ReplayResult(
        t=t_arr,
        x=x_arr,
        tau_R=np.array(us),
        travel_error_m=abs(r * x_arr[k_final, 0] - s_opt_final),
        max_speed_error_mps=float(np.abs(x_arr[in_t, 3] * r - v_opt).max()),
        final_speed_mps=abs(r * x_arr[-1, 3]),
        settled_travel_error_m=abs(r * x_arr[-1, 0] - s_opt_final),
    )
