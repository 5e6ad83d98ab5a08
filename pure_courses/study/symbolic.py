"""The sagittal closed loop in CasADi symbols: planar EOM (SPEC §3.2) under the fixed controller.

The study needs the rider–ballbot equations of motion and the balance law of SPEC §5.1 with a
hands-free scheme of §5.2 as symbolic expressions, so that the closed loop holds exactly at every
collocation point. Everything here is written from the SPEC forms, independently of the numeric
:class:`~pure_courses.model.PlanarModel`; the tests check the two agree to 1e-9.

Study model (the differences from the time-stepping simulator, all as SPEC §14 asks):

- frictionless (drivetrain friction and rolling resistance off), no external force;
- the PI loop is left out (``tau = tau_r``: without friction the reference model is tracked
  exactly) and the law acts continuously rather than at 200 Hz with a zero-order hold;
- the 10 Hz low-pass of the TES is left out: the controller sees ``tau_p = -tau_R`` directly.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from pure_courses.control.lqr import BalanceDesign
from pure_courses.model.params import BallbotParams, PlanarParams
from pure_courses.study.options import STUDY_SCHEMES

__all__ = [
    "ClosedLoopFunctions",
    "closed_loop_functions",
    "drive_torque_sx",
    "planar_accel_sx",
    "scheme_law_sx",
]

# The study schemes, and baseline for the identities of SPEC §5.2.
_LAW_SCHEMES = ("baseline", *STUDY_SCHEMES)


def planar_accel_sx(p: PlanarParams | BallbotParams, q: ca.SX, dq: ca.SX, u: ca.SX) -> ca.SX:
    """Frictionless accelerations ``q_ddot = M(q)^-1 (B u - c(q, q_dot) - g(q))`` (SPEC §3.2).

    Parameters
    ----------
    p : PlanarParams or BallbotParams
        Model parameters (friction is ignored: the study model is frictionless).
    q, dq : casadi.SX
        ``[phi, theta, zeta]`` [rad] and their rates [rad/s], 3-vectors.
    u : casadi.SX
        ``[tau, tau_R]`` [N m]: drivetrain torque on the ball and hip torque on the torso.

    Returns
    -------
    casadi.SX
        ``[phi_ddot, theta_ddot, zeta_ddot]`` [rad/s^2].

    Notes
    -----
    With ``a = m_C l_C + m_R h`` and ``b = m_R l_R``::

        M11 = I_S + (m_S + m_C + m_R) r^2
        M12 = r [a cos(theta) + b cos(theta + zeta)],   M13 = r b cos(theta + zeta)
        M22 = I_C + I_R + m_C l_C^2 + m_R (h^2 + 2 h l_R cos(zeta) + l_R^2)
        M23 = I_R + m_R l_R (l_R + h cos(zeta)),        M33 = I_R + m_R l_R^2
        c   = [-r (a sin(theta) theta_dot^2 + b sin(theta + zeta) (theta_dot + zeta_dot)^2),
               -m_R h l_R sin(zeta) zeta_dot (2 theta_dot + zeta_dot),
                m_R h l_R sin(zeta) theta_dot^2]
        g   = [0, -g (a sin(theta) + b sin(theta + zeta)), -g b sin(theta + zeta)]
        B   = [[1, 0], [-1, 0], [0, 1]]
    """
    p = p.planar if isinstance(p, BallbotParams) else p
    th, ze = q[1], q[2]
    dth, dze = dq[1], dq[2]
    a = p.m_C * p.l_C + p.m_R * p.h
    b = p.m_R * p.l_R
    ctz, stz = ca.cos(th + ze), ca.sin(th + ze)
    m11 = p.I_S + (p.m_S + p.m_C + p.m_R) * p.r**2
    m12 = p.r * (a * ca.cos(th) + b * ctz)
    m13 = p.r * b * ctz
    m22 = (
        p.I_C
        + p.I_R
        + p.m_C * p.l_C**2
        + p.m_R * (p.h**2 + 2 * p.h * p.l_R * ca.cos(ze) + p.l_R**2)
    )
    m23 = p.I_R + p.m_R * p.l_R * (p.l_R + p.h * ca.cos(ze))
    m33 = p.I_R + p.m_R * p.l_R**2
    mass = ca.vertcat(
        ca.horzcat(m11, m12, m13), ca.horzcat(m12, m22, m23), ca.horzcat(m13, m23, m33)
    )
    hl = p.m_R * p.h * p.l_R
    c = ca.vertcat(
        -p.r * (a * ca.sin(th) * dth**2 + b * stz * (dth + dze) ** 2),
        -hl * ca.sin(ze) * dze * (2 * dth + dze),
        hl * ca.sin(ze) * dth**2,
    )
    g = ca.vertcat(0, -p.g * (a * ca.sin(th) + b * stz), -p.g * b * stz)
    bu = ca.vertcat(u[0], -u[0], u[1])
    return ca.solve(mass, bu - c - g)


def scheme_law_sx(
    scheme: str, nu: ca.SX, tau_tilde: ca.SX, phi_dot: ca.SX, k3: float, phi_dot_max: float
) -> tuple[ca.SX, ca.SX]:
    """The scheme terms ``(k3_hat, phi_dot_c)`` of SPEC §5.2 as expressions.

    Parameters
    ----------
    scheme : {"baseline", "hics1", "hics2", "hacs1"}
    nu : casadi.SX
        The scheme's sensitivity (``nu`` for HICS, ``nu_p`` for HACS1; unused by baseline).
    tau_tilde : casadi.SX
        Normalised interaction moment ``clip(tau_p / tau_p_ref, -1, 1)``.
    phi_dot : casadi.SX
        Ball rate [rad/s].
    k3 : float
        LQR ball-rate gain [N m s/rad] (negative).
    phi_dot_max : float
        Ball rate at full command [rad/s].

    Notes
    -----
    ::

        baseline  k3_hat = k3                          phi_dot_c = 0
        hics1     k3_hat = nu k3                       phi_dot_c = 0
        hics2     k3_hat = nu (phi_dot/phi_dot_max) k3 phi_dot_c = 0
        hacs1     k3_hat = k3                          phi_dot_c = phi_dot_max nu tau_tilde
    """
    if scheme == "baseline":
        return ca.SX(k3), ca.SX(0.0)
    if scheme == "hics1":
        return nu * k3, ca.SX(0.0)
    if scheme == "hics2":
        return nu * (phi_dot / phi_dot_max) * k3, ca.SX(0.0)
    if scheme == "hacs1":
        return ca.SX(k3), phi_dot_max * nu * tau_tilde
    raise ValueError(f"scheme {scheme!r} is not symbolic here; valid: {', '.join(_LAW_SCHEMES)}")


def drive_torque_sx(
    scheme: str,
    design: BalanceDesign,
    x: ca.SX,
    tau_R: ca.SX,
    nu: ca.SX,
    tau_p_ref: float,
    phi_dot_max: float,
) -> ca.SX:
    """Drivetrain torque of the fixed controller, SPEC §5.1 with the PI loop off [N m].

    ``tau = k1 (0 - theta) + k2 (0 - theta_dot) + k3_hat (phi_dot_c - phi_dot)`` with the scheme's
    ``k3_hat, phi_dot_c`` and ``tau_tilde = clip(-tau_R / tau_p_ref, -1, 1)`` (``tau_p = -tau_R``,
    no TES filter). ``x = [phi, theta, zeta, phi_dot, theta_dot, zeta_dot]``.
    """
    tau_tilde = ca.fmin(ca.fmax(-tau_R / tau_p_ref, -1.0), 1.0)
    k3_hat, phi_dot_c = scheme_law_sx(scheme, nu, tau_tilde, x[3], design.k3, phi_dot_max)
    return -design.k1 * x[1] - design.k2 * x[4] + k3_hat * (phi_dot_c - x[3])


@dataclass(frozen=True)
class ClosedLoopFunctions:
    """CasADi functions of the sagittal closed loop for one scheme.

    Attributes
    ----------
    dynamics : casadi.Function
        ``(x[6], tau_R, nu) -> x_dot[6]``, ``x_dot = [q_dot, q_ddot]``.
    drive_torque : casadi.Function
        ``(x[6], tau_R, nu) -> tau`` [N m].
    scheme : str
    """

    dynamics: ca.Function
    drive_torque: ca.Function
    scheme: str


def closed_loop_functions(
    scheme: str,
    params: BallbotParams,
    design: BalanceDesign,
    tau_p_ref: float,
    phi_dot_max: float,
) -> ClosedLoopFunctions:
    """Build ``x_dot = f(x, tau_R; nu)`` of the closed loop: plant of SPEC §3.2 driven by
    ``u = [tau(x, tau_R; nu), tau_R]`` with ``tau`` from :func:`drive_torque_sx`."""
    if scheme not in _LAW_SCHEMES:
        raise ValueError(f"unknown study scheme {scheme!r}; valid: {', '.join(_LAW_SCHEMES)}")
    x = ca.SX.sym("x", 6)
    tau_R = ca.SX.sym("tau_R")
    nu = ca.SX.sym("nu")
    tau = drive_torque_sx(scheme, design, x, tau_R, nu, tau_p_ref, phi_dot_max)
    ddq = planar_accel_sx(params, x[:3], x[3:], ca.vertcat(tau, tau_R))
    xdot = ca.vertcat(x[3:], ddq)
    return ClosedLoopFunctions(
        dynamics=ca.Function("f", [x, tau_R, nu], [xdot], ["x", "tau_R", "nu"], ["x_dot"]),
        drive_torque=ca.Function("tau", [x, tau_R, nu], [tau], ["x", "tau_R", "nu"], ["tau"]),
        scheme=scheme,
    )
