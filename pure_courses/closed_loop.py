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

from pure_courses.control.balance import BalancePlane, PIConfig
from pure_courses.control.lqr import CONTROL_DT_S, BalanceDesign, YawDesign, nominal_designs
from pure_courses.control.schemes import Scheme, scheme_from_values
from pure_courses.control.sensors import SensorConfig, Sensors
from pure_courses.control.spin import SpinControl
from pure_courses.model import OmniwheelMap, PlanarModel, YawModel, params_for_rider
from pure_courses.model.params import BallbotParams
from pure_courses.rider.profile import RiderProfile
from pure_courses.rider.torso import TorsoLayer, TorsoParams

__all__ = ["ClosedLoop", "LoopConfig"]


@dataclass(frozen=True)
class LoopConfig:
    """Rates and switches of the closed loop.

    ``dt`` is the control period (200 Hz); the dynamics are integrated with ``substeps`` steps of
    ``integrator`` per period (RK4 x 1 by default: see benchmarks/RESULTS.md).
    """

    dt: float = CONTROL_DT_S  # [s]
    substeps: int = 1
    integrator: str = "rk4"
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
        self.reset()

    # ------------------------------------------------------------------ state
    def reset(
        self, x: float = 0.0, y: float = 0.0, heading: float = 0.0, tilt_f: float = 0.0
    ) -> None:
        """Upright rest at world position ``(x, y)`` [m] and ``heading`` [rad]."""
        self.t = 0.0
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
        c, s = math.cos(self.psi), math.sin(self.psi)
        v_f, v_l = self.r * self.x_f[3], self.r * self.x_l[3]
        return c * v_f - s * v_l, s * v_f + c * v_l

    @property
    def speed(self) -> float:
        """Ball-centre speed over the floor [m/s]."""
        return self.r * math.hypot(self.x_f[3], self.x_l[3])

    # ------------------------------------------------------------------ one period
    def step(
        self,
        lean_f: float,
        lean_l: float,
        twist: float,
        f_ext_f: float = 0.0,
        f_ext_l: float = 0.0,
    ) -> None:
        """Advance one control period with the rider's desired lean (sagittal, frontal) and
        twist [rad], and a horizontal wall force on the chassis in the body frame [N]."""
        cfg = self.config
        dt = cfg.dt
        torso = self.torso
        torso.set_targets(lean_f, lean_l, twist)
        tau_R_f, tau_R_l = torso.update(self.x_f, self.x_l)
        sens = self.sensors
        sens.read(
            self.t, self.x_f, self.x_l, self.psi, self.psi_dot, torso.delta, -tau_R_f, -tau_R_l
        )
        ref = self.tau_p_ref
        tt_f = max(-1.0, min(1.0, sens.tau_p_f / ref))
        tt_l = max(-1.0, min(1.0, sens.tau_p_l / ref))
        saturated = self.sat_scale < 1.0
        cmd_f = self.plane_f.update(sens.theta_f, sens.theta_dot_f, sens.phi_dot_f, tt_f, saturated)
        cmd_l = self.plane_l.update(sens.theta_l, sens.theta_dot_l, sens.phi_dot_l, tt_l, saturated)
        cmd_z = self.spin.update(sens.torso_yaw, sens.psi, sens.psi_dot)
        (tau_f, tau_l, tau_z), self.motors, self.sat_scale = self.wheels.saturate(
            cmd_f, cmd_l, cmd_z
        )
        self.tau_f, self.tau_l, self.tau_z = tau_f, tau_l, tau_z
        self.f_ext_f, self.f_ext_l = f_ext_f, f_ext_l
        phi_f0, phi_l0, psi0 = self.x_f[0], self.x_l[0], self.psi
        step = self.model.step
        self.x_f = step(self.x_f, tau_f, tau_R_f, f_ext_f, dt, cfg.substeps, cfg.integrator)
        self.x_l = step(self.x_l, tau_l, tau_R_l, f_ext_l, dt, cfg.substeps, cfg.integrator)
        self.psi, self.psi_dot = self.yaw_model.step(self.psi, self.psi_dot, tau_z, dt)
        # Dead-reckon the ball centre in the world with the mid-period heading.
        mid = 0.5 * (psi0 + self.psi)
        c, s = math.cos(mid), math.sin(mid)
        ds_f = self.r * (self.x_f[0] - phi_f0)
        ds_l = self.r * (self.x_l[0] - phi_l0)
        self.pos_x += c * ds_f - s * ds_l
        self.pos_y += s * ds_f + c * ds_l
        self.t += dt
