"""The course format's key tables: one source for the parser, the JSON Schema and the docs.

Each mapping of a course file is an :class:`Obj` listing its :class:`Key` s (name, kind,
description with unit, required or default). ``Obj.check`` turns a loaded YAML value into
plain Python values (floats, tuples, dicts with every default filled in) or raises a
:class:`Fault` naming the key path; ``Obj.json_schema`` describes the same thing as JSON
Schema. Geometry that needs more than one key (a start inside a wall...) is checked later, in
:mod:`pure_courses.course.schema`.
"""

from __future__ import annotations

import copy
import difflib
import math
from dataclasses import dataclass, field
from typing import Any

__all__ = [
    "COURSE",
    "NO_DEFAULT",
    "Choice",
    "Enum",
    "Fault",
    "Key",
    "Kind",
    "ListOf",
    "Number",
    "Obj",
    "Pair",
    "PointKind",
    "Polyline",
    "Text",
    "Variants",
    "describe_value",
    "format_number",
    "index_key",
    "join_key",
    "unknown_key_message",
]

_SAME_POINT_M = 1e-6  # consecutive points closer than a micrometre make a zero-length segment


class Fault(Exception):
    """A fault at a key path; the loader adds the file name and turns it into a ConfigError.

    Parameters
    ----------
    key : str
        Key path such as ``hallways[0].width`` (empty for the whole document).
    message : str
        What is wrong and what would be valid.
    """

    def __init__(self, key: str, message: str):
        super().__init__(f"{key}: {message}" if key else message)
        self.key = key
        self.message = message


class _NoDefault:
    def __repr__(self) -> str:
        return "NO_DEFAULT"


NO_DEFAULT: Any = _NoDefault()
"""Marks a key without a default (required, or optional and then ``None`` when absent)."""


def join_key(parent: str, name: str) -> str:
    """Key path of mapping entry ``name`` under ``parent`` (``a.b``)."""
    return f"{parent}.{name}" if parent else name


def index_key(parent: str, index: int) -> str:
    """Key path of list item ``index`` under ``parent`` (``a[3]``)."""
    return f"{parent}[{index}]"


def format_number(x: float) -> str:
    """A number as a short string (``0.6``, ``4``, ``1.25e-07``)."""
    return f"{x:.6g}"


def describe_value(value: Any) -> str:
    """Name the YAML type of ``value`` and show it briefly, for error messages."""
    if value is None:
        return "an empty value (null)"
    if isinstance(value, bool):
        return f"boolean {str(value).lower()}"
    if isinstance(value, int | float):
        return f"number {format_number(value)}"
    if isinstance(value, str):
        shown = value if len(value) <= 30 else value[:27] + "..."
        return f"string {shown!r}"
    if isinstance(value, list):
        return f"a list of {len(value)} item{'s' if len(value) != 1 else ''}"
    if isinstance(value, dict):
        return "a mapping"
    return type(value).__name__


def unknown_key_message(name: str, valid: list[str]) -> str:
    """``unknown key; did you mean 'x'?`` (or the list of valid keys when nothing is close)."""
    close = difflib.get_close_matches(name, valid, n=1, cutoff=0.6)
    if close:
        return f"unknown key; did you mean '{close[0]}'?"
    return f"unknown key; valid keys here: {', '.join(valid)}"


class Kind:
    """A kind of value in a course file: checks a YAML value and describes it as JSON Schema."""

    def expected(self) -> str:
        """What a valid value looks like, for 'expected ...' messages."""
        raise NotImplementedError

    def check(self, value: Any, key: str) -> Any:
        """Return the normalised value or raise :class:`Fault` at ``key``."""
        raise NotImplementedError

    def json_schema(self) -> dict[str, Any]:
        """JSON Schema (draft 2020-12) of this kind of value."""
        raise NotImplementedError


def _lower_doc(doc: str) -> str:
    """A key's description as the tail of a sentence: ``radius of the goal zone, m (> 0)``."""
    doc = doc.rstrip(".")
    return doc[:1].lower() + doc[1:]


def _unit_suffix(unit: str) -> str:
    return f" {unit}" if unit else ""


@dataclass(frozen=True)
class Number(Kind):
    """A finite number (booleans refused), optionally bounded.

    Parameters
    ----------
    unit : str
        Unit shown in messages and descriptions (``m``, ``s``, ``m/s``, ``deg``; ``""`` for
        fractions).
    gt, ge, le : float or None
        Exclusive lower, inclusive lower and inclusive upper bounds.
    """

    unit: str = ""
    gt: float | None = None
    ge: float | None = None
    le: float | None = None

    def expected(self) -> str:
        return f"a number ({self.unit})" if self.unit else "a number"

    def _bounds(self) -> str:
        u = _unit_suffix(self.unit)
        if self.ge is not None and self.le is not None:
            return f"between {format_number(self.ge)} and {format_number(self.le)}{u}"
        if self.gt is not None:
            return f"> {format_number(self.gt)}{u}"
        if self.ge is not None:
            return f">= {format_number(self.ge)}{u}"
        return f"<= {format_number(self.le)}{u}" if self.le is not None else ""

    def check(self, value: Any, key: str) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise Fault(key, f"expected {self.expected()}, got {describe_value(value)}")
        x = float(value)
        if not math.isfinite(x):
            raise Fault(key, f"expected a finite number, got {value}")
        if (
            (self.gt is not None and not x > self.gt)
            or (self.ge is not None and not x >= self.ge)
            or (self.le is not None and not x <= self.le)
        ):
            raise Fault(key, f"must be {self._bounds()}, got {format_number(x)}")
        return x

    def json_schema(self) -> dict[str, Any]:
        schema: dict[str, Any] = {"type": "number"}
        if self.gt is not None:
            schema["exclusiveMinimum"] = self.gt
        if self.ge is not None:
            schema["minimum"] = self.ge
        if self.le is not None:
            schema["maximum"] = self.le
        return schema


@dataclass(frozen=True)
class Text(Kind):
    """A string; ``nonempty`` refuses ``""``."""

    nonempty: bool = False

    def expected(self) -> str:
        return "a non-empty string" if self.nonempty else "a string"

    def check(self, value: Any, key: str) -> str:
        if not isinstance(value, str) or (self.nonempty and not value.strip()):
            raise Fault(key, f"expected {self.expected()}, got {describe_value(value)}")
        return value

    def json_schema(self) -> dict[str, Any]:
        return {"type": "string", "minLength": 1} if self.nonempty else {"type": "string"}


@dataclass(frozen=True)
class Enum(Kind):
    """One string out of a fixed set."""

    values: tuple[str, ...]

    def expected(self) -> str:
        return f"one of {', '.join(self.values)}"

    def check(self, value: Any, key: str) -> str:
        valid = ", ".join(self.values)
        if not isinstance(value, str):
            raise Fault(key, f"expected one of {valid}; got {describe_value(value)}")
        if value not in self.values:
            close = difflib.get_close_matches(value, self.values, n=1, cutoff=0.5)
            hint = f"did you mean '{close[0]}'? " if close else ""
            raise Fault(key, f"unknown value {value!r}; {hint}valid values: {valid}")
        return value

    def json_schema(self) -> dict[str, Any]:
        return {"type": "string", "enum": list(self.values)}


_COORD = Number(unit="m")


@dataclass(frozen=True)
class PointKind(Kind):
    """A point ``[x, y]`` in metres."""

    def expected(self) -> str:
        return "a point [x, y] (m)"

    def check(self, value: Any, key: str) -> tuple[float, float]:
        if not isinstance(value, list) or len(value) != 2:
            raise Fault(key, f"expected {self.expected()}, got {describe_value(value)}")
        return (
            _COORD.check(value[0], index_key(key, 0)),
            _COORD.check(value[1], index_key(key, 1)),
        )

    def json_schema(self) -> dict[str, Any]:
        return {"$ref": "#/$defs/point"}


POINT = PointKind()


@dataclass(frozen=True)
class Pair(Kind):
    """Two positive numbers such as a size ``[w, h]``."""

    unit: str = "m"
    label: str = "[w, h]"

    def expected(self) -> str:
        return f"{self.label} ({self.unit}, both > 0)"

    def check(self, value: Any, key: str) -> tuple[float, float]:
        if not isinstance(value, list) or len(value) != 2:
            raise Fault(key, f"expected {self.expected()}, got {describe_value(value)}")
        number = Number(unit=self.unit, gt=0.0)
        return (
            number.check(value[0], index_key(key, 0)),
            number.check(value[1], index_key(key, 1)),
        )

    def json_schema(self) -> dict[str, Any]:
        item = {"type": "number", "exclusiveMinimum": 0}
        return {"type": "array", "items": item, "minItems": 2, "maxItems": 2}


@dataclass(frozen=True)
class Polyline(Kind):
    """A list of points ``[[x, y], ...]`` (m) with no zero-length segment.

    Parameters
    ----------
    min_points, max_points : int
        Allowed number of points (``max_points`` 0 for no limit).
    """

    min_points: int = 2
    max_points: int = 0

    def expected(self) -> str:
        if self.max_points == self.min_points:
            return f"exactly {self.min_points} points [[x0, y0], [x1, y1]] (m)"
        return f"a list of at least {self.min_points} points [[x0, y0], [x1, y1], ...] (m)"

    def check(self, value: Any, key: str) -> tuple[tuple[float, float], ...]:
        if not isinstance(value, list):
            raise Fault(key, f"expected {self.expected()}, got {describe_value(value)}")
        if len(value) == 2 and all(isinstance(v, int | float) for v in value):
            raise Fault(key, f"expected {self.expected()}, got a single point {value}")
        n = len(value)
        if n < self.min_points or (self.max_points and n > self.max_points):
            raise Fault(key, f"expected {self.expected()}, got {n} point{'s' if n != 1 else ''}")
        points = tuple(POINT.check(v, index_key(key, i)) for i, v in enumerate(value))
        for i in range(1, n):
            (x0, y0), (x1, y1) = points[i - 1], points[i]
            if math.hypot(x1 - x0, y1 - y0) < _SAME_POINT_M:
                raise Fault(
                    index_key(key, i),
                    f"zero-length segment: [{format_number(x1)}, {format_number(y1)}] repeats "
                    "the previous point; remove one of them",
                )
        return points

    def json_schema(self) -> dict[str, Any]:
        schema: dict[str, Any] = {
            "type": "array",
            "items": {"$ref": "#/$defs/point"},
            "minItems": self.min_points,
        }
        if self.max_points:
            schema["maxItems"] = self.max_points
        return schema


@dataclass(frozen=True)
class ListOf(Kind):
    """A list of items of one kind."""

    item: Kind
    what: str = "items"

    def expected(self) -> str:
        return f"a list of {self.what}"

    def check(self, value: Any, key: str) -> tuple[Any, ...]:
        if not isinstance(value, list):
            raise Fault(key, f"expected {self.expected()}, got {describe_value(value)}")
        return tuple(self.item.check(v, index_key(key, i)) for i, v in enumerate(value))

    def json_schema(self) -> dict[str, Any]:
        return {"type": "array", "items": self.item.json_schema()}


@dataclass(frozen=True)
class Choice(Kind):
    """A one-key mapping choosing an option: ``{circle: 0.3}`` or ``{box: [0.4, 0.6]}``.

    ``check`` returns ``(option_name, option_value)``.
    """

    options: tuple[tuple[str, Kind, str], ...]  # (name, kind, description)

    def expected(self) -> str:
        return " or ".join(f"{{{name}: {kind.expected()}}}" for name, kind, _ in self.options)

    def check(self, value: Any, key: str) -> tuple[str, Any]:
        names = [name for name, _, _ in self.options]
        if not isinstance(value, dict):
            raise Fault(key, f"expected {self.expected()}, got {describe_value(value)}")
        for name in value:
            if name not in names:
                raise Fault(join_key(key, str(name)), unknown_key_message(str(name), names))
        if len(value) != 1:
            raise Fault(key, f"give exactly one of {', '.join(names)}, got {len(value)}")
        name, raw = next(iter(value.items()))
        kinds = {n: k for n, k, _ in self.options}
        return name, kinds[name].check(raw, join_key(key, name))

    def json_schema(self) -> dict[str, Any]:
        properties = {}
        for name, kind, doc in self.options:
            properties[name] = {**kind.json_schema(), "description": doc}
        return {
            "type": "object",
            "properties": properties,
            "additionalProperties": False,
            "minProperties": 1,
            "maxProperties": 1,
        }


@dataclass(frozen=True)
class Key:
    """One key of a mapping: its name, kind, description (with unit) and default.

    A key is required, or has a YAML-level ``default`` (filled in when the key is absent or
    empty), or neither (then it is ``None`` when absent; used for shape-specific keys).
    """

    name: str
    kind: Kind
    doc: str
    required: bool = False
    default: Any = NO_DEFAULT

    @property
    def has_default(self) -> bool:
        """Whether the key has a default value."""
        return self.default is not NO_DEFAULT


@dataclass(frozen=True)
class Variants:
    """Keys needed (and allowed) per value of a discriminating key such as ``shape``."""

    key: str
    needs: tuple[tuple[str, tuple[str, ...]], ...]  # (tag, keys that tag needs)

    def variant_keys(self) -> set[str]:
        """Every key that belongs to some variant."""
        return {k for _, keys in self.needs for k in keys}

    def check(self, raw: dict[str, Any], docs: dict[str, str], key: str) -> None:
        """Refuse missing variant keys and keys of other variants."""
        tag = raw[self.key]
        needs = dict(self.needs)[tag]
        for name in needs:
            if raw.get(name) is None:
                raise Fault(
                    join_key(key, name),
                    f"missing required key for {self.key} '{tag}': {_lower_doc(docs[name])}",
                )
        for name in sorted(self.variant_keys() - set(needs)):
            if name in raw:
                raise Fault(
                    join_key(key, name),
                    f"not used by {self.key} '{tag}' (it takes {', '.join(needs)}); remove it",
                )

    def json_schema(self) -> list[dict[str, Any]]:
        """``allOf`` clauses: ``if shape == tag then require its keys, forbid the others``."""
        clauses = []
        for tag, needs in self.needs:
            others = sorted(self.variant_keys() - set(needs))
            then: dict[str, Any] = {"required": list(needs)}
            if others:
                then["not"] = {"anyOf": [{"required": [k]} for k in others]}
            clauses.append(
                {
                    "if": {"properties": {self.key: {"const": tag}}, "required": [self.key]},
                    "then": then,
                }
            )
        return clauses


@dataclass(frozen=True)
class Obj(Kind):
    """A mapping with a fixed set of keys; unknown keys are refused with a suggestion."""

    keys: tuple[Key, ...]
    what: str = "mapping"
    variants: Variants | None = None
    doc: str = field(default="", compare=False)

    def names(self) -> list[str]:
        """Key names in declaration order."""
        return [k.name for k in self.keys]

    def expected(self) -> str:
        return f"a mapping with keys {', '.join(self.names())}"

    def check(self, value: Any, key: str) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise Fault(key, f"expected {self.expected()}, got {describe_value(value)}")
        names = self.names()
        for name in value:
            if not isinstance(name, str) or name not in names:
                raise Fault(join_key(key, str(name)), unknown_key_message(str(name), names))
        for k in self.keys:
            if k.required and k.name not in value:
                raise Fault(join_key(key, k.name), f"missing required key: {_lower_doc(k.doc)}")
        out: dict[str, Any] = {}
        for k in self.keys:
            sub = join_key(key, k.name)
            raw = value.get(k.name)
            if raw is None and k.has_default:
                out[k.name] = k.kind.check(copy.deepcopy(k.default), sub)
            elif k.name in value:
                out[k.name] = k.kind.check(raw, sub)
            else:
                out[k.name] = None
        if self.variants is not None:
            self.variants.check(value, {k.name: k.doc for k in self.keys}, key)
        return out

    def json_schema(self) -> dict[str, Any]:
        properties = {}
        for k in self.keys:
            prop = {**k.kind.json_schema(), "description": k.doc}
            if k.has_default:
                prop["default"] = k.default
            properties[k.name] = prop
        schema: dict[str, Any] = {"type": "object"}
        if self.doc:
            schema["description"] = self.doc
        schema["properties"] = properties
        schema["additionalProperties"] = False
        required = [k.name for k in self.keys if k.required]
        if required:
            schema["required"] = required
        if self.variants is not None:
            schema["allOf"] = self.variants.json_schema()
        return schema


# --- the course format (SPEC §7, extended) ---------------------------------------------------

_POSITIVE_M = Number(unit="m", gt=0.0)
_FRACTION = Number(ge=0.0, le=1.0)

ARENA = Obj(
    (
        Key("min", POINT, "Lower-left corner [x, y] of the arena, m.", required=True),
        Key("max", POINT, "Upper-right corner [x, y] of the arena, m.", required=True),
    ),
    what="arena",
    doc="Rectangular bounds of the course; start, route, checkpoints and goal must lie inside.",
)

START = Obj(
    (
        Key("x", Number(unit="m"), "Start position x (east), m.", required=True),
        Key("y", Number(unit="m"), "Start position y (north), m.", required=True),
        Key(
            "heading_deg",
            Number(unit="deg"),
            "Start heading, degrees counter-clockwise from +x (east); 90 faces north.",
            default=0.0,
        ),
    ),
    what="start pose",
    doc="Start pose of the device centre.",
)

HALLWAY = Obj(
    (
        Key("centerline", Polyline(), "Centreline points [[x, y], ...], m.", required=True),
        Key("width", _POSITIVE_M, "Free width between the two edges, m (> 0).", required=True),
        Key(
            "edges",
            Enum(("tape", "wall")),
            "What the two edge lines are: floor tape (crossing = infraction) or solid walls.",
            default="tape",
        ),
    ),
    what="hallway",
    doc=(
        "A centreline plus a width, expanded to two edge lines with mitred corners (the free "
        "width is the declared width everywhere); the ends are square and open."
    ),
)

STATIC_OBSTACLE = Obj(
    (
        Key("shape", Enum(("box", "circle", "polygon")), "Obstacle shape.", required=True),
        Key("center", POINT, "Centre [x, y] of a box or circle, m."),
        Key("size", Pair(), "Box size [w, h] along x and y, m (> 0)."),
        Key("radius", _POSITIVE_M, "Circle radius, m (> 0)."),
        Key(
            "points",
            Polyline(min_points=3),
            "Polygon vertices [[x, y], ...] in world coordinates, m (closed implicitly).",
        ),
        Key(
            "edges",
            Enum(("wall", "tape")),
            "Solid outline (wall) or a taped outline on the floor (tape).",
            default="wall",
        ),
    ),
    what="static obstacle",
    variants=Variants(
        "shape",
        (("box", ("center", "size")), ("circle", ("center", "radius")), ("polygon", ("points",))),
    ),
    doc="A fixed obstacle: box (center, size), circle (center, radius) or polygon (points).",
)

PROJECTED_OBSTACLE = Obj(
    (
        Key(
            "shape",
            Choice(
                (
                    ("circle", _POSITIVE_M, "Circle radius, m (> 0)."),
                    ("box", Pair(), "Box size [w, h] along x and y, m (> 0)."),
                )
            ),
            "Shape: {circle: radius_m} or {box: [w, h]}.",
            required=True,
        ),
        Key(
            "path",
            Polyline(),
            "Path of the shape's centre [[x, y], ...], m; a loop is closed implicitly.",
            required=True,
        ),
        Key(
            "speed_mps",
            Number(unit="m/s", gt=0.0),
            "Speed along the path, m/s (> 0).",
            required=True,
        ),
        Key(
            "motion",
            Enum(("back_and_forth", "loop")),
            "back_and_forth: end to end and back; loop: round the closed path.",
            default="back_and_forth",
        ),
        Key(
            "phase",
            _FRACTION,
            "Start offset as a fraction of one period, 0 to 1 (0: at the first path point).",
            default=0.0,
        ),
    ),
    what="projected obstacle",
    doc="A shape projected on the floor moving along a path; no force, overlap is a hit.",
)

INDICATOR = Obj(
    (
        Key("center", POINT, "Centre [x, y] of the projected disc, m.", required=True),
        Key("diameter", _POSITIVE_M, "Disc diameter, m (> 0).", required=True),
        Key(
            "threshold_mps",
            Number(unit="m/s", gt=0.0),
            "The disc turns from green to red when the device speed exceeds this, m/s (> 0).",
            required=True,
        ),
    ),
    what="indicator",
    doc="A projected speed indicator disc (the braking test's light).",
)

GOAL = Obj(
    (
        Key("center", POINT, "Centre [x, y] of the goal zone, m.", required=True),
        Key("radius", _POSITIVE_M, "Radius of the goal zone, m (> 0).", required=True),
    ),
    what="goal",
    doc="The goal zone (a disc).",
)

PENALTIES = Obj(
    (
        Key("tape_crossing", _FRACTION, "Penalty per tape crossing (fraction).", default=0.05),
        Key("wall_contact", _FRACTION, "Penalty per wall contact (fraction).", default=0.10),
        Key(
            "projected_hit",
            _FRACTION,
            "Penalty per projected-obstacle hit (fraction).",
            default=0.20,
        ),
        Key(
            "missed_checkpoint",
            _FRACTION,
            "Penalty per missed checkpoint (fraction).",
            default=0.10,
        ),
        Key(
            "fall", _FRACTION, "Failure penalty of a run ending in a fall (fraction).", default=0.5
        ),
        Key(
            "timeout",
            _FRACTION,
            "Failure penalty of a run ending at the time limit (fraction).",
            default=0.3,
        ),
    ),
    what="penalties",
    doc=(
        "Multiplicative infraction penalties: the aggregate score is completion × "
        "Π (1 − p_k)^n_k over infraction kinds k with n_k occurrences, × (1 − p_fall) or "
        "(1 − p_timeout) when the run ends in a fall or at the time limit."
    ),
)

SCORING = Obj(
    (
        Key(
            "braking_lane_m",
            _POSITIVE_M,
            "Desired braking distance for the braking-effort weight φ_max = braking_lane_m / r, m.",
            default=4.8,
        ),
        Key(
            "stop_speed_mps",
            Number(unit="m/s", gt=0.0),
            "Speed below which the device counts as stopped, m/s.",
            default=0.05,
        ),
        Key("penalties", PENALTIES, "Multiplicative infraction penalties.", default={}),
    ),
    what="scoring options",
    doc="Scoring options of this course.",
)

COURSE = Obj(
    (
        Key(
            "name", Text(nonempty=True), "Course name (by convention the file stem).", required=True
        ),
        Key("description", Text(), "One-line description of the course.", default=""),
        Key("arena", ARENA, "Rectangular arena bounds.", required=True),
        Key("start", START, "Start pose of the device centre.", required=True),
        Key(
            "time_limit_s", Number(unit="s", gt=0.0), "Time limit of a run, s (> 0).", default=120.0
        ),
        Key(
            "walls",
            ListOf(Polyline(), "wall polylines"),
            "Solid wall polylines [[[x, y], ...], ...], m; contact is a collision.",
            default=[],
        ),
        Key(
            "tape",
            ListOf(Polyline(), "tape polylines"),
            "Floor-tape polylines [[[x, y], ...], ...], m; crossing is an infraction.",
            default=[],
        ),
        Key("hallways", ListOf(HALLWAY, "hallways"), "Hallways (centreline + width).", default=[]),
        Key(
            "static_obstacles",
            ListOf(STATIC_OBSTACLE, "static obstacles"),
            "Fixed obstacles: boxes, circles and polygons, solid or taped.",
            default=[],
        ),
        Key(
            "projected_obstacles",
            ListOf(PROJECTED_OBSTACLE, "projected obstacles"),
            "Shapes projected on the floor moving along paths.",
            default=[],
        ),
        Key(
            "indicators",
            ListOf(INDICATOR, "indicators"),
            "Projected speed-indicator discs.",
            default=[],
        ),
        Key(
            "checkpoints",
            ListOf(Polyline(min_points=2, max_points=2), "gates"),
            "Gates to pass in order, each a segment [[x0, y0], [x1, y1]], m.",
            default=[],
        ),
        Key(
            "route",
            Polyline(),
            "Guidance polyline [[x, y], ...] from the start to the goal, m.",
            required=True,
        ),
        Key("goal", GOAL, "Goal zone.", required=True),
        Key(
            "finish",
            Enum(("goal", "stop_after_indicator")),
            "How a run is completed: reaching the goal zone, or coming to rest after an "
            "indicator turned red (the braking test).",
            default="goal",
        ),
        Key(
            "route_heading",
            Enum(("follow", "hold")),
            "follow: the rider turns to face along the route; hold: the rider keeps the start "
            "heading and translates (sideways) along the route.",
            default="follow",
        ),
        Key("scoring", SCORING, "Scoring options.", default={}),
        Key(
            "footprint_m",
            _POSITIVE_M,
            "Radius of the device footprint circle, m (used to check the start pose).",
            default=0.23,
        ),
    ),
    what="course",
    doc="A PURE course: arena, start, route, goal, walls, tape, hallways and obstacles.",
)
