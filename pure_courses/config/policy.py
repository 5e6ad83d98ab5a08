"""Policy files and inline policy options (``--policy FILE``, a batch spec's ``policy:``).

A policy file is ``{name: NAME, option: value, ...}``; each registered policy declares its
options as a model, so an unknown option, a missing timeline or a NaN lean is refused in one line
before any run starts.
"""

from __future__ import annotations

import dataclasses
import typing
from typing import Annotated, Any, ClassVar, Literal

from pydantic import ConfigDict, Field, RootModel, create_model

from pure_courses.config.base import Section, bounded, describe_value, field, items, number
from pure_courses.config.keys import KeyEventFile
from pure_courses.config.reader import Document
from pure_courses.errors import ConfigError

__all__ = ["POLICY_MODELS", "PolicyFile", "policy_options"]

MAX_LEAN_RAD = 1.6  # a desired lean or twist beyond ~92 deg is never meant
_T = bounded("s", 0.0, 3600.0)
_LEAN = bounded("rad", -MAX_LEAN_RAD, MAX_LEAN_RAD)


class TimelineOptions(Section):
    """A prescribed timeline of desired lean and twist."""

    name: Literal["timeline"] = field("Policy name.")
    points: tuple[tuple[_T, _LEAN, _LEAN, _LEAN], ...] = items(
        "Points [t (s), lean_f (rad), lean_l (rad), twist (rad)], held or interpolated.",
        "[t, lean_f, lean_l, twist] points",
        ...,
        max_items=100_000,
        min_items=1,
    )
    interpolate: bool = Field(True, strict=True, description="Interpolate between points.")


class KeyboardOptions(Section):
    """The keyboard proxy rider, driven headless by a key script."""

    name: Literal["keyboard"] = field("Policy name.")
    key_script: str | tuple[KeyEventFile, ...] | None = field(
        "A key script file, or its list of {t, down|up: key} entries.", None
    )
    lean_fraction: float = number(
        "", "Share of the lean range a held key asks for.", 0.5, ge=0.0, le=1.0
    )
    twist_fraction: float = number(
        "", "Share of the twist range a held key asks for.", 0.5, ge=0.0, le=1.0
    )


class ReplayOptions(Section):
    """Play a recorded run's targets back."""

    name: Literal["replay"] = field("Policy name.")
    recording: str = Field(description="The recording file (pure-courses run --record).")
    rider_every: int | None = Field(
        None, strict=True, ge=1, le=1000, description="Control steps per decision."
    )


_UNITS = {"mps2": "m/s^2", "mps": "m/s", "s": "s", "m": "m", "rad_s": "rad/s", "per_m": "1/m"}


def _unit(name: str) -> str:
    for suffix, unit in sorted(_UNITS.items(), key=lambda kv: -len(kv[0])):
        if name.endswith("_" + suffix):
            return unit
    return ""


def _scripted_options() -> type[Section]:
    """The scripted rider's options: its cruise speed and every named gain (same names)."""
    from pure_courses.policies.scripted import ScriptedGains

    fields: dict[str, Any] = {
        "name": (Literal["scripted"], field("Policy name.")),
        "cruise_speed_mps": (
            float | None,
            number("m/s", "Cruise speed instead of the profile's, m/s.", None, ge=0.05, le=2.0),
        ),
    }
    for f in dataclasses.fields(ScriptedGains):
        unit = _unit(f.name)
        doc = f"Scripted-rider gain {f.name} (default {f.default:g}{' ' + unit if unit else ''})."
        fields[f.name] = (float, number(unit, doc, float(f.default), ge=0.0, le=100.0))
    model = create_model("ScriptedOptions", __base__=Section, **fields)
    model.__doc__ = "The scripted rider: route following, speed plan, gap acceptance, braking."
    return model


POLICY_MODELS: dict[str, type[Section]] = {
    "scripted": _scripted_options(),
    "keyboard": KeyboardOptions,
    "replay": ReplayOptions,
    "timeline": TimelineOptions,
}


class PolicyFile(
    RootModel[
        Annotated[
            typing.Union[tuple(POLICY_MODELS.values())],  # noqa: UP007 - built from the table
            Field(discriminator="name"),
        ]
    ]
):
    """A policy file: ``{name: scripted|keyboard|replay|timeline, option: value, ...}``."""

    model_config = ConfigDict(defer_build=True)  # only the JSON Schema uses the union
    WHAT: ClassVar[str] = "a mapping with the policy's name and its options"


def policy_options(data: Any, source: str, lines: dict[str, int] | None = None, prefix: str = ""):
    """Validate ``{name: NAME, ...options}`` → ``(name, options)``; one ConfigError line if not.

    ``prefix`` is the key path of the mapping in its file (``policy`` in a batch spec).
    """
    from pure_courses.config.base import unknown_value_message, validate

    where = prefix or ""
    if not isinstance(data, dict):
        raise ConfigError(source, where, f"expected {PolicyFile.WHAT}, got {describe_value(data)}")
    name = data.get("name")
    if not isinstance(name, str) or name not in POLICY_MODELS:
        key = f"{where}.name" if where else "name"
        message = (
            unknown_value_message(name, tuple(POLICY_MODELS))
            if isinstance(name, str)
            else f"expected a policy name ({', '.join(POLICY_MODELS)}), got {describe_value(name)}"
        )
        raise ConfigError(source, key, message)
    model = validate(POLICY_MODELS[name], Document(source, data, lines or {}), prefix=prefix)
    options = {k: getattr(model, k) for k in data if k != "name"}
    if isinstance(options.get("key_script"), tuple):
        options["key_script"] = [e.model_dump(exclude_none=True) for e in options["key_script"]]
    return name, options
