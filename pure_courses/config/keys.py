"""The key script file: timed key presses for the keyboard proxy rider, as pydantic models."""

from __future__ import annotations

from typing import Any, ClassVar, Literal

from pydantic import Field, RootModel, field_validator, model_validator

from pure_courses.config.base import Section, describe_value, fault, field, number

__all__ = ["KEY_NAMES", "MAX_EVENTS", "KeyEventFile", "KeyScriptFile"]

# The rider's keys, then practice mode's session keys (c: next hands-free scheme).
KEY_NAMES = ("w", "up", "s", "down", "a", "left", "d", "right", "q", "e", "c")
MAX_EVENTS = 100_000
KeyName = Literal[KEY_NAMES]


class KeyEventFile(Section):
    """One entry: at ``t`` seconds the key goes down, or up."""

    WHAT: ClassVar[str] = "a mapping {t: seconds, down|up: key}"
    t: float = number("s", "Simulated time of the event, s.", ge=0.0, le=3600.0)
    down: KeyName | None = field(
        "Key pressed at t (w/up, s/down, a/left, d/right, q, e; c: next scheme, practice).", None
    )
    up: KeyName | None = field("Key released at t.", None)

    @field_validator("down", "up", mode="before")
    @classmethod
    def _lower(cls, value: Any) -> Any:
        return value.lower() if isinstance(value, str) else value

    @model_validator(mode="after")
    def _one_action(self) -> KeyEventFile:
        if (self.down is None) == (self.up is None):
            raise fault("needs exactly one of 'down' or 'up'")
        return self


class KeyScriptFile(RootModel[tuple[KeyEventFile, ...]]):
    """A key script: a list of ``{t: seconds, down|up: key}`` entries (simulated seconds)."""

    root: tuple[KeyEventFile, ...] = Field(max_length=MAX_EVENTS)

    @model_validator(mode="before")
    @classmethod
    def _list(cls, data: Any) -> Any:
        if not isinstance(data, list | tuple):
            raise fault(
                f"expected a list of {{t: seconds, down|up: key}} entries, got "
                f"{describe_value(data)}"
            )
        return data
