"""Generated courses: families of course layouts drawn from a seed.

Each family builds a course mapping (the YAML form of SPEC §7) in a local frame — the route runs
from the origin along +y — then turns the whole layout by ``rotation_deg`` and shifts it into an
arena with outer walls. Every parameter has a documented range; a parameter left out is drawn
uniformly from its range with the seed's generator, so ``(family, seed, params)`` always gives the
same course. The layouts are passable by construction: clear widths keep the footprint off the
edges, furniture keeps its distance from the route, and a projected obstacle whose track crosses
the route leaves the stretch of route it can sweep free for long enough to cross it from rest.

Families and their parameters (ranges inclusive; lengths m, angles deg, speeds m/s):

============== ==================================================================================
hallway        straight hallway: ``width_m`` 0.6-2.0, ``length_m`` 3-8, ``edges`` wall|tape
s-bend         S-bend hallway: ``width_m`` 0.6-2.0, ``offset_m`` 0.5-2.0, ``bend_deg`` 20-60,
               ``edges`` wall|tape
turn           one left or right turn: ``angle_deg`` 30-120, ``width_m`` 0.6-1.5,
               ``direction`` left|right, ``edges`` wall|tape
doorway        walls with doorways: ``doors`` 1-3, ``door_m`` 0.8-1.0 (clear width),
               ``room_width_m`` 2.5-4.0, ``spacing_m`` 2.0-3.0
room           a walled room with furniture (boxes, round tables, a taped rug):
               ``furniture`` 2-5, ``room_width_m`` 4-7, ``room_length_m`` 5-8
crossing       projected obstacles on straight back-and-forth tracks at ``angle_deg`` 0-90 to
               the route: ``obstacles`` 1-3, ``speed_mps`` 0.3-1.7, ``size_m`` 0.15-0.4
               (circle radius or half a box side), ``shape`` circle|box, ``width_m`` 1.2-2.0
crossing-loop  projected obstacles going round a four-sided loop whose sides cross the route at
               ``angle_deg`` 30-90: ``obstacles`` 1-2, ``speed_mps`` 0.3-1.7, ``size_m``
               0.15-0.4, ``width_m`` 1.2-2.0
braking        the braking test: a taped lane with a speed light: ``lane_width_m`` 1.8-3.0,
               ``lane_length_m`` 4.5-6.0, ``threshold_mps`` 1.0-1.4
composite      a corridor chaining ``pieces`` 3-5 of straight, turn (30-90°), doorway and
               crossing: ``width_m`` 1.0-1.6, ``edges`` wall|tape
============== ==================================================================================

Every family also takes ``rotation_deg`` 0-360 (the heading of the whole layout).

A crossing track meets the route at ``angle_deg``; the route within ``reach`` (footprint +
obstacle + margin) of it is ``2 reach / sin(angle)`` long, so below :data:`CROSSING_MIN_DEG` that
stretch would outgrow the course: such a track runs *beside* the route instead, at that angle, its
nearest point a little more than ``reach`` from it (the rider must not flinch at it). The track
reaches far enough past the route on one side that the obstacle leaves the stretch free for
:func:`_free_window_s` — the time to cross it from rest at a slow rider's pace, with margins.

Examples
--------
>>> sorted(families())[:3]
['braking', 'composite', 'crossing']
>>> course = generated_course("turn", seed=3, angle_deg=90, direction="left")
>>> course.name, len(course.hallways)
('turn-s3', 1)
"""

from __future__ import annotations

import random
from typing import Any

import yaml

from pure_courses.course.crossings import _crossing, _crossing_loop
from pure_courses.course.families import (
    _braking,
    _composite,
    _doorway,
    _hallway,
    _room,
    _s_bend,
    _turn,
)
from pure_courses.course.layout import (
    _EDGES,
    _ROTATION,
    CROSSING_MIN_DEG,
    GenerateError,
    Param,
    _Family,
)

__all__ = [
    "CROSSING_MIN_DEG",
    "GenerateError",
    "Param",
    "course_yaml",
    "families",
    "family_params",
    "generate_course",
    "generated_course",
    "parse_generate_spec",
    "parse_param",
    "write_generated",
]

# --- the registry -------------------------------------------------------------------------------

_OBSTACLES = {
    "angle_deg": Param("angle of each track to the route", 0.0, 90.0, unit="deg"),
    "speed_mps": Param("obstacle speed (else drawn per obstacle, 0.5-1.7)", 0.3, 1.7, unit="m/s"),
    "size_m": Param("circle radius or half a box side", 0.15, 0.4, unit="m"),
}

_FAMILIES: dict[str, _Family] = {
    "hallway": _Family(
        "straight hallway, walls or tape, 0.6-2.0 m wide",
        {
            "width_m": Param("hallway width", 0.6, 2.0, unit="m"),
            "length_m": Param("route length", 3.0, 8.0, unit="m"),
            "edges": _EDGES,
        },
        _hallway,
    ),
    "s-bend": _Family(
        "S-bend hallway: two opposite bends, 0.6-2.0 m wide",
        {
            "width_m": Param("hallway width", 0.6, 2.0, unit="m"),
            "offset_m": Param("sideways offset of the exit leg", 0.5, 2.0, unit="m"),
            "bend_deg": Param("angle of the middle leg", 20.0, 60.0, unit="deg"),
            "edges": _EDGES,
        },
        _s_bend,
    ),
    "turn": _Family(
        "one left or right turn of 30-120 deg, 0.6-1.5 m wide",
        {
            "angle_deg": Param("turn angle", 30.0, 120.0, unit="deg"),
            "width_m": Param("hallway width", 0.6, 1.5, unit="m"),
            "direction": Param("turn direction", choices=("left", "right")),
            "edges": _EDGES,
        },
        _turn,
    ),
    "doorway": _Family(
        "one to three walls with 0.8 m doorways, offset",
        {
            "doors": Param("doorways in sequence", 1, 3, integer=True),
            "door_m": Param("clear width of a doorway", 0.8, 1.0, unit="m"),
            "room_width_m": Param("width of the room the walls cross", 2.5, 4.0, unit="m"),
            "spacing_m": Param("distance between doorways", 2.0, 3.0, unit="m"),
        },
        _doorway,
    ),
    "room": _Family(
        "walled room with furniture (boxes, tables, a taped rug)",
        {
            "furniture": Param("pieces of furniture", 2, 5, integer=True),
            "room_width_m": Param("room width", 4.0, 7.0, unit="m"),
            "room_length_m": Param("room length", 5.0, 8.0, unit="m"),
        },
        _room,
    ),
    "crossing": _Family(
        "1-3 projected obstacles on tracks at 0-90 deg to the route",
        {
            "obstacles": Param("projected obstacles", 1, 3, integer=True),
            **_OBSTACLES,
            "shape": Param("obstacle shape", choices=("circle", "box")),
            "width_m": Param("taped hallway width", 1.2, 2.0, unit="m"),
        },
        lambda rng, p: _crossing(rng, p, p["_given"]),
    ),
    "crossing-loop": _Family(
        "1-2 projected obstacles looping across the route at 30-90 deg",
        {
            "obstacles": Param("projected obstacles", 1, 2, integer=True),
            **_OBSTACLES,
            "angle_deg": Param("angle of the crossing sides to the route", 30.0, 90.0, unit="deg"),
            "width_m": Param("taped hallway width", 1.2, 2.0, unit="m"),
        },
        lambda rng, p: _crossing_loop(rng, p, p["_given"]),
    ),
    "braking": _Family(
        "braking test: taped lane with a speed light",
        {
            "lane_width_m": Param("lane width", 1.8, 3.0, unit="m"),
            "lane_length_m": Param("lane length", 4.5, 6.0, unit="m"),
            "threshold_mps": Param("speed at which the light turns red", 1.0, 1.4, unit="m/s"),
        },
        _braking,
    ),
    "composite": _Family(
        "corridor of 3-5 straights, turns, doorways, crossings",
        {
            "pieces": Param("pieces chained", 3, 5, integer=True),
            "width_m": Param("corridor width", 1.0, 1.6, unit="m"),
            "edges": _EDGES,
        },
        _composite,
    ),
}

# Parameters drawn per obstacle: without a value they are left to the family.
_PER_OBSTACLE = ("angle_deg", "speed_mps", "size_m", "shape")


def families() -> dict[str, str]:
    """Family name -> one-line description."""
    return {name: f.description for name, f in _FAMILIES.items()}


def family_params(family: str) -> dict[str, Param]:
    """The parameters of ``family`` (``rotation_deg`` included), with their ranges."""
    return {**_family(family).params, "rotation_deg": _ROTATION}


def _family(name: str) -> _Family:
    if name not in _FAMILIES:
        raise GenerateError(f"unknown course family {name!r}; families: {', '.join(_FAMILIES)}")
    return _FAMILIES[name]


def _name(family: str, seed: int) -> str:
    return f"{family}-s{seed}"


def generate_course(family: str, seed: int, **params: Any) -> dict[str, Any]:
    """The course of ``family`` for ``seed`` as the YAML mapping (SPEC §7).

    Parameters
    ----------
    family : str
        One of :func:`families`.
    seed : int
        Seeds the generator: the same family, seed and parameters give the same course.
    **params
        Fixed values for the family's parameters (:func:`family_params`); the others are drawn.

    Raises
    ------
    GenerateError
        An unknown family or parameter, or a value outside its range (one line).
    """
    fam = _family(family)
    specs = family_params(family)
    for key in params:
        if key not in specs:
            raise GenerateError(
                f"{family}: unknown parameter {key!r}; {family} takes {', '.join(specs)}"
            )
    try:
        given = {k: specs[k].check(k, v) for k, v in params.items()}
    except GenerateError as err:
        raise GenerateError(f"{family}: {err}") from None
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise GenerateError(f"--seed: expected a whole number >= 0, got {seed!r}")
    rng = random.Random(f"{family}#{seed}")
    values: dict[str, Any] = {}
    for key, spec in specs.items():  # drawn in a fixed order, whether or not given
        drawn = spec.draw(rng)
        values[key] = given.get(key, drawn)
    values["_given"] = {k: v for k, v in given.items() if k in _PER_OBSTACLE}
    layout = fam.build(rng, values)
    return layout.mapping(_name(family, seed), values["rotation_deg"])


def course_yaml(mapping: dict[str, Any], command: str = "") -> str:
    """The YAML text of a generated course, with a header saying how to make it again."""
    head = "# Generated by pure-courses (issue #18)"
    if command:
        head += f": {command}"
    body = yaml.safe_dump(
        mapping, sort_keys=False, default_flow_style=None, width=100, allow_unicode=True
    )
    return f"{head}\n{body}"


def generated_course(family: str, seed: int, **params: Any):
    """The generated course, validated and built by the course loader (:func:`parse_course`)."""
    from pure_courses.course import parse_course  # the loader's public entry point

    mapping = generate_course(family, seed, **params)
    text = course_yaml(mapping, _command(family, seed, params))
    return parse_course(mapping, f"<generated {mapping['name']}>", text)


def _command(family: str, seed: int, params: dict[str, Any]) -> str:
    extra = "".join(f" --param {k}={v}" for k, v in params.items())
    return f"pure-courses generate {family} --seed {seed}{extra}"


def parse_param(text: str, family: str) -> tuple[str, Any]:
    """``key=value`` from ``--param`` -> (key, value), typed and checked against ``family``'s
    parameter; a :class:`GenerateError` ``--param ...`` line otherwise."""
    key, sep, value = text.partition("=")
    key, value = key.strip(), value.strip()
    if not sep or not key:
        raise GenerateError(f"--param: expected key=value, got {text!r}")
    specs = family_params(family)
    if key not in specs:
        raise GenerateError(
            f"--param: {family} has no parameter {key!r}; it takes {', '.join(specs)}"
        )
    spec = specs[key]
    typed: Any = value
    if not spec.choices:
        try:
            typed = float(value)
        except ValueError:
            raise GenerateError(
                f"--param {key}: expected a number in {spec.describe()}, got {value!r}"
            ) from None
    try:
        return key, spec.check(key, typed)
    except GenerateError as err:
        raise GenerateError(f"--param {err}") from None


def parse_generate_spec(text: str, option: str = "--generate") -> tuple[str, int, int]:
    """``FAMILY:COUNT[:SEED]`` -> (family, count, first seed; default 0), checked."""
    parts = text.split(":")
    if len(parts) not in (2, 3):
        raise GenerateError(f"{option}: expected FAMILY:COUNT[:SEED], got {text!r}")
    family = parts[0]
    try:
        _family(family)
    except GenerateError as err:
        raise GenerateError(f"{option}: {err}") from None
    try:
        count = int(parts[1])
        seed = int(parts[2]) if len(parts) == 3 else 0
    except ValueError:
        raise GenerateError(
            f"{option}: COUNT and SEED are whole numbers in FAMILY:COUNT[:SEED], got {text!r}"
        ) from None
    if count < 1:
        raise GenerateError(f"{option}: COUNT must be a whole number >= 1, got {count}")
    if seed < 0:
        raise GenerateError(f"{option}: SEED must be a whole number >= 0, got {seed}")
    return family, count, seed


def write_generated(family: str, count: int, seed: int, directory) -> list:
    """Write ``count`` courses of ``family`` from ``seed`` on into ``directory`` (created);
    returns their paths."""
    from pathlib import Path

    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for s in range(seed, seed + count):
        mapping = generate_course(family, s)
        path = out / f"{mapping['name']}.yaml"
        path.write_text(course_yaml(mapping, _command(family, s, {})), encoding="utf-8")
        paths.append(path)
    return paths
