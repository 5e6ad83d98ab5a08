"""How events and the score card read in a recording: log lines, levels, map markers, markdown.

Infractions (SPEC.md §10: tape crossings, wall contacts, projected-obstacle hits, missed
checkpoints, falls, timeouts) log at ``WARN`` (a fall at ``ERROR``), the other events at ``INFO``
and the ends of contacts (``*_exit``, ``wall_release``) at ``DEBUG``; every event but those ends is
marked on the map, infractions in red.

>>> from pure_courses.world import Event
>>> event_text(Event(3.5, "wall_contact", 0.23, 5.9, 0, 0.41, "walls[0]"))
'wall_contact at (0.23, 5.90) m, impact 0.41 m/s — walls[0]'
>>> level("tape_enter"), level("fall"), level("checkpoint"), level("tape_exit")
('WARN', 'ERROR', 'INFO', 'DEBUG')
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from pure_courses.telemetry import entities as E
from pure_courses.telemetry.entities import BLUE, GREEN, GREY, ORANGE, PURPLE, RED, RGB

__all__ = [
    "QUIET_KINDS",
    "CardEvent",
    "card_markdown",
    "event_text",
    "is_infraction",
    "late_infractions",
    "level",
    "mark_color",
]

QUIET_KINDS = frozenset({"tape_exit", "wall_release", "projected_exit"})  # logged, not marked
_MARK_COLORS: dict[str, RGB] = {"checkpoint": BLUE, "indicator_red": ORANGE, "goal_enter": GREEN}
_END_KINDS = frozenset({"goal", "stopped", "request"})


def is_infraction(kind: str) -> bool:
    """Whether an event of ``kind`` is an infraction."""
    return kind in E.INFRACTION_KINDS or kind == "missed_checkpoint"


def level(kind: str) -> str:
    """Text-log level of an event."""
    if kind == "fall":
        return "ERROR"
    if is_infraction(kind):
        return "WARN"
    return "DEBUG" if kind in QUIET_KINDS else "INFO"


def event_text(e: Any) -> str:
    """One log line: kind, place [m] and what the event carries (impact speed, speed, label)."""
    text = f"{e.kind} at ({e.x:.2f}, {e.y:.2f}) m"
    if e.kind == "wall_contact":
        text += f", impact {e.value:.2f} m/s"
    elif e.kind == "indicator_red":
        text += f", speed {e.value:.2f} m/s"
    if getattr(e, "detail", ""):
        text += f" — {e.detail}"
    return text


def mark_color(kind: str) -> RGB:
    """Colour of an event's marker on the map."""
    if is_infraction(kind):
        return RED
    return _MARK_COLORS.get(kind, PURPLE if kind in _END_KINDS else GREY)


@dataclass(frozen=True)
class CardEvent:
    """An infraction from the score card, shaped like a :class:`~pure_courses.world.Event`."""

    t: float
    kind: str
    x: float
    y: float
    detail: str = ""
    value: float = 0.0


def late_infractions(card: dict[str, Any]) -> list[CardEvent]:
    """The card's infractions that no frame reported (missed checkpoints, judged at the end)."""
    return [
        CardEvent(
            float(i.get("t", 0.0)),
            str(i["kind"]),
            float(i.get("x", 0.0)),
            float(i.get("y", 0.0)),
            str(i.get("detail", "")),
        )
        for i in card.get("infractions") or []
        if isinstance(i, dict) and i.get("kind") == "missed_checkpoint"
    ]


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    return "—" if value is None else str(value)


def card_markdown(card: dict[str, Any]) -> str:
    """A score card dictionary (``ScoreCard.to_dict()``) as a markdown document.

    >>> print(card_markdown({"score": 90.25, "completed": True, "reason": "goal", "time_s": 12.0,
    ...                      "terms": {"tape_crossing": 0.95}}).splitlines()[:3])
    ['# Score 90.25', '', 'completed: **True** (goal), time 12 s']
    """
    lines = [
        f"# Score {_fmt(card.get('score'))}",
        "",
        f"completed: **{card.get('completed')}** ({card.get('reason', '')}), "
        f"time {_fmt(card.get('time_s'))} s",
        "",
    ]
    for title, table in (
        ("term | factor", card.get("terms")),
        ("metric | value", card.get("metrics")),
    ):
        if table:
            lines += [
                f"| {title} |",
                "|---|---|",
                *(f"| {k} | {_fmt(v)} |" for k, v in table.items()),
            ]
            lines.append("")
    infractions = card.get("infractions") or []
    lines += [f"## Infractions ({len(infractions)})", ""]
    if infractions:
        lines += ["| t [s] | kind | x [m] | y [m] | detail |", "|---|---|---|---|---|"]
        lines += [
            f"| {_fmt(i.get('t'))} | {i.get('kind')} | {_fmt(i.get('x'))} | {_fmt(i.get('y'))} "
            f"| {i.get('detail', '')} |"
            for i in infractions
        ]
    return "\n".join(lines) + "\n"
