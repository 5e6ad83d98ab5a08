"""Recording properties: what makes an ``.rrd`` file explain itself (SPEC.md §11).

Every recording carries, as Rerun recording properties (static entities under ``/__properties``):

======================  ==========================================================================
``course``              ``name``, ``description``, ``source`` (file path) and ``yaml`` (the file)
``rider``               ``name``, ``group``, ``experience``, ``mass_kg``, ``height_m``, ``yaml``
``control``             ``scheme``, ``sensitivities`` (JSON) and each of ``nu``, ``nu_p``,
                        ``nu_i``, ``nu_z``; ``control_hz``, ``rider_hz`` [Hz]
``run``                 ``seed``, ``policy``, ``package_version``, ``rerun_version``
``score_card``          at the end of a scored run: ``json`` (the whole card), ``completed``,
                        ``reason``, ``score``, ``time_s`` [s]
======================  ==========================================================================

The dictionaries are built here without Rerun; :func:`read_properties` reads them back from a file.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import yaml

import pure_courses

__all__ = [
    "PROPERTY_ENTITY_PREFIX",
    "PropertyValue",
    "read_properties",
    "recording_properties",
    "score_card_properties",
]

PROPERTY_ENTITY_PREFIX = "/__properties/"  # where Rerun stores recording properties
PropertyValue = str | float | int | bool


def _yaml_text(obj: Any) -> str:
    source = getattr(obj, "source_text", "")
    return source if source else yaml.safe_dump(obj.to_dict(), sort_keys=False, allow_unicode=True)


def _rerun_version() -> str:
    """The installed rerun-sdk's version (``rerun.__version__``)."""
    import rerun

    return rerun.__version__


def recording_properties(sim: Any) -> dict[str, dict[str, PropertyValue]]:
    """The ``course``, ``rider``, ``control`` and ``run`` properties of a simulation.

    Parameters
    ----------
    sim : Simulation
        The run about to be recorded (its course, profile, loop, policy, seed and config).

    Returns
    -------
    dict
        ``{property name: {field: value}}``, values JSON scalars.
    """
    course, profile, cfg = sim.course, sim.profile, sim.config
    sens = {k: float(v) for k, v in sim.loop.sensitivities().items()}
    control: dict[str, PropertyValue] = {
        "scheme": sim.loop.scheme_name,
        "sensitivities": json.dumps(sens, sort_keys=True),
        "control_hz": float(cfg.control_hz),
        "rider_hz": float(cfg.rider_hz),
    }
    control.update(sens)
    return {
        "course": {
            "name": course.name,
            "description": course.description,
            "source": str(course.source_path or ""),
            "yaml": _yaml_text(course),
        },
        "rider": {
            "name": profile.name,
            "group": profile.group,
            "experience": profile.experience,
            "mass_kg": float(profile.mass_kg),
            "height_m": float(profile.height_m),
            "yaml": _yaml_text(profile),
        },
        "control": control,
        "run": {
            "seed": int(sim.seed),
            "policy": type(sim.policy).__name__,
            "package_version": pure_courses.__version__,
            "rerun_version": _rerun_version(),
        },
    }


def _json_safe(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {str(k): _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    return value


def score_card_properties(card: dict[str, Any]) -> dict[str, PropertyValue]:
    """The ``score_card`` property of a score card dictionary (``ScoreCard.to_dict()``).

    >>> p = score_card_properties({"completed": True, "reason": "goal", "score": 95.0,
    ...                            "time_s": 12.5, "metrics": {"max_speed_mps": 1.2}})
    >>> p["score"], json.loads(p["json"])["metrics"]["max_speed_mps"]
    (95.0, 1.2)
    """
    out: dict[str, PropertyValue] = {
        "json": json.dumps(_json_safe(card), sort_keys=True, default=str)
    }
    for key, kind in (("completed", bool), ("reason", str), ("score", float), ("time_s", float)):
        value = card.get(key)
        if value is not None:
            out[key] = kind(value)
    return out


def _scalar(value: Any) -> Any:
    return value[0] if isinstance(value, list) and len(value) == 1 else value


def read_properties(path: str | Path) -> dict[str, dict[str, Any]]:
    """Read the recording properties back from an ``.rrd`` file.

    Returns ``{property name: {field: value}}`` (Rerun's own, such as the recording name, under
    ``""``).
    """
    from rerun.chunk import RrdReader

    out: dict[str, dict[str, Any]] = {}
    for chunk in RrdReader(str(path)).stream():
        entity = chunk.entity_path
        if not (entity + "/").startswith(PROPERTY_ENTITY_PREFIX):
            continue
        name = entity[len(PROPERTY_ENTITY_PREFIX) :]
        fields = out.setdefault(name, {})
        for column, values in chunk.to_record_batch().to_pydict().items():
            if column.startswith("rerun.") or not values:
                continue
            fields[column] = _scalar(values[-1])
    return out
