"""The drivetrain parameter file (``pure_courses/data/drivetrain.yaml``) as a pydantic model."""

from __future__ import annotations

from typing import Any, ClassVar

from pure_courses.config.base import REQUIRED, Section, bounded, field, number

__all__ = ["DrivetrainFile"]

_AZ = bounded("deg", -360.0, 360.0)


def _n(unit: str, doc: str, lo: float, hi: float, default: Any = REQUIRED) -> Any:
    return number(unit, doc, default, ge=lo, le=hi)


class DrivetrainFile(Section):
    """The device without its rider (SPEC.md §3.1); SI units, field names carry the unit."""

    WHAT: ClassVar[str] = "a mapping of drivetrain parameters"
    ball_radius_m: float = _n("m", "Ball radius r, m.", 0.02, 1.0)
    ball_mass_kg: float = _n("kg", "Ball mass m_S, kg.", 0.1, 100.0)
    ball_inertia_kgm2: float = _n(
        "kg m^2", "Ball inertia I_S with reflected drive, kg m^2.", 1e-4, 10.0
    )
    drivetrain_mass_kg: float = _n("kg", "Drivetrain and seat mass m_D, kg.", 1.0, 500.0)
    drivetrain_com_height_m: float = _n("m", "COM height l_D above the ball centre, m.", 0.0, 2.0)
    drivetrain_inertia_kgm2: float = _n(
        "kg m^2", "Pitch/roll inertia I_D about its COM, kg m^2.", 1e-3, 100.0
    )
    drivetrain_yaw_inertia_kgm2: float = _n("kg m^2", "Yaw inertia I_Dz, kg m^2.", 1e-3, 100.0)
    seat_height_m: float = _n("m", "Seat height h above the ball centre, m.", 0.05, 2.0)
    contact_height_m: float = _n("m", "Wall contact height z_c above the ball centre, m.", 0.0, 2.0)
    footprint_radius_m: float = _n("m", "Floor footprint radius, m.", 0.05, 2.0)
    wheel_zenith_deg: float = _n("deg", "Omniwheel zenith angle alpha, deg.", 1.0, 89.0)
    wheel_azimuths_deg: tuple[_AZ, _AZ, _AZ] = field("Azimuths beta_i of the three wheels, deg.")
    wheel_radius_m: float = _n("m", "Omniwheel radius r_W, m.", 0.005, 0.5)
    motor_torque_max_nm: float = _n("N m", "Per-motor torque limit, N m.", 0.1, 1000.0)
    friction_viscous_nms: float = _n("N m s", "Viscous friction b_v, N m s.", 0.0, 100.0)
    friction_coulomb_nm: float = _n("N m", "Coulomb friction tau_c, N m.", 0.0, 100.0)
    friction_smoothing_rad_s: float = _n("rad/s", "Coulomb smoothing omega_c, rad/s.", 1e-3, 100.0)
    rolling_resistance_nms: float = _n("N m s", "Rolling resistance b_roll, N m s.", 0.0, 100.0)
    yaw_friction_nms: float = _n("N m s", "Yaw friction b_z, N m s.", 0.0, 100.0)
    max_ball_rate_rad_s: float = _n(
        "rad/s", "Ball rate phi_dot_max of the schemes, rad/s.", 0.1, 200.0
    )
    rider_yaw_radius_m: float = _n("m", "Radius of the rider's yaw-inertia cylinder, m.", 0.01, 1.0)
    gravity_mps2: float = _n("m/s^2", "Gravity g, m/s^2.", 1.0, 30.0, 9.81)
