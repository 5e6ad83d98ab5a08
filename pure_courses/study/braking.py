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
simulator (:func:`~pure_courses.study.crosscheck.replay`; set by the simulator's zero-order hold rather than by the mesh), are
measured in benchmarks/RESULTS.md (Braking study). The number of intervals is fixed,
``N = ceil(nodes_per_second * t_max)``, so any free final time gets at least
``nodes_per_second`` nodes per second.

Sweeps (:func:`~pure_courses.study.sweep.solve_chain`) continue along the sensitivity grid, each condition warm-started
(primal and dual) from its neighbour, forward then backward, keeping the lower J: HICS-2 has
several local optima. The NLP is built once per scheme with ``nu`` as a parameter.
"""

from __future__ import annotations

import math
import time
from typing import Any

import casadi as ca
import numpy as np

from pure_courses.body import RiderProfile, load_profile
from pure_courses.control import nominal_designs
from pure_courses.control.lqr import BalanceDesign
from pure_courses.model import params_for_rider
from pure_courses.model.params import BallbotParams
from pure_courses.study.braking_data import (
    COLLOCATIONS,
    ConditionResult,
    Cruise,
    RiderBounds,
    StudyConfig,
    Trajectory,
)
from pure_courses.study.options import StudyError
from pure_courses.study.symbolic import closed_loop_functions

__all__ = [
    "COLLOCATIONS",
    "BrakingProblem",
    "ConditionResult",
    "Cruise",
    "RiderBounds",
    "StudyConfig",
    "Trajectory",
]

_SENSITIVITY_NAME = {"baseline": None, "hics1": "nu", "hics2": "nu", "hacs1": "nu_p"}
_OK_STATUS = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
# Decision-variable scales [phi rad, theta rad, zeta rad, phi_dot rad/s, theta_dot, zeta_dot].
_X_SCALE = np.array([10.0, 0.1, 0.3, 10.0, 1.0, 1.0])
_U_SCALE = 50.0  # hip torque scale [N m]
_ACC_SCALE = 10.0  # scale of the rest and cruise acceleration residuals [rad/s^2]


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
