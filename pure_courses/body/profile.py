"""Rider profiles (SPEC.md §6.1): ``rider_models/*.yaml`` → frozen :class:`RiderProfile`.

A profile describes one rider's body and habits: anthropometrics, torso capability (range of
motion, torque, rates), reaction delay, neuromuscular PD gains, preferred cruise speed, lean noise
and the hands-free sensitivities the rider was tuned to. The YAML surface uses degrees (``*_deg``);
the dataclass stores SI (``*_rad``, ``*_rad_s``). The file format is the models of
:mod:`pure_courses.config.profile`; every fault in a file is refused with one line
``FILE: key.path: message (line N)`` (:class:`~pure_courses.errors.ConfigError`).

Loading them from files is :mod:`pure_courses.body.load`.

Examples
--------
>>> from pure_courses.body import load_profile, parse_profile
>>> p = load_profile("mwcu-novice")
>>> p.group, p.mass_kg, round(p.torso.lean_forward_rad, 4)
('manual_wheelchair_user', 63.0, 0.2793)
>>> round(math.degrees(p.lean_rom_rad), 6)
25.0
>>> parse_profile(p.to_dict()) == p
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal, get_args

__all__ = [
    "EXPERIENCES",
    "GROUPS",
    "Experience",
    "Neuromuscular",
    "Noise",
    "RiderGroup",
    "RiderProfile",
    "Sensitivities",
    "TorsoCapability",
    "derived_tau_p_ref_nm",
]

RiderGroup = Literal["able_bodied", "manual_wheelchair_user"]
Experience = Literal["novice", "experienced"]
GROUPS: tuple[str, ...] = get_args(RiderGroup)
EXPERIENCES: tuple[str, ...] = get_args(Experience)

GRAVITY_MPS2 = 9.81  # g, as in pure_courses/data/drivetrain.yaml
# Winter's anthropometric tables (SPEC.md §3.1): upper body (head, arms, trunk) from mass M and
# height H: m_R = 0.678 M, segment length L = 0.288 H, COM l_R = 0.626 L above the hip.
UPPER_BODY_MASS_FRACTION = 0.678
UPPER_BODY_LENGTH_FRACTION = 0.288
UPPER_BODY_COM_FRACTION = 0.626

DEFAULT_TWIST_TIME_CONSTANT_S = 0.25
DEFAULT_SOFT_LIMIT_STIFFNESS_NM_PER_RAD = 3000.0


@dataclass(frozen=True)
class TorsoCapability:
    """What the rider's torso can do (SPEC.md §6.1, used by the torso layer of §6.2).

    Attributes
    ----------
    lean_forward_rad, lean_backward_rad : float
        Sagittal range of motion of the lean ζ relative to the chassis, each > 0 [rad].
    lean_side_rad : float
        Frontal range of motion, symmetric left/right, > 0 [rad].
    max_torque_nm : float
        Maximum hip torque |τ_R| [N m].
    max_lean_rate_rad_s : float
        Maximum lean rate |ζ̇| [rad/s].
    twist_rad : float
        Twist range |δ| of the torso relative to the chassis [rad].
    twist_rate_rad_s : float
        Maximum twist rate |δ̇| [rad/s].
    twist_time_constant_s : float
        First-order time constant with which the twist follows its target [s].
    soft_limit_stiffness_nm_per_rad : float
        Stiffness of the soft limit that stops the lean at the range of motion [N m/rad].
    """

    lean_forward_rad: float
    lean_backward_rad: float
    lean_side_rad: float
    max_torque_nm: float
    max_lean_rate_rad_s: float
    twist_rad: float
    twist_rate_rad_s: float
    twist_time_constant_s: float = DEFAULT_TWIST_TIME_CONSTANT_S
    soft_limit_stiffness_nm_per_rad: float = DEFAULT_SOFT_LIMIT_STIFFNESS_NM_PER_RAD


@dataclass(frozen=True)
class Neuromuscular:
    """PD gains of the hip toward the desired lean: τ_R = kp (ζ_d − ζ) − kd ζ̇ + gravity comp.

    Attributes
    ----------
    kp_nm_per_rad : float
        Proportional gain [N m/rad].
    kd_nm_s_per_rad : float
        Derivative gain [N m s/rad].
    """

    kp_nm_per_rad: float
    kd_nm_s_per_rad: float


@dataclass(frozen=True)
class Noise:
    """Seeded noise the rider adds to the desired lean.

    Attributes
    ----------
    lean_rad : float
        Standard deviation of the lean noise [rad].
    """

    lean_rad: float


@dataclass(frozen=True)
class Sensitivities:
    """Hands-free sensitivities this rider was tuned to (SPEC.md §5.2, §5.3).

    Attributes
    ----------
    nu_p : float
        ν_P of HACS1/HACS3, in [0, 1].
    nu_i : float
        ν_I of HACS2/HACS3, in [0, 1] [1/s].
    nu : float
        ν of HICS1/HICS2, in [0, 1].
    nu_z : float
        ν_z of the spin law, in [0, 1].
    """

    nu_p: float
    nu_i: float
    nu: float
    nu_z: float


@dataclass(frozen=True)
class RiderProfile:
    """One rider, as loaded from ``rider_models/<name>.yaml`` (SI units inside).

    Equality and hashing ignore ``source_path`` and ``source_text``: two profiles are equal
    when they describe the same rider.

    Attributes
    ----------
    name : str
        Profile name (by convention the file stem).
    group : {"able_bodied", "manual_wheelchair_user"}
    experience : {"novice", "experienced"}
    mass_kg : float
        Body mass M [kg].
    height_m : float
        Body height H [m].
    torso : TorsoCapability
    reaction_delay_s : float
        Delay between a desired lean/twist and the torso acting on it [s].
    neuromuscular : Neuromuscular
    cruise_speed_mps : float
        Preferred cruise speed of the scripted policy [m/s].
    noise : Noise
    sensitivities : Sensitivities
    tau_p_ref_nm : float
        τ_p,ref, the assessed maximum interaction moment that normalises
        τ̃ = clip(τ_p / τ_p,ref, −1, 1) in the hands-free schemes [N m]. When the file does not
        give it, :func:`derived_tau_p_ref_nm`.
    description : str
        Free text, optional.
    source_path : str
        File the profile came from, or a label such as ``<string>``.
    source_text : str
        The file's text, so a run can record exactly what it used.
    """

    name: str
    group: RiderGroup
    experience: Experience
    mass_kg: float
    height_m: float
    torso: TorsoCapability
    reaction_delay_s: float
    neuromuscular: Neuromuscular
    cruise_speed_mps: float
    noise: Noise
    sensitivities: Sensitivities
    tau_p_ref_nm: float
    description: str = ""
    human: Any = None  # the optional `human` section (body/human.py: HumanSection) or None
    source_path: str = field(default="<string>", compare=False, repr=False)
    source_text: str = field(default="", compare=False, repr=False)

    @property
    def lean_rom_rad(self) -> float:
        """Sagittal range of motion ζ_ROM = forward + backward [rad] (braking effort Q)."""
        return self.torso.lean_forward_rad + self.torso.lean_backward_rad

    @property
    def sagittal_range_rad(self) -> tuple[float, float]:
        """Allowed sagittal lean (−backward, +forward) [rad]."""
        return (-self.torso.lean_backward_rad, self.torso.lean_forward_rad)

    @property
    def frontal_range_rad(self) -> tuple[float, float]:
        """Allowed frontal lean (−side, +side) [rad]; positive is to the left."""
        return (-self.torso.lean_side_rad, self.torso.lean_side_rad)

    @property
    def twist_range_rad(self) -> tuple[float, float]:
        """Allowed twist (−twist, +twist) [rad]; positive is counter-clockwise."""
        return (-self.torso.twist_rad, self.torso.twist_rad)

    @property
    def max_lean_rate_rad_s(self) -> float:
        """Maximum lean rate ζ̇_max [rad/s]."""
        return self.torso.max_lean_rate_rad_s

    @property
    def max_twist_rate_rad_s(self) -> float:
        """Maximum twist rate [rad/s]."""
        return self.torso.twist_rate_rad_s

    @property
    def max_torque_nm(self) -> float:
        """Maximum hip torque τ_R,max [N m]."""
        return self.torso.max_torque_nm

    @property
    def lean_noise_rad(self) -> float:
        """Standard deviation of the lean noise [rad]."""
        return self.noise.lean_rad

    def to_dict(self) -> dict[str, Any]:
        """Return the YAML-shaped mapping (degrees), with every optional key resolved.

        ``parse_profile(p.to_dict()) == p`` for any profile read from a file: angles are
        written as the shortest decimal degree value that converts back to the same radians.
        """
        t = self.torso
        out: dict[str, Any] = {"name": self.name}
        if self.description:
            out["description"] = self.description
        out |= {
            "group": self.group,
            "experience": self.experience,
            "mass_kg": self.mass_kg,
            "height_m": self.height_m,
            "torso": {
                "lean_forward_deg": _deg(t.lean_forward_rad),
                "lean_backward_deg": _deg(t.lean_backward_rad),
                "lean_side_deg": _deg(t.lean_side_rad),
                "max_torque_nm": t.max_torque_nm,
                "max_lean_rate_deg_s": _deg(t.max_lean_rate_rad_s),
                "twist_deg": _deg(t.twist_rad),
                "twist_rate_deg_s": _deg(t.twist_rate_rad_s),
                "twist_time_constant_s": t.twist_time_constant_s,
                "soft_limit_stiffness_nm_per_rad": t.soft_limit_stiffness_nm_per_rad,
            },
            "reaction_delay_s": self.reaction_delay_s,
            "neuromuscular": {
                "kp_nm_per_rad": self.neuromuscular.kp_nm_per_rad,
                "kd_nm_s_per_rad": self.neuromuscular.kd_nm_s_per_rad,
            },
            "cruise_speed_mps": self.cruise_speed_mps,
            "noise": {"lean_deg": _deg(self.noise.lean_rad)},
            "sensitivities": {
                "nu_p": self.sensitivities.nu_p,
                "nu_i": self.sensitivities.nu_i,
                "nu": self.sensitivities.nu,
                "nu_z": self.sensitivities.nu_z,
            },
            "tau_p_ref_nm": self.tau_p_ref_nm,
        }
        if self.human is not None:
            out["human"] = self.human.to_dict()
        return out


def derived_tau_p_ref_nm(
    mass_kg: float, height_m: float, lean_forward_rad: float, max_torque_nm: float
) -> float:
    """Default τ_p,ref: the static moment of the full forward lean, capped by the torso torque.

    Notes
    -----
    τ_p,ref = min(τ_R,max, m_R g l_R sin ζ_fwd), with m_R = 0.678 M and
    l_R = 0.626 · 0.288 H (Winter). Holding a static lean ζ with the chassis upright gives
    τ_p ≈ m_R g l_R sin ζ (SPEC.md §3.4), so τ̃ = 1 at the edge of the forward range.

    Examples
    --------
    >>> round(derived_tau_p_ref_nm(60.0, 1.80, math.radians(22.0), 70.0), 2)
    48.51
    """
    m_r = UPPER_BODY_MASS_FRACTION * mass_kg
    l_r = UPPER_BODY_COM_FRACTION * UPPER_BODY_LENGTH_FRACTION * height_m
    return min(max_torque_nm, m_r * GRAVITY_MPS2 * l_r * math.sin(lean_forward_rad))


# --------------------------------------------------------------------------------------------
# Files and names


def _deg(x_rad: float) -> float:
    """Shortest decimal degree value d with ``math.radians(d) == x_rad`` (exact round trip)."""
    d = math.degrees(x_rad)
    for digits in range(16):
        candidate = round(d, digits)
        if math.radians(candidate) == x_rad:
            return candidate
    for candidate in (d, math.nextafter(d, math.inf), math.nextafter(d, -math.inf)):
        if math.radians(candidate) == x_rad:
            return candidate
    return d
