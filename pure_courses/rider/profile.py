"""Rider profiles (SPEC.md §6.1): ``rider_models/*.yaml`` → frozen :class:`RiderProfile`.

A profile describes one rider's body and habits: anthropometrics, torso capability (range of
motion, torque, rates), reaction delay, neuromuscular PD gains, preferred cruise speed, lean noise
and the hands-free sensitivities the rider was tuned to. The YAML surface uses degrees (``*_deg``);
the dataclass stores SI (``*_rad``, ``*_rad_s``). Every fault in a file is refused with one line
``FILE: key.path: message`` (:class:`~pure_courses.errors.ConfigError`).

Examples
--------
>>> p = load_profile("mwcu-novice")
>>> p.group, p.mass_kg, round(p.torso.lean_forward_rad, 4)
('manual_wheelchair_user', 63.0, 0.2793)
>>> round(math.degrees(p.lean_rom_rad), 6)
25.0
>>> parse_profile(p.to_dict()) == p
True
"""

from __future__ import annotations

import difflib
import functools
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, get_args

import yaml

from pure_courses.errors import ConfigError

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
    "list_profiles",
    "load_profile",
    "nominal_profile",
    "parse_profile",
    "profile_from_text",
    "rider_models_dir",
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
    human: Any = None  # the optional `human` section (rider/human.py: HumanSection) or None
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


def rider_models_dir() -> Path:
    """Directory of the shipped profiles: ``rider_models/`` next to the ``pure_courses/`` package.

    The package is installed editable, so the directory is found relative to this file.
    """
    return Path(__file__).resolve().parents[2] / "rider_models"


def list_profiles() -> list[str]:
    """Names of the shipped profiles (file stems in :func:`rider_models_dir`), sorted."""
    return sorted(p.stem for p in rider_models_dir().glob("*.yaml"))


def load_profile(path_or_name: str | os.PathLike[str]) -> RiderProfile:
    """Load a rider profile from a YAML file or by name.

    Parameters
    ----------
    path_or_name : str or path-like
        A path to a YAML file, or a bare name such as ``nominal`` or ``mwcu-novice`` (a string
        without a directory part and without a ``.yaml``/``.yml`` suffix), which resolves to
        ``rider_models/<name>.yaml``.

    Returns
    -------
    RiderProfile

    Raises
    ------
    ConfigError
        One line ``FILE: key.path: message`` for a missing file or any fault in it.
    """
    path = _resolve(path_or_name)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(str(path), "", _not_found_message(path)) from None
    except IsADirectoryError:
        raise ConfigError(str(path), "", "is a directory, not a rider profile file") from None
    except UnicodeDecodeError:
        raise ConfigError(str(path), "", "is not UTF-8 text") from None
    except OSError as exc:
        raise ConfigError(str(path), "", f"cannot be read: {exc.strerror}") from None
    return profile_from_text(text, source=str(path))


@functools.cache
def nominal_profile() -> RiderProfile:
    """The nominal 60 kg, 1.80 m tuning rider (``rider_models/nominal.yaml``)."""
    return load_profile("nominal")


def profile_from_text(text: str, source: str = "<string>") -> RiderProfile:
    """Parse a profile from YAML text (e.g. the ``source_text`` a recording carries).

    Parameters
    ----------
    text : str
        YAML document.
    source : str
        File name or label used in error messages and stored as ``source_path``.
    """
    return parse_profile(_load_yaml(text, source), source=source, text=text)


def _resolve(path_or_name: str | os.PathLike[str]) -> Path:
    if isinstance(path_or_name, str):
        bare = (
            path_or_name
            and os.sep not in path_or_name
            and "/" not in path_or_name
            and not path_or_name.endswith((".yaml", ".yml"))
        )
        if bare:
            return rider_models_dir() / f"{path_or_name}.yaml"
    return Path(path_or_name)


def _not_found_message(path: Path) -> str:
    siblings = sorted(p.name for p in path.parent.glob("*.yaml")) if path.parent.is_dir() else []
    close = difflib.get_close_matches(path.name, siblings, n=1)
    if close:
        return f"file not found; did you mean '{path.parent / close[0]}'?"
    if path.parent.resolve() == rider_models_dir():
        return f"file not found; shipped profiles: {', '.join(list_profiles())}"
    return "file not found"


_FAST_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml's parser, ~10x faster


def _load_yaml(text: str, source: str) -> Any:
    try:
        root = yaml.compose(text, Loader=_FAST_LOADER)
    except yaml.YAMLError:
        root = None  # the pure parser below reports the fault in its own words
    else:
        if root is not None:
            _refuse_duplicate_keys(root, "", source)
        return yaml.load(text, Loader=_FAST_LOADER)
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
        if root is not None:
            _refuse_duplicate_keys(root, "", source)
        return yaml.safe_load(text)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        what = exc.problem or exc.context or "invalid YAML"
        raise ConfigError(source, "", f"YAML syntax error{where}: {what}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(source, "", f"YAML error: {exc}") from None


def _refuse_duplicate_keys(node: yaml.Node, path: str, source: str) -> None:
    if isinstance(node, yaml.MappingNode):
        seen: set[str] = set()
        for key_node, value_node in node.value:
            key = str(key_node.value)
            child = _join(path, key)
            if key in seen:
                line = key_node.start_mark.line + 1
                raise ConfigError(source, child, f"duplicate key (again at line {line})")
            seen.add(key)
            _refuse_duplicate_keys(value_node, child, source)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _refuse_duplicate_keys(item, f"{path}[{i}]", source)


# --------------------------------------------------------------------------------------------
# Schema and validation


@dataclass(frozen=True)
class _Num:
    """A numeric key: its unit, its allowed interval and, if optional, its default."""

    unit: str
    lo: float
    hi: float
    lo_open: bool = False
    default: float | None = None
    optional: bool = False  # optional without a default: absent means "derive it"

    @property
    def required(self) -> bool:
        return self.default is None and not self.optional

    def interval(self) -> str:
        left = "(" if self.lo_open else "["
        hi = "inf" if math.isinf(self.hi) else f"{self.hi:g}"
        unit = f" {self.unit}" if self.unit else ""
        return f"{left}{self.lo:g}, {hi}]{unit}"

    def contains(self, x: float) -> bool:
        above = x > self.lo if self.lo_open else x >= self.lo
        return above and x <= self.hi


_POS = {"lo": 0.0, "lo_open": True}

TORSO_KEYS: dict[str, _Num] = {
    "lean_forward_deg": _Num("deg", hi=90.0, **_POS),
    "lean_backward_deg": _Num("deg", hi=90.0, **_POS),
    "lean_side_deg": _Num("deg", hi=90.0, **_POS),
    "max_torque_nm": _Num("N m", hi=500.0, **_POS),
    "max_lean_rate_deg_s": _Num("deg/s", hi=1000.0, **_POS),
    "twist_deg": _Num("deg", hi=180.0, **_POS),
    "twist_rate_deg_s": _Num("deg/s", hi=1000.0, **_POS),
    "twist_time_constant_s": _Num("s", hi=2.0, default=DEFAULT_TWIST_TIME_CONSTANT_S, **_POS),
    "soft_limit_stiffness_nm_per_rad": _Num(
        "N m/rad", hi=1e5, default=DEFAULT_SOFT_LIMIT_STIFFNESS_NM_PER_RAD, **_POS
    ),
}
NEUROMUSCULAR_KEYS: dict[str, _Num] = {
    "kp_nm_per_rad": _Num("N m/rad", hi=1e4, **_POS),
    "kd_nm_s_per_rad": _Num("N m s/rad", lo=0.0, hi=1e3),
}
NOISE_KEYS: dict[str, _Num] = {"lean_deg": _Num("deg", lo=0.0, hi=10.0)}
SENSITIVITY_KEYS: dict[str, _Num] = {
    "nu_p": _Num("", lo=0.0, hi=1.0),
    "nu_i": _Num("1/s", lo=0.0, hi=1.0),
    "nu": _Num("", lo=0.0, hi=1.0),
    "nu_z": _Num("", lo=0.0, hi=1.0),
}
SECTIONS: dict[str, dict[str, _Num]] = {
    "torso": TORSO_KEYS,
    "neuromuscular": NEUROMUSCULAR_KEYS,
    "noise": NOISE_KEYS,
    "sensitivities": SENSITIVITY_KEYS,
}
TOP_NUMBERS: dict[str, _Num] = {
    "mass_kg": _Num("kg", lo=30.0, hi=200.0),
    "height_m": _Num("m", lo=1.0, hi=2.2),
    "reaction_delay_s": _Num("s", lo=0.0, hi=2.0),
    "cruise_speed_mps": _Num("m/s", hi=2.0, **_POS),  # 2.0 m/s ≙ φ̇_max = 17.6 rad/s
    "tau_p_ref_nm": _Num("N m", hi=500.0, optional=True, **_POS),
}
TOP_STRINGS: dict[str, tuple[str, ...] | None] = {
    "name": None,
    "description": None,
    "group": GROUPS,
    "experience": EXPERIENCES,
}
OPTIONAL_TOP = frozenset({"description", "tau_p_ref_nm", "human"})
TOP_KEYS: tuple[str, ...] = (
    "name",
    "description",
    "group",
    "experience",
    "mass_kg",
    "height_m",
    "torso",
    "reaction_delay_s",
    "neuromuscular",
    "cruise_speed_mps",
    "noise",
    "sensitivities",
    "tau_p_ref_nm",
    "human",
)


def parse_profile(
    data: Mapping[str, Any], source: str = "<string>", text: str = ""
) -> RiderProfile:
    """Validate a YAML-shaped mapping (degrees) and build a :class:`RiderProfile` (SI).

    Parameters
    ----------
    data : mapping
        As read from a profile file, or as returned by :meth:`RiderProfile.to_dict`.
    source : str
        File name or label for error messages; stored as ``source_path``.
    text : str
        Source text to store as ``source_text``.

    Raises
    ------
    ConfigError
        At the first fault: unknown key (with a "did you mean"), missing key, wrong type,
        value outside its range or not one of the allowed words.
    """
    if data is None:
        raise ConfigError(source, "", "is empty; expected a rider profile mapping")
    top = _mapping(data, "", TOP_KEYS, source)
    _check_unknown(top, "", TOP_KEYS, source)
    for key in TOP_KEYS:
        if key not in top and key not in OPTIONAL_TOP:
            raise ConfigError(source, key, f"missing required key ({_expects(key)})")
    strings = {k: _string(top, k, source) for k in TOP_STRINGS if k in top}
    nums = {k: _number(top, k, spec, source) for k, spec in TOP_NUMBERS.items()}
    sec = {name: _section(top, name, keys, source) for name, keys in SECTIONS.items()}
    t = sec["torso"]
    torso = TorsoCapability(
        lean_forward_rad=math.radians(t["lean_forward_deg"]),
        lean_backward_rad=math.radians(t["lean_backward_deg"]),
        lean_side_rad=math.radians(t["lean_side_deg"]),
        max_torque_nm=t["max_torque_nm"],
        max_lean_rate_rad_s=math.radians(t["max_lean_rate_deg_s"]),
        twist_rad=math.radians(t["twist_deg"]),
        twist_rate_rad_s=math.radians(t["twist_rate_deg_s"]),
        twist_time_constant_s=t["twist_time_constant_s"],
        soft_limit_stiffness_nm_per_rad=t["soft_limit_stiffness_nm_per_rad"],
    )
    tau_p_ref = nums["tau_p_ref_nm"]
    if tau_p_ref is None:
        tau_p_ref = derived_tau_p_ref_nm(
            nums["mass_kg"], nums["height_m"], torso.lean_forward_rad, torso.max_torque_nm
        )
    elif tau_p_ref > torso.max_torque_nm:
        raise ConfigError(
            source,
            "tau_p_ref_nm",
            f"must not exceed torso.max_torque_nm ({torso.max_torque_nm:g} N m), since "
            f"tau_p = -tau_R cannot be larger; got {tau_p_ref:g}",
        )
    return RiderProfile(
        name=strings["name"],
        group=strings["group"],
        experience=strings["experience"],
        mass_kg=nums["mass_kg"],
        height_m=nums["height_m"],
        torso=torso,
        reaction_delay_s=nums["reaction_delay_s"],
        neuromuscular=Neuromuscular(**sec["neuromuscular"]),
        cruise_speed_mps=nums["cruise_speed_mps"],
        noise=Noise(lean_rad=math.radians(sec["noise"]["lean_deg"])),
        sensitivities=Sensitivities(**sec["sensitivities"]),
        tau_p_ref_nm=tau_p_ref,
        description=strings.get("description", ""),
        human=_human(top, source),
        source_path=source,
        source_text=text,
    )


def _human(top: Mapping[str, Any], source: str) -> Any:
    """The optional ``human`` section (braking parameters, tuned sensitivities), or None."""
    if top.get("human") is None:
        return None
    from pure_courses.rider.human import parse_human_section

    return parse_human_section(top["human"], source)


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def _kind(value: Any) -> str:
    if isinstance(value, bool):
        return f"boolean {str(value).lower()}"
    if isinstance(value, int | float):
        return f"number {value!r}"
    if isinstance(value, str):
        return f"string {value!r}"
    if value is None:
        return "nothing (null)"
    if isinstance(value, Mapping):
        return "a mapping"
    if isinstance(value, list | tuple):
        return "a list"
    return type(value).__name__


def _mapping(value: Any, path: str, keys: tuple[str, ...], source: str) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        if path:
            message = f"expected a mapping with keys {', '.join(keys)}; got {_kind(value)}"
        else:
            message = (
                f"expected a rider profile mapping (rider_models/README.md); got {_kind(value)}"
            )
        raise ConfigError(source, path, message)
    return value


def _check_unknown(
    data: Mapping[str, Any], path: str, allowed: tuple[str, ...], source: str
) -> None:
    # Checked before missing keys: a typo is the likeliest reason a required key looks missing.
    for key in data:
        if key not in allowed:
            close = difflib.get_close_matches(str(key), allowed, n=1)
            hint = f"did you mean '{close[0]}'?" if close else f"valid keys: {', '.join(allowed)}"
            raise ConfigError(source, _join(path, str(key)), f"unknown key; {hint}")


def _expects(key: str) -> str:
    if key in TOP_NUMBERS:
        return f"a number in {TOP_NUMBERS[key].interval()}"
    if key in SECTIONS:
        return f"a mapping with keys {', '.join(SECTIONS[key])}"
    words = TOP_STRINGS.get(key)
    return f"one of {', '.join(words)}" if words else "a non-empty string"


def _string(data: Mapping[str, Any], key: str, source: str) -> str:
    value = data[key]
    words = TOP_STRINGS[key]
    if not isinstance(value, str) or (key == "name" and not value.strip()):
        raise ConfigError(source, key, f"expected {_expects(key)}; got {_kind(value)}")
    if words is not None and value not in words:
        close = difflib.get_close_matches(value, words, n=1, cutoff=0.5)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        raise ConfigError(source, key, f"must be one of {', '.join(words)}; got {value!r}{hint}")
    return value


def _number(
    data: Mapping[str, Any], key: str, spec: _Num, source: str, path: str = ""
) -> float | None:
    """The value of a numeric key as float; its default (None if it has none) when absent."""
    where = _join(path, key)
    if key not in data:
        if spec.required:
            message = f"missing required key (a number in {spec.interval()})"
            raise ConfigError(source, where, message)
        return spec.default
    value = data[key]
    if isinstance(value, bool) or not isinstance(value, int | float):
        message = f"expected a number in {spec.interval()}; got {_kind(value)}"
        raise ConfigError(source, where, message)
    x = float(value)
    if not math.isfinite(x) or not spec.contains(x):
        raise ConfigError(source, where, f"must be in {spec.interval()}; got {value!r}")
    return x


def _section(
    top: Mapping[str, Any], name: str, keys: dict[str, _Num], source: str
) -> dict[str, Any]:
    names = tuple(keys)
    data = _mapping(top[name], name, names, source)
    _check_unknown(data, name, names, source)
    return {k: _number(data, k, spec, source, path=name) for k, spec in keys.items()}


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
