"""The keyboard proxy rider (SPEC.md §6.3): held keys become desired lean and twist.

Key mapping (names as :func:`pygame.key.name` spells them)::

    w / up      lean forward         s / down    lean back
    a / left    lean left            d / right   lean right
    q           twist left (+, counter-clockwise)
    e           twist right (-)

While a key is held its target ramps, at the rider's maximum lean (or twist) rate, toward a fixed
share of the rider's range (:data:`KEY_LEAN_FRACTION`, :data:`KEY_TWIST_FRACTION`); opposite keys
cancel; releasing every key of an axis ramps it back upright. The policy keeps its own set of held
keys, fed by :meth:`KeyboardPolicy.key_down`/:meth:`~KeyboardPolicy.key_up`, by pygame
``KEYDOWN``/``KEYUP`` events (:meth:`KeyboardPolicy.handle_event`; pygame's own key state does not
see injected events) or by a timed key script, so it runs headless::

    [{t: 0.5, down: w}, {t: 3.0, up: w}, {t: 3.5, down: s}, {t: 5.0, up: s}]

Times are simulated seconds; an event acts at the first rider tick at or after its time. A
script may also press practice mode's session key ``c`` (next hands-free scheme): the policy
queues it in :attr:`KeyboardPolicy.session_keys` for the practice session to apply.

Examples
--------
>>> kb = KeyboardPolicy([{"t": 0.5, "down": "w"}, {"t": 2.5, "up": "w"}])
>>> [(e.t, e.action, e.key) for e in kb.script]
[(0.5, 'down', 'w'), (2.5, 'up', 'w')]
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pure_courses.config.kinds import read_document, require_content
from pure_courses.config.reader import Document
from pure_courses.errors import PureCoursesError
from pure_courses.loop.perception import Perception, Policy

__all__ = [
    "KEY_AXES",
    "KEY_LEAN_FRACTION",
    "KEY_NAMES",
    "KEY_TWIST_FRACTION",
    "KeyEvent",
    "KeyboardPolicy",
    "load_key_script",
    "parse_key_script",
]

KEY_LEAN_FRACTION = 0.5  # a held lean key asks for this share of the range of motion
KEY_TWIST_FRACTION = 0.5  # a held twist key asks for this share of the twist range
RIDER_DT_S = 0.01  # [s] assumed period of the first decision (100 Hz)
TIME_TOLERANCE_S = 1e-9  # [s] simulated time is a float sum: compare with this slack

# key name -> (axis, sign); axis 0 sagittal lean, 1 frontal lean, 2 twist.
KEY_AXES: dict[str, tuple[int, int]] = {
    "w": (0, 1),
    "up": (0, 1),
    "s": (0, -1),
    "down": (0, -1),
    "a": (1, 1),
    "left": (1, 1),
    "d": (1, -1),
    "right": (1, -1),
    "q": (2, 1),
    "e": (2, -1),
}
KEY_NAMES: tuple[str, ...] = tuple(KEY_AXES)
SESSION_KEYS = ("c",)  # script keys the practice session acts on, not the rider


@dataclass(frozen=True)
class KeyEvent:
    """One entry of a key script: at ``t`` [s] the ``key`` goes ``down`` or ``up``."""

    t: float
    action: str  # "down" | "up"
    key: str


def _key_name(name: str) -> str:
    key = str(name).lower()
    if key not in KEY_AXES:
        raise PureCoursesError(f"unknown key {name!r}; valid: {', '.join(KEY_NAMES)}")
    return key


def _events(doc: Document) -> list[KeyEvent]:
    from pure_courses.config.base import validate
    from pure_courses.config.keys import KeyScriptFile

    script = validate(KeyScriptFile, doc).root
    events = [
        KeyEvent(e.t, "down" if e.down is not None else "up", e.down or e.up or "") for e in script
    ]
    return sorted(events, key=lambda e: e.t)  # stable: equal times keep their order


def parse_key_script(data: Any, source: str = "<key script>") -> list[KeyEvent]:
    """Validate a key script (a list of ``{t: seconds, down|up: key}``) into sorted events.

    Raises
    ------
    ConfigError
        One line ``SOURCE: [i].key: message`` for the first fault
        (:mod:`pure_courses.config.keys`).
    """
    return _events(Document(source, data, {}))


def load_key_script(path: str | Path) -> list[KeyEvent]:
    """Read a key script from a YAML or JSON file (``.json`` is parsed as strict JSON).

    Raises
    ------
    ConfigError
        One line naming the file, the entry and the fault (missing file, syntax, content).
    """
    doc = read_document(path, "a key script")
    require_content(doc, "expected a list of key events")
    return _events(doc)


class KeyboardPolicy(Policy):
    """Held keys → desired lean/twist, ramping at the rider's rates (see the module docstring).

    Parameters
    ----------
    key_script : list, str or Path, optional
        Timed key events: a list of ``{t, down|up: key}`` mappings (or :class:`KeyEvent`), or
        a YAML/JSON file holding one.
    lean_fraction, twist_fraction : float
        Share of the range a held key asks for.

    Attributes
    ----------
    held : set of str
        Key names held now.
    target : tuple of float
        The current (ramped) desired ``(lean_f, lean_l, twist)`` [rad].
    """

    name = "keyboard"

    def __init__(
        self,
        key_script: Sequence[Mapping[str, Any] | KeyEvent] | str | Path | None = None,
        lean_fraction: float = KEY_LEAN_FRACTION,
        twist_fraction: float = KEY_TWIST_FRACTION,
    ):
        if key_script is None:
            self.script: list[KeyEvent] = []
        elif isinstance(key_script, str | Path):
            self.script = load_key_script(key_script)
        elif all(isinstance(e, KeyEvent) for e in key_script):
            self.script = sorted(key_script, key=lambda e: e.t)
        else:
            self.script = parse_key_script(list(key_script))
        self.lean_fraction = float(lean_fraction)
        self.twist_fraction = float(twist_fraction)
        self.held: set[str] = set()
        self.session_keys: list[str] = []  # scripted session keys pressed, not yet applied
        self.target = (0.0, 0.0, 0.0)
        self._next = 0
        self._t_last: float | None = None
        self._levels = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)  # (+, -) per axis [rad]
        self._rates = (math.inf, math.inf, math.inf)  # [rad/s] per axis

    # ------------------------------------------------------------------ keys
    def key_down(self, name: str) -> None:
        """Press key ``name`` (one of :data:`KEY_NAMES`)."""
        self.held.add(_key_name(name))

    def key_up(self, name: str) -> None:
        """Release key ``name``."""
        self.held.discard(_key_name(name))

    def release_all(self) -> None:
        """Release every key (e.g. when the window loses focus)."""
        self.held.clear()

    def handle_event(self, event: Any) -> bool:
        """Feed a pygame ``KEYDOWN``/``KEYUP`` event; returns whether it was a rider key."""
        import pygame  # lazily: the core never needs pygame

        if event.type not in (pygame.KEYDOWN, pygame.KEYUP):
            return False
        name = pygame.key.name(event.key).lower()
        if name not in KEY_AXES:
            return False
        if event.type == pygame.KEYDOWN:
            self.held.add(name)
        else:
            self.held.discard(name)
        return True

    # ------------------------------------------------------------------ policy
    def reset(self, perception: Perception, profile, rng) -> None:
        """Upright, no key held, the key script rewound."""
        lo_f, hi_f = profile.sagittal_range_rad
        lo_l, hi_l = profile.frontal_range_rad
        twist = profile.torso.twist_rad
        lf, tf = self.lean_fraction, self.twist_fraction
        self._levels = (lf * hi_f, lf * lo_f, lf * hi_l, lf * lo_l, tf * twist, -tf * twist)
        rate = profile.torso.max_lean_rate_rad_s
        self._rates = (rate, rate, profile.torso.twist_rate_rad_s)
        self.held.clear()
        self.session_keys.clear()
        self.target = (0.0, 0.0, 0.0)
        self._next = 0
        self._t_last = None

    def _run_script(self, t: float) -> None:
        script = self.script
        while self._next < len(script) and script[self._next].t <= t + TIME_TOLERANCE_S:
            event = script[self._next]
            if event.key in SESSION_KEYS:
                if event.action == "down":
                    self.session_keys.append(event.key)
            elif event.action == "down":
                self.held.add(event.key)
            else:
                self.held.discard(event.key)
            self._next += 1

    def goals(self) -> tuple[float, float, float]:
        """Where the held keys ask each axis to go [rad] (before ramping)."""
        out = [0.0, 0.0, 0.0]
        pressed = [[False, False], [False, False], [False, False]]
        for key in self.held:
            axis, sign = KEY_AXES[key]
            pressed[axis][0 if sign > 0 else 1] = True
        for axis, (plus, minus) in enumerate(pressed):
            if plus != minus:  # both or neither: upright
                out[axis] = self._levels[2 * axis] if plus else self._levels[2 * axis + 1]
        return (out[0], out[1], out[2])

    def decide(self, p: Perception) -> tuple[float, float, float]:
        self._run_script(p.t)
        dt = RIDER_DT_S if self._t_last is None else max(0.0, p.t - self._t_last)
        self._t_last = p.t
        goals = self.goals()
        new = []
        for value, goal, rate in zip(self.target, goals, self._rates, strict=True):
            step = rate * dt
            new.append(value + max(-step, min(step, goal - value)))
        self.target = (new[0], new[1], new[2])
        return self.target

    def pressed_names(self) -> Iterable[str]:
        """The held keys, sorted (for a HUD)."""
        return sorted(self.held)
