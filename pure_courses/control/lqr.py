"""LQR gain design for balance and yaw (SPEC.md §5.1, §5.3), with scipy's Riccati solvers.

Balance gains are designed once, for the nominal 60 kg / 1.80 m rider with the torso held rigid
(the classic two-body ballbot), on the reduced state ``x = [theta, theta_dot, phi_dot]`` (``phi`` is
cyclic), in discrete time for the 200 Hz zero-order hold, with Bryson's-rule weights
``Q = diag(1/theta_max^2, 1/theta_dot_max^2, 1/phi_dot_max^2)``, ``R = 1/tau_max^2``; then kept fixed
for every rider. The law ``tau = -K x`` is written as the SPEC's outer law
``tau_r = k1 (0 - theta) + k2 (0 - theta_dot) + k3 (phi_dot_c - phi_dot)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from pure_courses.model import OmniwheelMap, PlanarModel, YawModel, nominal_params
from pure_courses.model.params import BallbotParams

__all__ = [
    "CONTROL_DT_S",
    "BalanceDesign",
    "BalanceWeights",
    "YawDesign",
    "YawWeights",
    "design_balance",
    "design_yaw",
    "discretize",
    "dlqr",
]

CONTROL_DT_S = 0.005  # 200 Hz control period [s]


def discretize(a: np.ndarray, b: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretisation of ``x_dot = A x + B u`` with period ``dt`` [s]."""
    n, m = a.shape[0], b.shape[1]
    block = np.zeros((n + m, n + m))
    block[:n, :n] = a * dt
    block[:n, n:] = b * dt
    from scipy.linalg import expm  # here: scipy costs every CLI command ~0.3 s at import

    e = expm(block)
    return e[:n, :n], e[:n, n:]


def dlqr(ad: np.ndarray, bd: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Discrete-time LQR gain ``K = (R + B' S B)^-1 B' S A`` for ``u = -K x``."""
    from scipy.linalg import solve_discrete_are

    s = solve_discrete_are(ad, bd, q, r)
    return np.linalg.solve(r + bd.T @ s @ bd, bd.T @ s @ ad)


@dataclass(frozen=True)
class BalanceWeights:
    """Bryson's-rule limits for the balance LQR.

    ``phi_dot_rad_s`` sets how stiffly the device resists speed (SPEC §5.1): 8 rad/s puts the
    speed pole near -0.7 1/s. ``tau_nm`` defaults to the single-axis planar torque limit of the
    motors (~38.5 N m).
    """

    theta_deg: float = 5.0
    theta_dot_deg_s: float = 30.0
    phi_dot_rad_s: float = 8.0
    tau_nm: float | None = None


@dataclass(frozen=True)
class BalanceDesign:
    """Balance gains and everything needed to reproduce and check them."""

    k1: float  # [N m / rad] on theta
    k2: float  # [N m s / rad] on theta_dot
    k3: float  # [N m s / rad] on the ball-rate error
    dt: float  # design period [s]
    weights: BalanceWeights
    tau_max_nm: float
    ad: np.ndarray = field(repr=False)  # reduced nominal model [theta, theta_dot, phi_dot], ZOH
    bd: np.ndarray = field(repr=False)
    poles_z: np.ndarray = field(repr=False)  # closed-loop discrete poles
    ball_rate_gain: float = 0.0  # d(phi_dot)/d(tau) over one period in the nominal model

    @property
    def poles_s(self) -> np.ndarray:
        """Closed-loop poles as continuous-time equivalents ``ln(z) / dt`` [1/s]."""
        return np.log(self.poles_z.astype(complex)) / self.dt

    @property
    def speed_pole(self) -> float:
        """The slowest closed-loop pole [1/s]: how fast the device settles to a commanded speed."""
        return float(max(self.poles_s.real))

    def summary(self) -> str:
        w = self.weights
        poles = ", ".join(f"{p.real:.2f}{p.imag:+.2f}j" for p in sorted(self.poles_s, key=abs))
        return (
            f"balance LQR (dt {self.dt * 1e3:.0f} ms; Bryson theta {w.theta_deg} deg, theta_dot "
            f"{w.theta_dot_deg_s} deg/s, phi_dot {w.phi_dot_rad_s} rad/s, tau {self.tau_max_nm:.1f}"
            f" N m): k1 {self.k1:.2f}, k2 {self.k2:.2f}, k3 {self.k3:.3f}; poles [1/s] {poles}"
        )


def _reduced_rigid_model(params: BallbotParams) -> tuple[np.ndarray, np.ndarray]:
    a4, b4 = PlanarModel(params.planar.without_friction()).linearize_rigid()
    idx = [1, 3, 2]  # [theta, theta_dot, phi_dot] out of [phi, theta, phi_dot, theta_dot]
    return a4[np.ix_(idx, idx)], b4[idx, :]


def design_balance(
    params: BallbotParams | None = None,
    weights: BalanceWeights = BalanceWeights(),
    dt: float = CONTROL_DT_S,
) -> BalanceDesign:
    """Design the balance gains (default: the nominal rider, SPEC weights, 200 Hz).

    Examples
    --------
    >>> d = design_balance()
    >>> -1.0 < d.speed_pole < -0.5
    True
    """
    params = params or nominal_params()
    tau_max = weights.tau_nm or OmniwheelMap(params).single_axis_limit_nm
    a, b = _reduced_rigid_model(params)
    ad, bd = discretize(a, b, dt)
    q = np.diag(
        [
            1.0 / math.radians(weights.theta_deg) ** 2,
            1.0 / math.radians(weights.theta_dot_deg_s) ** 2,
            1.0 / weights.phi_dot_rad_s**2,
        ]
    )
    r = np.array([[1.0 / tau_max**2]])
    k = dlqr(ad, bd, q, r)[0]
    poles = np.linalg.eigvals(ad - bd @ k[None, :])
    return BalanceDesign(
        k1=float(k[0]),
        k2=float(k[1]),
        k3=float(k[2]),
        dt=dt,
        weights=weights,
        tau_max_nm=float(tau_max),
        ad=ad,
        bd=bd,
        poles_z=poles,
        ball_rate_gain=float(bd[2, 0]),
    )


@dataclass(frozen=True)
class YawWeights:
    """Bryson's-rule limits for the yaw LQR (heading error, yaw rate, yaw torque).

    The torque weight is kept well below the motors' pure-yaw capacity (~77 N m) so that spinning
    leaves most of the shared motor torque to balance: with these weights a 10 deg twist asks for
    ~8 N m and settles near 0.5 rad/s of yaw rate at nu_z = 0.8.
    """

    psi_deg: float = 15.0
    psi_dot_deg_s: float = 60.0
    tau_z_nm: float | None = 15.0  # None: the pure-yaw motor limit (~77 N m)


@dataclass(frozen=True)
class YawDesign:
    """Spin gains: ``tau_z = nu_z (k1z (zeta_z - psi) + k2z (0 - psi_dot))``."""

    k1z: float  # [N m / rad]
    k2z: float  # [N m s / rad]
    dt: float
    weights: YawWeights
    tau_z_max_nm: float


def design_yaw(
    params: BallbotParams | None = None,
    weights: YawWeights = YawWeights(),
    dt: float = CONTROL_DT_S,
) -> YawDesign:
    """Design the spin gains on the yaw model ``I_z psi_ddot = tau_z - b_z psi_dot``."""
    params = params or nominal_params()
    yaw = YawModel(params).params
    wheels = OmniwheelMap(params)
    tau_max = weights.tau_z_nm
    if tau_max is None:
        tau_max = wheels.limit_nm / max(abs(v) for v in wheels.to_motors(0.0, 0.0, 1.0))
    a = np.array([[0.0, 1.0], [0.0, -yaw.b_z / yaw.I_z]])
    b = np.array([[0.0], [1.0 / yaw.I_z]])
    ad, bd = discretize(a, b, dt)
    q = np.diag(
        [1.0 / math.radians(weights.psi_deg) ** 2, 1.0 / math.radians(weights.psi_dot_deg_s) ** 2]
    )
    k = dlqr(ad, bd, q, np.array([[1.0 / tau_max**2]]))[0]
    return YawDesign(float(k[0]), float(k[1]), dt, weights, float(tau_max))


@lru_cache(maxsize=4)
def nominal_designs(dt: float = CONTROL_DT_S) -> tuple[BalanceDesign, YawDesign]:
    """The nominal balance and yaw designs (cached: they are the same for every rider)."""
    return design_balance(dt=dt), design_yaw(dt=dt)
