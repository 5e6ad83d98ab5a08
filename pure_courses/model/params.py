"""Parameters of the rider–ballbot system as frozen dataclasses (SPEC.md §3.1).

The drivetrain comes from the package data file ``data/drivetrain.yaml``; the rider's segments come
from mass and height by Winter's anthropometric fractions; the chassis C combines the drivetrain with
the rider's lower body, which moves with the seat.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache
from importlib import resources

from pure_courses.config.kinds import read_document, require_content

__all__ = [
    "UPPER_BODY_MASS_FRACTION",
    "BallbotParams",
    "Drivetrain",
    "PlanarParams",
    "RiderBody",
    "YawParams",
    "load_drivetrain",
    "nominal_params",
    "params_for_rider",
]

# Winter, Biomechanics and Motor Control of Human Movement (HAT segment and lower body).
UPPER_BODY_MASS_FRACTION = 0.678  # head, arms, trunk / body mass
LOWER_BODY_MASS_FRACTION = 0.322  # thighs, shanks, feet / body mass (lumped into the chassis)
TRUNK_LENGTH_FRACTION = 0.288  # hip to shoulder / body height
TRUNK_COM_FRACTION = 0.626  # COM above the hip / segment length
TRUNK_GYRATION_FRACTION = 0.496  # radius of gyration about the COM / segment length

NOMINAL_RIDER_MASS_KG = 60.0
NOMINAL_RIDER_HEIGHT_M = 1.80


@dataclass(frozen=True)
class Drivetrain:
    """The device without its rider. SI units; field names carry the unit."""

    ball_radius_m: float
    ball_mass_kg: float
    ball_inertia_kgm2: float
    drivetrain_mass_kg: float
    drivetrain_com_height_m: float
    drivetrain_inertia_kgm2: float
    drivetrain_yaw_inertia_kgm2: float
    seat_height_m: float
    contact_height_m: float
    footprint_radius_m: float
    wheel_zenith_deg: float
    wheel_azimuths_deg: tuple[float, float, float]
    wheel_radius_m: float
    motor_torque_max_nm: float
    friction_viscous_nms: float
    friction_coulomb_nm: float
    friction_smoothing_rad_s: float
    rolling_resistance_nms: float
    yaw_friction_nms: float
    max_ball_rate_rad_s: float
    rider_yaw_radius_m: float
    gravity_mps2: float = 9.81

    @property
    def max_speed_mps(self) -> float:
        """Ball travel speed at ``max_ball_rate_rad_s``."""
        return self.ball_radius_m * self.max_ball_rate_rad_s


@dataclass(frozen=True)
class RiderBody:
    """The rider's segments from mass M [kg] and height H [m] (Winter's fractions, SPEC §3.1).

    Upper body (head, arms, trunk) hinged at the hip: ``m_R = 0.678 M``, segment length
    ``L = 0.288 H``, COM ``l_R = 0.626 L`` above the hip, ``I_R = m_R (0.496 L)^2`` about its COM.
    The lower body ``0.322 M`` is lumped into the chassis at the seat height.
    """

    mass_kg: float = NOMINAL_RIDER_MASS_KG
    height_m: float = NOMINAL_RIDER_HEIGHT_M

    @property
    def m_R(self) -> float:
        return UPPER_BODY_MASS_FRACTION * self.mass_kg

    @property
    def trunk_length_m(self) -> float:
        return TRUNK_LENGTH_FRACTION * self.height_m

    @property
    def l_R(self) -> float:
        return TRUNK_COM_FRACTION * self.trunk_length_m

    @property
    def I_R(self) -> float:
        return self.m_R * (TRUNK_GYRATION_FRACTION * self.trunk_length_m) ** 2

    @property
    def lower_mass_kg(self) -> float:
        return LOWER_BODY_MASS_FRACTION * self.mass_kg


@dataclass(frozen=True)
class PlanarParams:
    """Parameters of one plane of the 3-body model (ball S, chassis C, upper body R), SI units.

    Both planes (sagittal and frontal) share one set; see :class:`pure_courses.model.PlanarModel`.
    ``friction`` switches drivetrain friction and rolling resistance on or off.
    """

    r: float
    m_S: float
    I_S: float
    m_C: float
    l_C: float
    I_C: float
    m_R: float
    l_R: float
    I_R: float
    h: float
    z_c: float
    b_v: float
    tau_c: float
    omega_c: float
    b_roll: float
    g: float = 9.81
    friction: bool = True

    @property
    def total_mass_kg(self) -> float:
        return self.m_S + self.m_C + self.m_R

    def without_friction(self) -> PlanarParams:
        """The same system with drivetrain friction and rolling resistance off."""
        return replace(self, friction=False)

    def rigid(self) -> PlanarParams:
        """The classic two-body ballbot: the upper body merged into the chassis (torso rigid).

        Combined mass ``m_C + m_R``, COM height ``(m_C l_C + m_R (h + l_R)) / (m_C + m_R)`` and
        inertia about the combined COM by the parallel-axis theorem. The returned parameters have
        ``m_R = l_R = I_R = 0``: use their ``[phi, theta]`` block only.
        """
        m = self.m_C + self.m_R
        l_ = (self.m_C * self.l_C + self.m_R * (self.h + self.l_R)) / m
        inertia = (
            self.I_C
            + self.m_C * (self.l_C - l_) ** 2
            + self.I_R
            + self.m_R * (self.h + self.l_R - l_) ** 2
        )
        return replace(self, m_C=m, l_C=l_, I_C=inertia, m_R=0.0, l_R=0.0, I_R=0.0)


@dataclass(frozen=True)
class YawParams:
    """Yaw model ``I_z psi_ddot = tau_z - b_z psi_dot`` (SPEC §3.3)."""

    I_z: float
    b_z: float


@dataclass(frozen=True)
class BallbotParams:
    """Everything the physics needs for one rider on one device."""

    drivetrain: Drivetrain
    rider: RiderBody
    planar: PlanarParams
    yaw: YawParams

    @property
    def footprint_radius_m(self) -> float:
        return self.drivetrain.footprint_radius_m


@lru_cache(maxsize=8)
def load_drivetrain(path: str | None = None) -> Drivetrain:
    """Load drivetrain parameters from YAML (default: the packaged nominal PURE-like set).

    The file is checked by :class:`pure_courses.config.drivetrain.DrivetrainFile` (units and
    ranges per key); a fault is one ConfigError line.
    """
    from pure_courses.config.base import validate
    from pure_courses.config.drivetrain import DrivetrainFile
    from pure_courses.config.reader import parse_yaml

    if path is None:
        text = resources.files("pure_courses").joinpath("data/drivetrain.yaml").read_text()
        doc = parse_yaml(text, "pure_courses/data/drivetrain.yaml")
    else:
        doc = read_document(path, "a drivetrain file")
        require_content(doc, "expected a mapping of drivetrain parameters")
    return Drivetrain(**validate(DrivetrainFile, doc).model_dump())


def params_for_rider(
    mass_kg: float = NOMINAL_RIDER_MASS_KG,
    height_m: float = NOMINAL_RIDER_HEIGHT_M,
    drivetrain: Drivetrain | None = None,
    friction: bool = True,
) -> BallbotParams:
    """Build the parameters for a rider of the given mass [kg] and height [m] (SPEC §3.1).

    ``m_C = m_D + 0.322 M``, ``l_C = (m_D l_D + 0.322 M h) / m_C``,
    ``I_C = I_D + m_D (l_D - l_C)^2 + 0.322 M (h - l_C)^2``.

    Examples
    --------
    >>> p = params_for_rider(60.0, 1.80)
    >>> round(p.planar.m_R, 2), round(p.planar.m_C, 2), round(p.planar.total_mass_kg, 1)
    (40.68, 49.32, 93.6)
    """
    if not (mass_kg > 0 and height_m > 0):
        raise ValueError(f"rider mass and height must be positive, got {mass_kg} kg, {height_m} m")
    d = drivetrain or load_drivetrain()
    body = RiderBody(float(mass_kg), float(height_m))
    m_low = body.lower_mass_kg
    m_d, l_d, h = d.drivetrain_mass_kg, d.drivetrain_com_height_m, d.seat_height_m
    m_c = m_d + m_low
    l_c = (m_d * l_d + m_low * h) / m_c
    i_c = d.drivetrain_inertia_kgm2 + m_d * (l_d - l_c) ** 2 + m_low * (h - l_c) ** 2
    planar = PlanarParams(
        r=d.ball_radius_m,
        m_S=d.ball_mass_kg,
        I_S=d.ball_inertia_kgm2,
        m_C=m_c,
        l_C=l_c,
        I_C=i_c,
        m_R=body.m_R,
        l_R=body.l_R,
        I_R=body.I_R,
        h=h,
        z_c=d.contact_height_m,
        b_v=d.friction_viscous_nms,
        tau_c=d.friction_coulomb_nm,
        omega_c=d.friction_smoothing_rad_s,
        b_roll=d.rolling_resistance_nms,
        g=d.gravity_mps2,
        friction=friction,
    )
    # Rider yaw inertia: a solid cylinder of the rider's whole mass (SPEC §3.3).
    i_rider_z = 0.5 * body.mass_kg * d.rider_yaw_radius_m**2
    yaw = YawParams(I_z=d.drivetrain_yaw_inertia_kgm2 + i_rider_z, b_z=d.yaw_friction_nms)
    return BallbotParams(drivetrain=d, rider=body, planar=planar, yaw=yaw)


def nominal_params(friction: bool = True) -> BallbotParams:
    """The nominal tuning rider (60 kg, 1.80 m) on the nominal drivetrain."""
    return params_for_rider(NOMINAL_RIDER_MASS_KG, NOMINAL_RIDER_HEIGHT_M, friction=friction)
