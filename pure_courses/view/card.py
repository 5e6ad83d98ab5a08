"""The score card as the end screen shows it: a title and a few lines of text.

The card itself is :class:`pure_courses.scoring.ScoreCard` (SPEC.md §10); this module only words
it for the practice window and the PNG snapshots. The terminal rendering is
:func:`pure_courses.report.print_card`.
"""

from __future__ import annotations

import math
from typing import Any

__all__ = ["END_TITLES", "card_lines", "card_title"]

END_TITLES = {
    "goal": "Goal reached",
    "stopped": "Stopped after the light",
    "fall": "Fall",
    "timeout": "Time limit",
    "request": "Run stopped",
    "quit": "Ride ended (quit)",
    "max-time": "Time's up (--max-seconds)",
}
"""End-screen title per end reason of a run."""

_TERM_LABELS = {
    "route_completion": "route",
    "tape_crossing": "tape",
    "wall_contact": "wall",
    "projected_hit": "projected",
    "missed_checkpoint": "gates",
    "failure_factor": "failure",
}
_MAX_LISTED = 4  # infractions listed one per line; the rest are counted


def card_title(card: Any) -> str:
    """``Goal reached · score 90.3 / 100`` (the end reason and the aggregate score)."""
    return f"{END_TITLES.get(card.reason, card.reason)} · score {card.score:.1f} / 100"


def _num(value: float | None, fmt: str) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "—"
    return format(value, fmt)


def card_lines(card: Any, listed: int = _MAX_LISTED) -> list[str]:
    """The score card in short lines: time, score with its terms, the main metrics, braking (on
    courses with an indicator), infractions (the first ``listed``, numbered) and the run's scheme
    and sensitivities."""
    m = card.metrics
    status = getattr(card, "status", "") or ("completed" if card.completed else card.reason)
    verdict = f"status {status}" + ("" if card.reason == status else f" ({card.reason})")
    if status == "completed":
        verdict = "completed"
    terms = [f"{_TERM_LABELS.get(k, k)} {v:.2f}" for k, v in card.terms.items()]
    lines = [
        f"{verdict} in {card.time_s:.2f} s",
        f"score {card.score:.1f} = 100 × {terms[0]}",
        "      × " + " × ".join(terms[1:]),
        f"distance {_num(m.get('path_length_m'), '.2f')} m   "
        f"mean speed {_num(m.get('mean_speed_mps'), '.2f')} m/s   "
        f"max {_num(m.get('max_speed_mps'), '.2f')} m/s",
        f"max tilt {_num(m.get('max_tilt_deg'), '.1f')}°   "
        f"torso ROM {_num(m.get('torso_rom_deg'), '.1f')}° sag / "
        f"{_num(m.get('torso_rom_frontal_deg'), '.1f')}° front",
        f"max interaction {_num(m.get('max_phri_nm'), '.0f')} N m   "
        f"min clearance {_num(m.get('min_clearance_m'), '.2f')} m   "
        f"route RMS {_num(m.get('route_rms_lateral_m'), '.2f')} m",
    ]
    if m.get("braking_distance_m") is not None:
        lines.append(
            f"braking {m['braking_distance_m']:.2f} m in {_num(m.get('braking_time_s'), '.2f')} s"
            f"   effort J {_num(m.get('braking_effort'), '.3f')}"
            f" ({_num(m.get('braking_effort_per_s'), '.3f')} /s)"
        )
    if card.infractions:
        counts = {k: v for k, v in card.counts().items() if v}
        lines.append("infractions: " + ", ".join(f"{v} {k}" for k, v in counts.items()))
        for k, inf in enumerate(card.infractions[:listed], start=1):
            what = f"{inf.kind} {inf.detail}" if inf.kind == "missed_checkpoint" else inf.kind
            impact = f"  {inf.value:.2f} m/s" if inf.kind == "wall_contact" else ""
            lines.append(
                f"{k:>3}. {inf.t:6.2f} s  {what:<18} at ({inf.x:.2f}, {inf.y:.2f}) m{impact}"
            )
        if len(card.infractions) > listed:
            lines.append(f"   … and {len(card.infractions) - listed} more")
    else:
        lines.append("no infractions")
    run = card.run
    sens = "  ".join(f"{k} {v:.2f}" for k, v in (run.get("sensitivities") or {}).items())
    scheme = str(run.get("scheme", "")).upper()
    switches = run.get("scheme_changes") or []
    if switches:  # live switches in practice: which scheme rode when (the last three)
        shown = switches[-3:]
        start = "…" if len(switches) > 3 else str(shown[0].get("from", "")).upper()
        scheme = " → ".join([start, *(f"{c['scheme'].upper()} at {c['t']:.2f} s" for c in shown)])
    lines.append(f"{scheme}  {sens}   seed {run.get('seed', '?')}")
    return lines
