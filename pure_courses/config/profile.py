"""The rider profile file (SPEC.md §6.1) as pydantic models: one class per section.

The file uses degrees (``*_deg``, ``*_deg_s``); :meth:`ProfileFile.build` returns the SI
:class:`~pure_courses.body.profile.RiderProfile`. To add a section: declare a :class:`Section`
subclass with its numbers (unit, range, description), add it as a field of
:class:`ProfileFile` (with a default if older files lack it) and read it in ``build``.
"""

from __future__ import annotations

import math
from typing import ClassVar, Literal

from pydantic import create_model, model_validator

from pure_courses.body.human import FIELD_RANGES, HumanSection
from pure_courses.body.profile import (
    DEFAULT_SOFT_LIMIT_STIFFNESS_NM_PER_RAD,
    DEFAULT_TWIST_TIME_CONSTANT_S,
    Neuromuscular,
    Noise,
    RiderProfile,
    Sensitivities,
    TorsoCapability,
    derived_tau_p_ref_nm,
)
from pure_courses.config.base import Section, fault, field, format_number, number, text

__all__ = [
    "HumanFile",
    "NeuromuscularFile",
    "NoiseFile",
    "ProfileFile",
    "SensitivitiesFile",
    "TorsoFile",
]


class TorsoFile(Section):
    """What the rider's torso can do: range of motion, torque and rates."""

    lean_forward_deg: float = number(
        "deg", "Forward end of the sagittal lean range, deg.", ge=1.0, le=90.0
    )
    lean_backward_deg: float = number(
        "deg", "Backward end of the sagittal lean range, deg.", ge=1.0, le=90.0
    )
    lean_side_deg: float = number(
        "deg", "Frontal lean range, symmetric left/right, deg.", ge=1.0, le=90.0
    )
    max_torque_nm: float = number("N m", "Maximum hip torque |τ_R|, N m.", ge=1.0, le=500.0)
    max_lean_rate_deg_s: float = number("deg/s", "Maximum lean rate |ζ̇|, deg/s.", ge=1.0, le=1000.0)
    twist_deg: float = number(
        "deg", "Twist range |δ| of the torso relative to the chassis, deg.", ge=1.0, le=180.0
    )
    twist_rate_deg_s: float = number("deg/s", "Maximum twist rate |δ̇|, deg/s.", ge=1.0, le=1000.0)
    twist_time_constant_s: float = number(
        "s",
        "First-order time constant with which the twist follows its target, s.",
        DEFAULT_TWIST_TIME_CONSTANT_S,
        ge=0.01,
        le=2.0,
    )
    soft_limit_stiffness_nm_per_rad: float = number(
        "N m/rad",
        "Stiffness of the soft limit that stops the lean at the range of motion, N m/rad.",
        DEFAULT_SOFT_LIMIT_STIFFNESS_NM_PER_RAD,
        ge=1.0,
        le=1e5,
    )

    def build(self) -> TorsoCapability:
        rad = math.radians
        return TorsoCapability(
            lean_forward_rad=rad(self.lean_forward_deg),
            lean_backward_rad=rad(self.lean_backward_deg),
            lean_side_rad=rad(self.lean_side_deg),
            max_torque_nm=self.max_torque_nm,
            max_lean_rate_rad_s=rad(self.max_lean_rate_deg_s),
            twist_rad=rad(self.twist_deg),
            twist_rate_rad_s=rad(self.twist_rate_deg_s),
            twist_time_constant_s=self.twist_time_constant_s,
            soft_limit_stiffness_nm_per_rad=self.soft_limit_stiffness_nm_per_rad,
        )


class NeuromuscularFile(Section):
    """PD gains of the hip toward the desired lean."""

    kp_nm_per_rad: float = number("N m/rad", "Proportional gain, N m/rad.", ge=1.0, le=1e4)
    kd_nm_s_per_rad: float = number("N m s/rad", "Derivative gain, N m s/rad.", ge=0.0, le=1e3)

    def build(self) -> Neuromuscular:
        return Neuromuscular(self.kp_nm_per_rad, self.kd_nm_s_per_rad)


class NoiseFile(Section):
    """Seeded noise the rider adds to the desired lean."""

    lean_deg: float = number("deg", "Standard deviation of the lean noise, deg.", ge=0.0, le=10.0)

    def build(self) -> Noise:
        return Noise(lean_rad=math.radians(self.lean_deg))


class SensitivitiesFile(Section):
    """Hands-free sensitivities this rider was tuned to (SPEC.md §5.2, §5.3)."""

    nu_p: float = number("", "ν_P of HACS1/HACS3.", ge=0.0, le=1.0)
    nu_i: float = number("1/s", "ν_I of HACS2/HACS3, 1/s.", ge=0.0, le=1.0)
    nu: float = number("", "ν of HICS1/HICS2.", ge=0.0, le=1.0)
    nu_z: float = number("", "ν_z of the spin law.", ge=0.0, le=1.0)

    def build(self) -> Sensitivities:
        return Sensitivities(self.nu_p, self.nu_i, self.nu, self.nu_z)


class TunedFile(Section):
    """Sensitivities ``pure-courses tune`` found for one scheme (only the scheme's own)."""

    nu: float | None = number("", "Impedance sensitivity ν, 0..1.", None, ge=0.0, le=1.0)
    nu_p: float | None = number("", "Admittance sensitivity ν_P, 0..1.", None, ge=0.0, le=1.0)
    nu_i: float | None = number("1/s", "Integral sensitivity ν_I, 1/s.", None, ge=0.0, le=1.0)
    nu_z: float | None = number("", "Spin sensitivity ν_z, 0..1.", None, ge=0.0, le=1.0)


class _HumanBase(Section):
    WHAT: ClassVar[str] = "a mapping of human braking parameters (rider_models/README.md)"
    tuned: dict[str, TunedFile] = field("Tuned sensitivities per scheme (pure-courses tune).", {})

    def build(self) -> HumanSection:
        overrides = tuple(
            (k, getattr(self, k)) for k in FIELD_RANGES if getattr(self, k) is not None
        )
        tuned = tuple(
            (scheme.lower(), tuple((k, v) for k, v in t.model_dump().items() if v is not None))
            for scheme, t in self.tuned.items()
        )
        return HumanSection(overrides, tuned)


# One field per HumanBraking parameter, with the unit and interval body/human.py declares.
HumanFile = create_model(
    "HumanFile",
    __base__=_HumanBase,
    __doc__="Human braking behaviour: overrides of the parameters derived from group and "
    "experience (body/human.py), and tuned sensitivities.",
    **{
        name: (
            float | None,
            number(
                "" if unit == "1" else unit,
                f"HumanBraking.{name} [{unit}]; derived from group and experience when absent.",
                None,
                ge=lo,
                le=hi,
            ),
        )
        for name, (unit, lo, hi) in FIELD_RANGES.items()
    },
)


class ProfileFile(Section):
    """One rider: body, torso capability, habits and tuned sensitivities (rider_models/)."""

    WHAT: ClassVar[str] = "a rider profile mapping (rider_models/README.md)"
    name: str = text("Profile name (by convention the file stem).", nonempty=True, max_length=200)
    description: str = text("Free text.", "")
    group: Literal["able_bodied", "manual_wheelchair_user"] = field("Rider group.")
    experience: Literal["novice", "experienced"] = field("Riding experience.")
    mass_kg: float = number("kg", "Body mass M, kg.", ge=30.0, le=200.0)
    height_m: float = number("m", "Body height H, m.", ge=1.0, le=2.2)
    torso: TorsoFile = field("Torso capability.")
    reaction_delay_s: float = number(
        "s", "Delay between a desired lean/twist and the torso acting on it, s.", ge=0.0, le=2.0
    )
    neuromuscular: NeuromuscularFile = field("PD gains of the hip.")
    cruise_speed_mps: float = number(
        "m/s", "Preferred cruise speed of the scripted policy, m/s.", ge=0.05, le=2.0
    )
    noise: NoiseFile = field("Lean noise.")
    sensitivities: SensitivitiesFile = field("Tuned sensitivities.")
    tau_p_ref_nm: float | None = number(
        "N m",
        "τ_p,ref, the assessed maximum interaction moment, N m; derived when absent "
        "(min(torso.max_torque_nm, m_R g l_R sin(lean_forward))).",
        None,
        ge=0.1,
        le=500.0,
    )
    human: HumanFile | None = field("Human braking behaviour and tuned sensitivities.", None)

    @model_validator(mode="after")
    def _tau_p_ref_within_torque(self) -> ProfileFile:
        limit = self.torso.max_torque_nm
        if self.tau_p_ref_nm is not None and self.tau_p_ref_nm > limit:
            raise fault(
                f"must not exceed torso.max_torque_nm ({format_number(limit)} N m), since "
                f"tau_p = -tau_R cannot be larger; got {format_number(self.tau_p_ref_nm)}",
                "tau_p_ref_nm",
            )
        return self

    def build(self, source: str = "<string>", text: str = "") -> RiderProfile:
        """The SI :class:`RiderProfile` (``source``/``text`` kept to record runs)."""
        torso = self.torso.build()
        tau_p_ref = self.tau_p_ref_nm
        if tau_p_ref is None:
            tau_p_ref = derived_tau_p_ref_nm(
                self.mass_kg, self.height_m, torso.lean_forward_rad, torso.max_torque_nm
            )
        return RiderProfile(
            name=self.name,
            group=self.group,
            experience=self.experience,
            mass_kg=self.mass_kg,
            height_m=self.height_m,
            torso=torso,
            reaction_delay_s=self.reaction_delay_s,
            neuromuscular=self.neuromuscular.build(),
            cruise_speed_mps=self.cruise_speed_mps,
            noise=self.noise.build(),
            sensitivities=self.sensitivities.build(),
            tau_p_ref_nm=tau_p_ref,
            human=None if self.human is None else self.human.build(),
            description=self.description,
            source_path=source,
            source_text=text,
        )
