# Compiled with Cython (setup.py's COMPILED), typed by closed_loop.pxd beside this file: a class
# declared there has only the attributes listed there, so a new attribute needs its line in
# closed_loop.pxd (with its C type) or the build fails; moving this module moves its .pxd too.
# After an edit this source runs (one warning) until `pip install -e .` rebuilds it.
"""One control period of the whole rider–ballbot: torso, sensors, controller, motors, dynamics.

This is what the course simulation loop calls every 5 ms (SPEC.md §5, §6.2, §9). It imports no
world, renderer or telemetry: the world passes in the wall force (body frame) and reads back the
velocity. Order within a period, all inputs held over it (zero-order hold):

1. the torso layer turns the rider's (delayed) targets into hip torques ``tau_R`` and the twist;
2. sensors sample the state and the interaction moment ``tau_p = -tau_R``;
3. the hands-free scheme and the LQR-PI cascade give ``tau_f, tau_l``, spin control ``tau_z``;
4. the omniwheel map saturates the motors, keeping the torque direction;
5. both planes are integrated (with the wall force), and yaw.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from pure_courses.body.profile import RiderProfile
from pure_courses.body.torso import TorsoLayer, TorsoParams
from pure_courses.control.balance import BalancePlane, PIConfig
from pure_courses.control.lqr import CONTROL_DT_S, BalanceDesign, YawDesign, nominal_designs
from pure_courses.control.schemes import Scheme, scheme_from_values
from pure_courses.control.sensors import SensorConfig, Sensors
from pure_courses.control.spin import SpinControl
from pure_courses.model import OmniwheelMap, PlanarModel, YawModel, body_to_world, params_for_rider
from pure_courses.model.params import BallbotParams

__all__ = ["ClosedLoop", "LoopConfig"]


@dataclass(frozen=True)
class LoopConfig:
    """Rates and switches of the closed loop.

    ``dt`` is the control period (200 Hz); the dynamics are integrated with ``substeps`` steps of
    ``integrator`` per period (one explicit-midpoint step by default: see benchmarks/RESULTS.md).
    """

    dt: float = CONTROL_DT_S  # [s]
    substeps: int = 1
    integrator: str = "midpoint"
    friction: bool = True
    pi: PIConfig = field(default_factory=PIConfig)
    sensors: SensorConfig = field(default_factory=SensorConfig)


class ClosedLoop:
    """The rider on the device under a hands-free scheme, advanced one control period at a time.

    Parameters
    ----------
    profile : RiderProfile
        The rider: body (mass, height), torso capability, tau_p_ref and default sensitivities.
    scheme : str or Scheme
        Scheme name (its sensitivities from the profile unless ``sensitivities`` override them)
        or a ready :class:`Scheme` (copied for the frontal plane).
    sensitivities : dict, optional
        Overrides of ``nu``, ``nu_p``, ``nu_i``, ``nu_z``.
    seed : int
        Seed of the sensor noise (runs are deterministic for a seed).
    """

    def __init__(
        self,
        profile: RiderProfile,
        scheme: str | Scheme = "hacs3",
        sensitivities: dict[str, float | None] | None = None,
        config: LoopConfig | None = None,
        seed: int = 0,
        params: BallbotParams | None = None,
        designs: tuple[BalanceDesign, YawDesign] | None = None,
    ):
        self.config = config or LoopConfig()
        cfg = self.config
        self.profile = profile
        self.params = params or params_for_rider(
            profile.mass_kg, profile.height_m, friction=cfg.friction
        )
        self.balance_design, self.yaw_design = designs or nominal_designs(cfg.dt)
        self.model = PlanarModel(self.params)
        self.yaw_model = YawModel(self.params)
        self.wheels = OmniwheelMap(self.params)
        self.r = self.params.planar.r
        phi_dot_max = self.params.drivetrain.max_ball_rate_rad_s
        sens = dict(vars(profile.sensitivities))
        sens.update({k: v for k, v in (sensitivities or {}).items() if v is not None})
        if isinstance(scheme, Scheme):
            scheme_f = scheme.copy()
        else:
            scheme_f = scheme_from_values(scheme, sens, phi_dot_max=phi_dot_max)
        self.plane_f = BalancePlane(self.balance_design, scheme_f, cfg.pi)
        self.plane_l = BalancePlane(self.balance_design, scheme_f.copy(), cfg.pi)
        self.spin = SpinControl(self.yaw_design, sens.get("nu_z", 1.0))
        self.torso = TorsoLayer(TorsoParams.from_profile(profile, self.params), cfg.dt)
        self.sensors = Sensors(cfg.sensors, cfg.dt, seed=seed)
        self.tau_p_ref = profile.tau_p_ref_nm
        self.track_position = True  # dead reckoning; a world that owns the position turns it off
        self.reset()

    # ------------------------------------------------------------------ state
    def reset(
        self, x: float = 0.0, y: float = 0.0, heading: float = 0.0, tilt_f: float = 0.0
    ) -> None:
        """Upright rest at world position ``(x, y)`` [m] and ``heading`` [rad]."""
        self.t = 0.0
        self._steps = 0
        self.x_f = (0.0, tilt_f, 0.0, 0.0, 0.0, 0.0)
        self.x_l = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        self.psi = heading
        self.psi_dot = 0.0
        self.pos_x, self.pos_y = x, y
        self.tau_f = self.tau_l = self.tau_z = 0.0
        self.motors = (0.0, 0.0, 0.0)
        self.sat_scale = 1.0
        self.f_ext_f = self.f_ext_l = 0.0
        self.plane_f.reset()
        self.plane_l.reset()
        self.torso.reset()
        self.sensors.reset()
        self.spin.tau_z = 0.0

    @property
    def scheme_name(self) -> str:
        return self.plane_f.scheme.name

    def sensitivities(self) -> dict[str, float]:
        """Current sensitivities of the scheme, plus ``nu_z``."""
        out = self.plane_f.scheme.sensitivities()
        out["nu_z"] = self.spin.nu_z
        return out

    def set_sensitivities(self, **values: float) -> None:
        """Change sensitivities live (both planes; ``nu_z`` for spin). Validated to [0, 1]."""
        for key, value in values.items():
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"{key} must be in [0, 1], got {value}")
            if key == "nu_z":
                self.spin.set_nu_z(value)
            elif key in ("nu", "nu_p", "nu_i"):
                setattr(self.plane_f.scheme, key, float(value))
                setattr(self.plane_l.scheme, key, float(value))
            else:
                raise ValueError(f"unknown sensitivity {key!r}; valid: nu, nu_p, nu_i, nu_z")

    def velocity_world(self) -> tuple[float, float]:
        """Ball-centre velocity in the world [m/s]: ``R(psi) [r phi_dot_f, r phi_dot_l]``."""
        return body_to_world(self.psi, self.r * self.x_f[3], self.r * self.x_l[3])

    @property
    def speed(self) -> float:
        """Ball-centre speed over the floor [m/s]."""
        return self.r * math.hypot(self.x_f[3], self.x_l[3])

    def stop_into(self, nx: float, ny: float) -> float:
        """Remove the ball's velocity into a wall whose inward normal is ``(nx, ny)`` (world, unit).

        An impulse on the chassis at ``z_c`` (``Q = P [r, z_c cos(theta), 0]`` per plane, split
        along the normal) that leaves the ball-centre velocity along the normal at zero. It mops
        up what the controller adds to the speed within the period after the world's contact
        force has already acted. Returns the impulse magnitude [N s] (0 when moving away).
        """
        c, s = math.cos(self.psi), math.sin(self.psi)
        n_f, n_l = c * nx + s * ny, -s * nx + c * ny
        r = self.r
        v_n = r * (self.x_f[3] * n_f + self.x_l[3] * n_l)
        if v_n <= 0.0:
            return 0.0
        x_f, x_l = self.x_f, self.x_l
        d_f = self.model.wall_response(x_f[1], x_f[2])  # q_dot change per N s
        d_l = self.model.wall_response(x_l[1], x_l[2])
        impulse = v_n / (r * (n_f * n_f * d_f[0] + n_l * n_l * d_l[0]))
        p_f, p_l = -impulse * n_f, -impulse * n_l
        self.x_f = (*x_f[:3], x_f[3] + p_f * d_f[0], x_f[4] + p_f * d_f[1], x_f[5] + p_f * d_f[2])
        self.x_l = (*x_l[:3], x_l[3] + p_l * d_l[0], x_l[4] + p_l * d_l[1], x_l[5] + p_l * d_l[2])
        # Report it with the period's wall force.
        self.f_ext_f -= impulse * n_f / self.config.dt
        self.f_ext_l -= impulse * n_l / self.config.dt
        return impulse

    def _step_against_wall(
        self, tau_f: float, tau_l: float, tau_R_f: float, tau_R_l: float, normal
    ) -> None:
        """Midpoint step of both planes with the wall's constraint force ``lambda >= 0`` along
        ``-normal`` (body frame) chosen at each evaluation so the ball does not accelerate into
        the wall. The mean wall force (given plus constraint) is kept in ``f_ext_f/l``."""
        acc = self.model._acc
        response = self.model.wall_response
        n_f, n_l = normal
        f_f, f_l = self.f_ext_f, self.f_ext_l

        def pair(xf, xl):
            af = acc(xf[1], xf[2], xf[3], xf[4], xf[5], tau_f, tau_R_f, f_f)
            al = acc(xl[1], xl[2], xl[3], xl[4], xl[5], tau_l, tau_R_l, f_l)
            push = n_f * af[0] + n_l * al[0]
            if push <= 0.0:
                return af, al, 0.0
            gf = response(xf[1], xf[2])  # accelerations per newton of wall force
            gl = response(xl[1], xl[2])
            lam = push / (n_f * n_f * gf[0] + n_l * n_l * gl[0])
            af = tuple(a - lam * n_f * g for a, g in zip(af, gf, strict=True))
            al = tuple(a - lam * n_l * g for a, g in zip(al, gl, strict=True))
            return af, al, lam

        h = self.config.dt
        h2 = 0.5 * h
        xf, xl = self.x_f, self.x_l
        af, al, _ = pair(xf, xl)
        mf = (xf[0] + h2 * xf[3], xf[1] + h2 * xf[4], xf[2] + h2 * xf[5],
              xf[3] + h2 * af[0], xf[4] + h2 * af[1], xf[5] + h2 * af[2])  # fmt: skip
        ml = (xl[0] + h2 * xl[3], xl[1] + h2 * xl[4], xl[2] + h2 * xl[5],
              xl[3] + h2 * al[0], xl[4] + h2 * al[1], xl[5] + h2 * al[2])  # fmt: skip
        bf, bl, lam = pair(mf, ml)
        self.x_f = (xf[0] + h * mf[3], xf[1] + h * mf[4], xf[2] + h * mf[5],
                    xf[3] + h * bf[0], xf[4] + h * bf[1], xf[5] + h * bf[2])  # fmt: skip
        self.x_l = (xl[0] + h * ml[3], xl[1] + h * ml[4], xl[2] + h * ml[5],
                    xl[3] + h * bl[0], xl[4] + h * bl[1], xl[5] + h * bl[2])  # fmt: skip
        self.f_ext_f = f_f - lam * n_f
        self.f_ext_l = f_l - lam * n_l

    # ------------------------------------------------------------------ one period
    def step(
        self,
        lean_f: float,
        lean_l: float,
        twist: float,
        f_ext_f: float = 0.0,
        f_ext_l: float = 0.0,
        wall_normal: tuple[float, float] | None = None,
    ) -> None:
        """Advance one control period with the rider's desired lean (sagittal, frontal) and
        twist [rad], and a horizontal wall force on the chassis in the body frame [N].

        ``wall_normal`` (body frame, unit, pointing into the wall) says the device touches a
        wall: the wall then also holds the ball — a unilateral constraint force at ``z_c`` keeps
        the ball-centre acceleration into the wall at zero over the period, and any velocity
        into the wall left at its end is removed by an impulse (:meth:`stop_into`).
        """
        cfg = self.config
        dt: float = cfg.dt
        torso = self.torso
        x_f, x_l = self.x_f, self.x_l
        torso.set_targets(lean_f, lean_l, twist)
        tau_R_f: float
        tau_R_l: float
        tau_R_f, tau_R_l = torso.update(x_f, x_l)
        sens = self.sensors
        sens.read(self.t, x_f, x_l, self.psi, self.psi_dot, torso.delta, -tau_R_f, -tau_R_l)
        ref: float = self.tau_p_ref
        tt_f: float = sens.tau_p_f / ref
        tt_f = 1.0 if tt_f > 1.0 else (-1.0 if tt_f < -1.0 else tt_f)
        tt_l: float = sens.tau_p_l / ref
        tt_l = 1.0 if tt_l > 1.0 else (-1.0 if tt_l < -1.0 else tt_l)
        saturated = self.sat_scale < 1.0
        cmd_f = self.plane_f.update(sens.theta_f, sens.theta_dot_f, sens.phi_dot_f, tt_f, saturated)
        cmd_l = self.plane_l.update(sens.theta_l, sens.theta_dot_l, sens.phi_dot_l, tt_l, saturated)
        cmd_z = self.spin.update(sens.torso_yaw, sens.psi, sens.psi_dot)
        (tau_f, tau_l, tau_z), self.motors, self.sat_scale = self.wheels.saturate(
            cmd_f, cmd_l, cmd_z
        )
        self.tau_f, self.tau_l, self.tau_z = tau_f, tau_l, tau_z
        self.f_ext_f, self.f_ext_l = f_ext_f, f_ext_l
        psi0 = self.psi
        if wall_normal is None:
            step = self.model.step
            sub, method = cfg.substeps, cfg.integrator
            self.x_f = step(x_f, tau_f, tau_R_f, f_ext_f, dt, sub, method)
            self.x_l = step(x_l, tau_l, tau_R_l, f_ext_l, dt, sub, method)
        else:
            self._step_against_wall(tau_f, tau_l, tau_R_f, tau_R_l, wall_normal)
            c0, s0 = math.cos(psi0), math.sin(psi0)
            n_f, n_l = wall_normal
            self.stop_into(c0 * n_f - s0 * n_l, s0 * n_f + c0 * n_l)
        self.psi, self.psi_dot = self.yaw_model.step(psi0, self.psi_dot, tau_z, dt)
        if self.track_position:
            # Dead-reckon the ball centre in the world with the mid-period heading.
            mid = 0.5 * (psi0 + self.psi)
            c, s = math.cos(mid), math.sin(mid)
            ds_f = self.r * (self.x_f[0] - x_f[0])
            ds_l = self.r * (self.x_l[0] - x_l[0])
            self.pos_x += c * ds_f - s * ds_l
            self.pos_y += s * ds_f + c * ds_l
        self._steps += 1
        self.t = self._steps * dt  # exact multiples of dt, no running sum
