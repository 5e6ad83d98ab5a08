"""Planar 3-DOF rider–ballbot equations of motion (SPEC.md §3.2); both planes share them.

Generalised coordinates ``q = [phi, theta, zeta]``: absolute ball rotation (travel ``s = r phi``),
absolute chassis tilt from vertical, torso lean relative to the chassis. Inputs ``u = [tau, tau_R]``:
drivetrain torque (on the ball, reaction on the chassis) and hip torque (on the torso, reaction on
the chassis)::

    M(q) q_ddot + c(q, q_dot) + g(q) = B u + Q_ext + Q_fric
    B      = [[1, 0], [-1, 0], [0, 1]]
    Q_ext  = F [r, z_c cos(theta), 0]                      (horizontal force F at height z_c)
    Q_fric = -tau_f(omega) [1, -1, 0] - [b_roll phi_dot, 0, 0],
             tau_f = b_v omega + tau_c tanh(omega / omega_c),  omega = phi_dot - theta_dot

Design for speed: the hot path (:meth:`PlanarModel.accel_f`, :meth:`PlanarModel.step`) works on
plain Python floats with the constant parts of ``M``, ``c`` and ``g`` folded once in ``__init__`` and
the symmetric 3x3 system solved by cofactors. numpy is used only by the convenience methods that
return arrays (``mass_matrix``, ``accel``, ``linearize``...), which are not called per step.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from pure_courses.model.params import BallbotParams, PlanarParams

__all__ = ["INTEGRATORS", "PlanarModel"]

INTEGRATORS = ("euler", "midpoint", "rk4")
"""Fixed-step integrators: ``euler`` (semi-implicit/symplectic Euler, 1 evaluation per sub-step),
``midpoint`` (explicit midpoint / RK2, 2 evaluations) and ``rk4`` (classic, 4 evaluations)."""

_sin = math.sin
_cos = math.cos
_tanh = math.tanh


class PlanarModel:
    """One plane of the rider–ballbot (sagittal or frontal), SPEC §3.2.

    Parameters
    ----------
    params : PlanarParams or BallbotParams
        Model parameters; for :class:`BallbotParams` its ``planar`` part is used. Friction
        (drivetrain and rolling) is on when ``params.friction`` is true.

    Examples
    --------
    >>> from pure_courses.model import PlanarModel, nominal_params
    >>> m = PlanarModel(nominal_params())
    >>> ddq = m.accel([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0])
    >>> [round(float(v), 12) for v in ddq]
    [0.0, 0.0, 0.0]
    """

    __slots__ = (
        "_acc",
        "_b_roll",
        "_b_v",
        "_bsum",
        "_ggl",
        "_gmrl",
        "_hl",
        "_hl2",
        "_m11",
        "_m22c",
        "_m23c",
        "_m33",
        "_mrl",
        "_omega_c",
        "_rb",
        "_rml",
        "_tau_c",
        "friction",
        "params",
    )

    def __init__(self, params: PlanarParams | BallbotParams):
        p = params.planar if isinstance(params, BallbotParams) else params
        self.params = p
        self.friction = bool(p.friction)
        self._bsum = p.m_C * p.l_C + p.m_R * p.h  # first moment of chassis + torso about the ball
        self._mrl = p.m_R * p.l_R
        self._m11 = p.I_S + (p.m_S + p.m_C + p.m_R) * p.r**2
        self._rb = p.r * self._bsum
        self._rml = p.r * self._mrl
        self._m22c = p.I_C + p.I_R + p.m_C * p.l_C**2 + p.m_R * (p.h**2 + p.l_R**2)
        self._hl = p.m_R * p.h * p.l_R
        self._hl2 = 2.0 * self._hl
        self._m23c = p.I_R + p.m_R * p.l_R**2
        self._m33 = p.I_R + p.m_R * p.l_R**2
        self._ggl = p.g * self._bsum
        self._gmrl = p.g * self._mrl
        on = 1.0 if self.friction else 0.0
        self._b_v = on * p.b_v
        self._tau_c = on * p.tau_c
        self._omega_c = p.omega_c
        self._b_roll = on * p.b_roll
        self._acc = self._make_accel()

    # ------------------------------------------------------------------ hot path (floats)
    def _make_accel(self):
        """Build the acceleration function with every constant bound in its closure (closure
        cells are read faster than attributes: this is the innermost call of every run)."""
        # Typed: compiled, the closure keeps them as C doubles.
        r: float = self.params.r
        z_c: float = self.params.z_c
        m11: float = self._m11
        rb: float = self._rb
        rml: float = self._rml
        m22c: float = self._m22c
        hl: float = self._hl
        hl2: float = self._hl2
        m23c: float = self._m23c
        m33: float = self._m33
        ggl: float = self._ggl
        gmrl: float = self._gmrl
        b_v: float = self._b_v
        tau_c: float = self._tau_c
        inv_omega_c: float = 1.0 / self._omega_c
        b_roll: float = self._b_roll
        sin, cos, tanh = _sin, _cos, _tanh

        def accel(
            theta: float,
            zeta: float,
            dphi: float,
            dtheta: float,
            dzeta: float,
            tau: float,
            tau_R: float,
            f_ext: float = 0.0,
        ):
            # The float annotations make these C doubles where the module is compiled.
            st: float = sin(theta)
            ct: float = cos(theta)
            sz: float = sin(zeta)
            cz: float = cos(zeta)
            stz = st * cz + ct * sz  # sin(theta + zeta)
            rml_ctz = rml * (ct * cz - st * sz)  # r m_R l_R cos(theta + zeta)
            b = rb * ct + rml_ctz  # M12 (M11 = m11, M13 = rml_ctz, M33 = m33)
            d = m22c + hl2 * cz  # M22
            e = m23c + hl * cz  # M23
            wz = dtheta + dzeta
            hls = hl * sz
            # Right-hand sides: B u + Q_ext + Q_fric - c - g.
            omega = dphi - dtheta
            tf: float = b_v * omega + tau_c * tanh(omega * inv_omega_c)
            gz = gmrl * stz
            r1 = (
                tau
                + f_ext * r
                - tf
                - b_roll * dphi
                + rb * st * dtheta * dtheta
                + rml * stz * wz * wz
            )
            r2 = -tau + f_ext * z_c * ct + tf + hls * dzeta * (dtheta + wz) + ggl * st + gz
            r3 = tau_R - hls * dtheta * dtheta + gz
            # Symmetric 3x3 solve by cofactors.
            co11 = d * m33 - e * e
            co12 = rml_ctz * e - b * m33
            co13 = b * e - rml_ctz * d
            co22 = m11 * m33 - rml_ctz * rml_ctz
            co23 = b * rml_ctz - m11 * e
            co33 = m11 * d - b * b
            inv_det = 1.0 / (m11 * co11 + b * co12 + rml_ctz * co13)
            return (
                (co11 * r1 + co12 * r2 + co13 * r3) * inv_det,
                (co12 * r1 + co22 * r2 + co23 * r3) * inv_det,
                (co13 * r1 + co23 * r2 + co33 * r3) * inv_det,
            )

        return accel

    def accel_f(
        self,
        theta: float,
        zeta: float,
        dphi: float,
        dtheta: float,
        dzeta: float,
        tau: float,
        tau_R: float,
        f_ext: float = 0.0,
    ) -> tuple[float, float, float]:
        """Accelerations ``(phi_ddot, theta_ddot, zeta_ddot)`` on plain floats (``phi`` is cyclic).

        ``f_ext`` [N] is the horizontal external force in this plane acting at height ``z_c``.
        """
        return self._acc(theta, zeta, dphi, dtheta, dzeta, tau, tau_R, f_ext)

    def step(
        self,
        x: Sequence[float],
        tau: float,
        tau_R: float,
        f_ext: float,
        dt: float,
        substeps: int = 5,
        method: str = "euler",
    ) -> tuple[float, float, float, float, float, float]:
        """Advance ``x = [phi, theta, zeta, phi_dot, theta_dot, zeta_dot]`` by ``dt`` [s].

        The inputs are held (zero-order hold) over ``dt``, integrated in ``substeps`` equal steps
        with semi-implicit Euler (``method="euler"``: velocities first, then positions with the new
        velocities; symplectic, one acceleration evaluation per sub-step), the explicit midpoint
        rule (``"midpoint"``, two evaluations) or classic RK4 (four).
        """
        phi: float = x[0]
        th: float = x[1]
        ze: float = x[2]
        dphi: float = x[3]
        dth: float = x[4]
        dze: float = x[5]
        h: float = dt / substeps
        acc = self._acc
        if method == "euler":
            for _ in range(substeps):
                a1, a2, a3 = acc(th, ze, dphi, dth, dze, tau, tau_R, f_ext)
                dphi += a1 * h
                dth += a2 * h
                dze += a3 * h
                phi += dphi * h
                th += dth * h
                ze += dze * h
            return (phi, th, ze, dphi, dth, dze)
        if method == "midpoint":
            h2: float = 0.5 * h
            a1: float
            a2: float
            a3: float
            b1: float
            b2: float
            b3: float
            for _ in range(substeps):
                a1, a2, a3 = acc(th, ze, dphi, dth, dze, tau, tau_R, f_ext)
                m1: float = dphi + h2 * a1
                m2: float = dth + h2 * a2
                m3: float = dze + h2 * a3
                b1, b2, b3 = acc(th + h2 * dth, ze + h2 * dze, m1, m2, m3, tau, tau_R, f_ext)
                phi += h * m1
                th += h * m2
                ze += h * m3
                dphi += h * b1
                dth += h * b2
                dze += h * b3
            return (phi, th, ze, dphi, dth, dze)
        if method != "rk4":
            raise ValueError(f"unknown integrator {method!r}; valid: {', '.join(INTEGRATORS)}")
        h2 = 0.5 * h
        h6 = h / 6.0
        for _ in range(substeps):
            k1 = acc(th, ze, dphi, dth, dze, tau, tau_R, f_ext)
            v2 = (dphi + h2 * k1[0], dth + h2 * k1[1], dze + h2 * k1[2])
            k2 = acc(th + h2 * dth, ze + h2 * dze, *v2, tau, tau_R, f_ext)
            v3 = (dphi + h2 * k2[0], dth + h2 * k2[1], dze + h2 * k2[2])
            k3 = acc(th + h2 * v2[1], ze + h2 * v2[2], *v3, tau, tau_R, f_ext)
            v4 = (dphi + h * k3[0], dth + h * k3[1], dze + h * k3[2])
            k4 = acc(th + h * v3[1], ze + h * v3[2], *v4, tau, tau_R, f_ext)
            phi += h6 * (dphi + 2.0 * v2[0] + 2.0 * v3[0] + v4[0])
            th += h6 * (dth + 2.0 * v2[1] + 2.0 * v3[1] + v4[1])
            ze += h6 * (dze + 2.0 * v2[2] + 2.0 * v3[2] + v4[2])
            dphi += h6 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0])
            dth += h6 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])
            dze += h6 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2])
        return (phi, th, ze, dphi, dth, dze)

    # ------------------------------------------------------------------ array API
    def mass_matrix(self, q: Sequence[float]) -> np.ndarray:
        """Symmetric positive-definite mass matrix ``M(q)`` (3x3, SI)."""
        _, th, ze = (float(v) for v in q)
        ct, ctz, cz = math.cos(th), math.cos(th + ze), math.cos(ze)
        m12 = self._rb * ct + self._rml * ctz
        m13 = self._rml * ctz
        m22 = self._m22c + self._hl2 * cz
        m23 = self._m23c + self._hl * cz
        return np.array(
            [[self._m11, m12, m13], [m12, m22, m23], [m13, m23, self._m33]], dtype=float
        )

    def coriolis(self, q: Sequence[float], dq: Sequence[float]) -> np.ndarray:
        """Velocity-product terms ``c(q, q_dot)``."""
        _, th, ze = (float(v) for v in q)
        _, dth, dze = (float(v) for v in dq)
        wz = dth + dze
        sz = math.sin(ze)
        return np.array(
            [
                -(self._rb * math.sin(th) * dth**2 + self._rml * math.sin(th + ze) * wz**2),
                -self._hl * sz * dze * (2.0 * dth + dze),
                self._hl * sz * dth**2,
            ]
        )

    def gravity(self, q: Sequence[float]) -> np.ndarray:
        """Gravity terms ``g(q)``."""
        _, th, ze = (float(v) for v in q)
        stz = math.sin(th + ze)
        return np.array([0.0, -(self._ggl * math.sin(th) + self._gmrl * stz), -self._gmrl * stz])

    def bias(self, q: Sequence[float], dq: Sequence[float]) -> np.ndarray:
        """``c(q, q_dot) + g(q)``."""
        return self.coriolis(q, dq) + self.gravity(q)

    def friction_forces(self, dq: Sequence[float]) -> np.ndarray:
        """Generalised friction ``Q_fric`` (zero when friction is off)."""
        dphi, dth = float(dq[0]), float(dq[1])
        omega = dphi - dth
        tf = self._b_v * omega + self._tau_c * math.tanh(omega / self._omega_c)
        return np.array([-tf - self._b_roll * dphi, tf, 0.0])

    def external_forces(self, q: Sequence[float], f_ext: float) -> np.ndarray:
        """``Q_ext`` of a horizontal force ``f_ext`` [N] on the chassis at height ``z_c``."""
        return float(f_ext) * np.array(
            [self.params.r, self.params.z_c * math.cos(float(q[1])), 0.0]
        )

    def accel(
        self,
        q: Sequence[float],
        dq: Sequence[float],
        u: Sequence[float],
        f_ext: float = 0.0,
    ) -> np.ndarray:
        """Accelerations ``q_ddot`` for state ``(q, q_dot)``, input ``u = [tau, tau_R]`` [N m]."""
        return np.array(
            self.accel_f(
                float(q[1]),
                float(q[2]),
                float(dq[0]),
                float(dq[1]),
                float(dq[2]),
                float(u[0]),
                float(u[1]),
                float(f_ext),
            )
        )

    def energy(self, q: Sequence[float], dq: Sequence[float]) -> float:
        """Total mechanical energy [J]: kinetic plus potential, heights above the ball centre."""
        dqa = np.asarray(dq, dtype=float)
        kinetic = 0.5 * float(dqa @ self.mass_matrix(q) @ dqa)
        th, ze = float(q[1]), float(q[2])
        potential = self._ggl * math.cos(th) + self._gmrl * math.cos(th + ze)
        return kinetic + potential

    def linearize(self) -> tuple[np.ndarray, np.ndarray]:
        """Frictionless linearisation about upright rest.

        Returns ``(A, B)`` with ``x_dot = A x + B u`` for ``x = [phi, theta, zeta, phi_dot,
        theta_dot, zeta_dot]`` and ``u = [tau, tau_R]``.
        """
        m = self.mass_matrix([0.0, 0.0, 0.0])
        # d g / d q at rest (c is quadratic in the rates, so it does not enter).
        dg = np.array(
            [
                [0.0, 0.0, 0.0],
                [0.0, -(self._ggl + self._gmrl), -self._gmrl],
                [0.0, -self._gmrl, -self._gmrl],
            ]
        )
        b_in = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0]])
        m_inv = np.linalg.inv(m)
        a = np.zeros((6, 6))
        a[:3, 3:] = np.eye(3)
        a[3:, :3] = -m_inv @ dg
        b = np.zeros((6, 2))
        b[3:, :] = m_inv @ b_in
        return a, b

    def wall_response(self, theta: float, zeta: float) -> tuple[float, float, float]:
        """``M(q)^-1 [r, z_c cos(theta), 0]``: the accelerations per newton of a horizontal force on
        the chassis at ``z_c`` (equally, the velocity change per newton-second of impulse).

        The equations are linear in the force, so it is the difference of two evaluations.
        """
        a = self._acc(theta, zeta, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)
        b = self._acc(theta, zeta, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        return a[0] - b[0], a[1] - b[1], a[2] - b[2]

    def wall_effective_mass(self) -> float:
        """Effective mass [kg] of the ball centre for a horizontal force at ``z_c``, at upright.

        An impulse ``P`` on the chassis at height ``z_c`` changes the ball-centre speed by
        ``P r (M^-1 [r, z_c, 0])_phi``; its inverse is the mass the world's contact solver must
        use so that the impulse it computes to stop the device stops the ball in these dynamics.
        """
        return 1.0 / (self.params.r * self.wall_response(0.0, 0.0)[0])

    def linearize_rigid(self) -> tuple[np.ndarray, np.ndarray]:
        """Frictionless linearisation with the torso held rigid (``zeta = 0``), about upright.

        The hip torque only enters the ``zeta`` row, so holding the torso rigid leaves the
        ``[phi, theta]`` rows as the classic two-body ballbot with the upper body merged into the
        chassis. Returns ``(A, B)`` for ``x = [phi, theta, phi_dot, theta_dot]``, ``u = [tau]``.
        """
        m = self.mass_matrix([0.0, 0.0, 0.0])[:2, :2]
        dg = np.array([[0.0, 0.0], [0.0, -(self._ggl + self._gmrl)]])
        m_inv = np.linalg.inv(m)
        a = np.zeros((4, 4))
        a[:2, 2:] = np.eye(2)
        a[2:, :2] = -m_inv @ dg
        b = np.zeros((4, 1))
        b[2:, 0] = m_inv @ np.array([1.0, -1.0])
        return a, b
