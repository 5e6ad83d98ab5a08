"""The models' common ground: one base class, field helpers with units, one error vocabulary.

Every file kind is a tree of :class:`Section` models (frozen, unknown keys refused). Numbers are
declared with :func:`number` (unit, range, description), lists with :func:`items` (a cap on the
count). :func:`validate` runs a model on a :class:`~pure_courses.config.reader.Document` and turns
the first pydantic error into the project's one line ``FILE: key.path: message (line N)``, in
the same words for the same fault in every file kind.
"""

from __future__ import annotations

import difflib
import types
import typing
from collections.abc import Mapping
from typing import Annotated, Any, ClassVar, Literal, TypeVar

import annotated_types as at
from pydantic import BaseModel, ConfigDict, Field, RootModel, ValidationError, model_validator
from pydantic.fields import FieldInfo
from pydantic_core import PydanticCustomError, PydanticUndefined

from pure_courses.config.reader import Document, format_number, index_key, join_key
from pure_courses.errors import ConfigError

__all__ = [
    "Section",
    "bounded",
    "describe_value",
    "fault",
    "field",
    "format_number",
    "items",
    "number",
    "text",
    "validate",
]

M = TypeVar("M", bound=BaseModel)
REQUIRED: Any = PydanticUndefined


def describe_value(value: Any) -> str:
    """Name the YAML type of ``value`` and show it briefly, for error messages."""
    if value is None:
        return "an empty value (null)"
    if isinstance(value, bool):
        return f"boolean {str(value).lower()}"
    if isinstance(value, int) and abs(value) < 10**15:
        return f"number {value}"
    if isinstance(value, int | float):
        return f"number {format_number(value)}"
    if isinstance(value, str):
        shown = value if len(value) <= 30 else value[:27] + "..."
        return f"string {shown!r}"
    if isinstance(value, list | tuple):
        return f"a list of {len(value)} item{'s' if len(value) != 1 else ''}"
    if isinstance(value, dict):
        return "a mapping"
    return type(value).__name__


def fault(message: str, at: str = "") -> PydanticCustomError:
    """An error for a validator to raise: ``message`` at ``at`` below the value's key path."""
    return PydanticCustomError("pure_courses", "{message}", {"message": message, "at": at})


def number(
    unit: str,
    doc: str,
    default: Any = REQUIRED,
    *,
    gt: float | None = None,
    ge: float | None = None,
    lt: float | None = None,
    le: float | None = None,
) -> Any:
    """A finite number field with a unit and a range (both shown in messages and the schema)."""
    extra = {"unit": unit} if unit else None
    return Field(
        default, description=doc, strict=True, gt=gt, ge=ge, lt=lt, le=le, json_schema_extra=extra
    )


def field(doc: str, default: Any = REQUIRED) -> Any:
    """A field with a description (its type checks itself)."""
    return Field(default, description=doc)


def text(doc: str, default: Any = REQUIRED, *, nonempty: bool = False, max_length: int = 2000):
    """A string field (``nonempty`` refuses ``""``)."""
    return Field(
        default,
        description=doc,
        strict=True,
        min_length=1 if nonempty else None,
        max_length=max_length,
    )


def items(doc: str, what: str, default: Any = (), *, max_items: int, min_items: int = 0) -> Any:
    """A list field holding at most ``max_items`` entries."""
    return Field(
        default,
        description=doc,
        max_length=max_items,
        min_length=min_items or None,
        json_schema_extra={"x-items": what},
    )


def bounded(unit: str, lo: float, hi: float, kind: type = float) -> Any:
    """The type of a list item that is a number with a unit and a range ``[lo, hi]``."""
    extra = {"unit": unit} if unit else None
    return Annotated[kind, Field(strict=True, ge=lo, le=hi, json_schema_extra=extra)]


class Section(BaseModel):
    """A mapping of a file: fixed keys, frozen, unknown keys refused with a "did you mean".

    A key given as null takes its default (as if absent); a required key that is absent is
    refused with its description. ``WHAT`` names the mapping in "expected ..." messages.
    """

    model_config = ConfigDict(
        frozen=True, extra="forbid", allow_inf_nan=False, populate_by_name=False
    )
    WHAT: ClassVar[str] = ""

    @classmethod
    def expected(cls) -> str:
        """What a valid value looks like."""
        return cls.WHAT or f"a mapping with keys {', '.join(cls.model_fields)}"

    @model_validator(mode="before")
    @classmethod
    def _keys(cls, data: Any) -> Any:
        if isinstance(data, BaseModel):
            return data
        if isinstance(data, Mapping) and not isinstance(data, dict):
            data = dict(data)
        if not isinstance(data, dict):
            raise fault(f"expected {cls.expected()}, got {describe_value(data)}")
        fields = cls.model_fields
        for name in data:
            if name not in fields:
                raise fault(unknown_key_message(str(name), list(fields)), at=str(name))
        out = {}
        for name, info in fields.items():
            value = data.get(name)
            if value is None and not info.is_required():
                continue  # null means the default
            if name not in data:
                if info.is_required():
                    raise fault(f"missing required key: {lower_doc(info.description)}", at=name)
                continue
            out[name] = value
        return out


def unknown_key_message(name: str, valid: list[str]) -> str:
    """``unknown key; did you mean 'x'?`` (or the list of valid keys when nothing is close)."""
    close = difflib.get_close_matches(name, valid, n=1, cutoff=0.6)
    if close:
        return f"unknown key; did you mean '{close[0]}'?"
    shown = ", ".join(valid[:10]) + (f", ... ({len(valid)} in all)" if len(valid) > 10 else "")
    return f"unknown key; valid keys here: {shown}"


def unknown_value_message(value: str, valid: tuple[str, ...]) -> str:
    """``unknown value 'x'; did you mean 'y'? valid values: a, b``."""
    close = difflib.get_close_matches(value, valid, n=1, cutoff=0.5)
    hint = f"did you mean '{close[0]}'? " if close else ""
    return f"unknown value {value!r}; {hint}valid values: {', '.join(valid)}"


def lower_doc(doc: str | None) -> str:
    """A field's description as part of a sentence (``Goal zone.`` -> ``goal zone``)."""
    doc = (doc or "").rstrip(".")
    return doc[:1].lower() + doc[1:] if doc[1:2].islower() else doc


# --- translating pydantic's errors -----------------------------------------------------------


def _unwrap(tp: Any) -> Any:
    """The annotation without Annotated and Optional."""
    while True:
        origin = typing.get_origin(tp)
        if origin is typing.Annotated:
            tp = typing.get_args(tp)[0]
        elif origin in (typing.Union, types.UnionType):
            args = [a for a in typing.get_args(tp) if a is not type(None)]
            if len(args) != 1:
                return tp
            tp = args[0]
        else:
            return tp


def _field_at(model: type[BaseModel], loc: tuple[Any, ...]) -> tuple[FieldInfo | None, Any]:
    """The field (and its item annotation) an error location points at."""
    info: FieldInfo | None = None
    tp: Any = model
    if issubclass(model, RootModel):
        info = model.model_fields["root"]
        tp = info.annotation
    for part in loc:
        info = _item_field(tp) or info
        tp = _unwrap(tp)
        if isinstance(tp, type) and issubclass(tp, BaseModel) and isinstance(part, str):
            info = tp.model_fields.get(part)
            if info is None:
                return None, None
            tp = info.annotation
            continue
        args = typing.get_args(tp)
        origin = typing.get_origin(tp)
        if origin is tuple and Ellipsis not in args and isinstance(part, int) and args:
            tp = args[min(part, len(args) - 1)]  # a fixed tuple: the item at that position
        elif origin in (tuple, list) and args:
            tp = args[0]
        elif origin is dict and len(args) == 2:
            tp = args[1]
        else:
            return info, tp
    return _item_field(tp) or info, _unwrap(tp)


def _item_field(tp: Any) -> FieldInfo | None:
    """The constraints of a list item type declared ``Annotated[float, Field(...)]``."""
    if typing.get_origin(tp) is typing.Annotated and any(
        isinstance(a, FieldInfo) for a in typing.get_args(tp)[1:]
    ):
        return FieldInfo.from_annotation(tp)
    return None


def _shown(x: float) -> str:
    return str(x) if isinstance(x, int) else format_number(x)


def _bounds(info: FieldInfo) -> str:
    lo = hi = ""
    for m in info.metadata:
        if isinstance(m, at.Gt):
            lo = f"> {_shown(m.gt)}"
        elif isinstance(m, at.Ge):
            lo = f">= {_shown(m.ge)}"
        elif isinstance(m, at.Lt):
            hi = f"< {_shown(m.lt)}"
        elif isinstance(m, at.Le):
            hi = f"<= {_shown(m.le)}"
    unit = _extra(info, "unit")
    u = f" {unit}" if unit else ""
    if lo.startswith(">=") and hi.startswith("<="):
        return f"between {lo[3:]} and {hi[3:]}{u}"
    return " and ".join(b for b in (lo, hi) if b) + u


def _extra(info: FieldInfo | None, key: str) -> str:
    """A field's own JSON Schema entry ``key`` (``unit``, ``x-items``), or ``""``."""
    extra = info.json_schema_extra if info is not None else None
    return str(extra.get(key, "")) if isinstance(extra, dict) else ""


def _expected(info: FieldInfo | None, tp: Any) -> str:
    if isinstance(tp, type) and issubclass(tp, Section):
        return tp.expected()
    if typing.get_origin(tp) is Literal:
        return f"one of {', '.join(map(str, typing.get_args(tp)))}"
    if tp is bool:
        return "true or false"
    if tp is int:
        bounds = _bounds(info) if info is not None else ""
        return f"a whole number ({bounds})" if bounds else "a whole number"
    if tp is float:
        unit = _extra(info, "unit")
        bounds = _bounds(info) if info is not None else ""
        inner = ", ".join(p for p in (unit, bounds.removesuffix(f" {unit}")) if p)
        return f"a number ({inner})" if inner else "a number"
    if tp is str:
        nonempty = info is not None and any(isinstance(m, at.MinLen) for m in info.metadata)
        return "a non-empty string" if nonempty else "a string"
    if typing.get_origin(tp) in (tuple, list):
        return f"a list of {_extra(info, 'x-items') or 'items'}"
    if typing.get_origin(tp) is dict:
        return "a mapping"
    return "a valid value"


def _message(err: dict[str, Any], info: FieldInfo | None, tp: Any) -> str:
    kind, value, ctx = err["type"], err.get("input"), err.get("ctx") or {}
    if kind == "pure_courses":
        return str(ctx["message"])
    if kind == "literal_error":
        valid = tuple(map(str, typing.get_args(tp))) if typing.get_origin(tp) is Literal else ()
        if isinstance(value, str) and valid:
            return unknown_value_message(value, valid)
        return f"expected {_expected(info, tp)}, got {describe_value(value)}"
    if kind == "finite_number":
        return f"expected a finite number, got {value}"
    if kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        assert info is not None
        return f"must be {_bounds(info)}, got {describe_value(value).removeprefix('number ')}"
    if kind == "too_long":
        return f"has {ctx.get('actual_length')} items; at most {ctx.get('max_length')} are allowed"
    if kind == "too_short" and isinstance(value, list | tuple | dict):
        return f"has {len(value)} items; at least {ctx.get('min_length')} are needed"
    if kind == "string_too_short":
        return f"expected a non-empty string, got {describe_value(value)}"
    if kind == "string_too_long":
        return f"is {len(value)} characters long; at most {ctx.get('max_length')} are allowed"
    if kind == "int_from_float":
        return f"expected {_expected(info, int)}, got {describe_value(value)}"
    return f"expected {_expected(info, tp)}, got {describe_value(value)}"


def _key_path(loc: tuple[Any, ...], at: str = "") -> str:
    key = ""
    for part in loc:
        key = index_key(key, part) if isinstance(part, int) else join_key(key, str(part))
    if at:
        key = f"{key}{at}" if at.startswith("[") else join_key(key, at)
    return key


def to_config_error(
    model: type[BaseModel], error: ValidationError, doc: Document, prefix: str = ""
) -> ConfigError:
    """The first error of ``error`` as one :class:`ConfigError` line (with the key's line)."""
    err = error.errors(include_url=False)[0]
    loc = tuple(p for p in err["loc"] if p != "[key]")
    at = str((err.get("ctx") or {}).get("at", "")) if err["type"] == "pure_courses" else ""
    info, tp = _field_at(model, loc)
    key = _key_path(((prefix,) if prefix else ()) + loc, at)
    message = " ".join(_message(err, info, tp).split())
    line = doc.line_of(key)
    if line is not None and key:
        message += f" (line {line})"
    return ConfigError(doc.source, key, message)


def validate(model: type[M], doc: Document, prefix: str = "") -> M:
    """Validate ``doc.data`` against ``model``; the first fault as one :class:`ConfigError`.

    ``prefix`` is the key path of ``doc.data`` inside its file (for a part validated alone).
    """
    try:
        return model.model_validate(doc.data)
    except ValidationError as error:
        raise to_config_error(model, error, doc, prefix) from None
    except RecursionError:
        raise ConfigError(doc.source, "", "nested too deeply") from None
