"""The HUD beside the map: speed and lean gauges, tilt, interaction moment, infractions, the
scheme and its sensitivities, the key help and the end card (:class:`HudPanel`), and what it shows
beyond a frame (:class:`HudState`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import pygame

from pure_courses.view.palette import (
    ACCENT,
    BAR_BG,
    BAR_FILL,
    BAR_TARGET,
    DEVICE,
    DIM,
    GATE,
    GOAL,
    INDICATOR_GREEN,
    INDICATOR_RED,
    PANEL,
    PROJECTED,
    TAPE,
    TEXT,
    WALL,
    WARN,
)

if TYPE_CHECKING:
    from pure_courses.loop.sim import Frame

__all__ = ["HELP_LINES", "HudPanel", "HudState"]

HELP_LINES = (
    ("W / ↑", "lean forward"),
    ("S / ↓", "lean back (brake)"),
    ("A / ←", "lean left"),
    ("D / →", "lean right"),
    ("Q / E", "twist left / right (spin)"),
    ("C / ⇧C", "next / previous scheme (live)"),
    ("Tab", "choose a sensitivity"),
    ("+ / −", "raise / lower it"),
    ("P", "pause"),
    ("R", "restart"),
    ("H", "show / hide this help"),
    ("Esc", "end the attempt (again, or Q: quit)"),
)


@dataclass
class HudState:
    """What the HUD shows beyond the frame: the scheme and the practice session's state.

    ``sensitivities`` are the scheme's current values (plus ``nu_z``); ``selected`` the one
    +/- changes; ``held`` the rider keys held; ``interactive`` shows the key hints (practice
    mode); ``card_lines`` the score card of the end screen (``None`` while riding).
    """

    scheme: str = ""
    sensitivities: dict[str, float] = field(default_factory=dict)
    selected: str | None = None
    rider: str = ""
    paused: bool = False
    show_help: bool = False
    message: str = ""
    lagging: bool = False
    held: tuple[str, ...] = ()
    interactive: bool = False
    card_title: str = ""
    card_lines: tuple[str, ...] | None = None
    countdown: str = ""  # the 3-2-1 (then "GO ...") before the clock starts

    @classmethod
    def from_sim(cls, sim: Any, **kw: Any) -> HudState:
        """The HUD state of a :class:`~pure_courses.loop.sim.Simulation` (scheme, sensitivities)."""
        return cls(
            scheme=sim.loop.scheme_name,
            sensitivities=dict(sim.loop.sensitivities()),
            rider=sim.profile.name,
            **kw,
        )


class HudPanel:
    """The HUD widgets of :class:`~pure_courses.view.render.Renderer` (a mixin: they draw with
    its fonts, into its map and panel rectangles, from its run state)."""

    def _panel(
        self, surface: pygame.Surface, width: int, height: int, avoid: tuple[int, int] | None = None
    ) -> pygame.Rect:
        """A shaded box in the map, centred, or (``avoid``) in the half away from that pixel."""
        box = pygame.Rect(0, 0, min(width, self.map_rect.width - 20), height)
        box.center = self.map_rect.center
        if avoid is not None and box.collidepoint(avoid):
            room = self.map_rect.height - box.height - 20
            box.top = self.map_rect.top + 10 if avoid[1] > self.map_rect.centery else room + 10
        shade = pygame.Surface(box.size, pygame.SRCALPHA)
        shade.fill((*PANEL, 232))
        surface.blit(shade, box)
        pygame.draw.rect(surface, DIM, box, 1, border_radius=6)
        return box

    def _draw_help(self, surface: pygame.Surface) -> None:
        fonts = self.fonts
        row = 27
        box = self._panel(surface, 470, 70 + row * len(HELP_LINES))
        surface.blit(fonts.large.render("Keys", True, ACCENT), (box.left + 24, box.top + 16))
        y = box.top + 56
        for key, what in HELP_LINES:
            surface.blit(fonts.bold.render(key, True, TEXT), (box.left + 24, y))
            surface.blit(fonts.normal.render(what, True, DIM), (box.left + 130, y))
            y += row

    def _draw_card(self, surface: pygame.Surface, hud: HudState) -> None:
        fonts = self.fonts
        title = fonts.large.render(hud.card_title or "Run over", True, ACCENT)
        lines = [fonts.normal.render(line, True, TEXT) for line in hud.card_lines or ()]
        row = 24
        width = 48 + max([title.get_width(), *(line.get_width() for line in lines)])
        frame = self.last_frame
        avoid = None if frame is None else self.camera.to_screen(frame.x, frame.y)
        box = self._panel(surface, width, 100 + row * len(lines), avoid)
        surface.blit(title, (box.left + 24, box.top + 16))
        y = box.top + 56
        for line in lines:
            surface.blit(line, (box.left + 24, y))
            y += row
        if hud.interactive:
            hint = fonts.small.render("R ride again  ·  Esc or Q quit", True, DIM)
            surface.blit(hint, (box.left + 24, box.bottom - 30))

    # ------------------------------------------------------------------ the HUD
    def _draw_hud(self, surface: pygame.Surface, frame: Frame | None, hud: HudState) -> None:
        rect, fonts = self.hud_rect, self.fonts
        surface.fill(PANEL, rect)
        pygame.draw.line(surface, DIM, rect.topleft, rect.bottomleft, 1)
        left, width = rect.left + 20, rect.width - 40
        y = rect.top + 14
        surface.blit(fonts.large.render(self.course.name, True, TEXT), (left, y))
        y += 32
        who = f"rider {hud.rider or self.profile.name}"
        surface.blit(fonts.small.render(who, True, DIM), (left, y))
        y += 26
        if frame is None:
            return
        limit = self.course.time_limit_s
        clock = fonts.title.render(f"{frame.t:.2f} s", True, TEXT)
        surface.blit(clock, (left, y))
        tail = f"of {limit:g} s" + ("   slower than real time" if hud.lagging else "")
        colour = WARN if hud.lagging else DIM
        surface.blit(
            fonts.small.render(tail, True, colour), (left + clock.get_width() + 12, y + 13)
        )
        y += 46
        y = self._speed_gauge(surface, frame, left, y, width)
        deg = math.degrees
        (b, f), (r_, l_) = self.profile.sagittal_range_rad, self.profile.frontal_range_rad
        y = self._range_gauge(
            surface, "Sagittal lean", deg(frame.plane_f[2]), deg(frame.target[0]),
            (deg(b), deg(f)), ("back", "fwd"), False, left, y, width,
        )  # fmt: skip
        y = self._range_gauge(
            surface, "Frontal lean", deg(frame.plane_l[2]), deg(frame.target[1]),
            (deg(r_), deg(l_)), ("left", "right"), True, left, y, width,
        )  # fmt: skip
        tw = self.profile.twist_range_rad
        y = self._range_gauge(
            surface, "Twist", deg(frame.twist), deg(frame.target[2]),
            (deg(tw[0]), deg(tw[1])), ("left", "right"), True, left, y, width,
        )  # fmt: skip
        y = self._tilt_row(surface, frame, left, y, width)
        y = self._infraction_rows(surface, left, y)
        self._scheme_rows(surface, hud, left, y, width)
        self._legend(surface, left, rect.bottom - 52)

    def _legend(self, surface, left: int, y: int) -> None:
        """Two rows of map symbols: what the colours on the floor mean."""
        font = self.fonts.small
        rows = (
            (("line", WALL, "wall"), ("line", TAPE, "tape"), ("line", GATE, "gate"),
             ("ring", GOAL, "goal")),
            (("dot", DEVICE, "PURE"), ("dot", PROJECTED, "projection"),
             ("dot", INDICATOR_GREEN, "speed light")),
        )  # fmt: skip
        for k, items in enumerate(rows):
            x, yy = left, y + 24 * k
            for kind, colour, label in items:
                mid = (x + 9, yy + 9)
                if kind == "line":
                    pygame.draw.line(surface, colour, (x, mid[1]), (x + 18, mid[1]), 3)
                elif kind == "ring":
                    pygame.draw.circle(surface, colour, mid, 7, 2)
                else:
                    pygame.draw.circle(surface, colour, mid, 7)
                text = font.render(label, True, DIM)
                surface.blit(text, (x + 24, yy + 1))
                x += 24 + text.get_width() + 18

    def _label_value(self, surface, label: str, value: str, left: int, y: int, width: int) -> None:
        fonts = self.fonts
        surface.blit(fonts.bold.render(label, True, TEXT), (left, y))
        text = fonts.normal.render(value, True, TEXT)
        surface.blit(text, text.get_rect(topright=(left + width, y)))

    def _speed_gauge(self, surface, frame: Frame, left: int, y: int, width: int) -> int:
        self._label_value(
            surface,
            "Speed",
            f"{frame.speed:4.2f} m/s  (cmd {frame.speed_cmd:4.2f})",
            left,
            y,
            width,
        )
        bar = pygame.Rect(left, y + 24, width, 12)
        pygame.draw.rect(surface, BAR_BG, bar, border_radius=3)
        full = self.speed_max_mps
        fill = bar.copy()
        fill.width = round(bar.width * min(1.0, frame.speed / full))
        pygame.draw.rect(surface, BAR_FILL, fill, border_radius=3)
        u = bar.left + round(bar.width * min(1.0, frame.speed_cmd / full))
        pygame.draw.line(surface, BAR_TARGET, (u, bar.top - 3), (u, bar.bottom + 2), 3)
        for ind in self.course.indicators:  # the indicator threshold, as a tick
            u = bar.left + round(bar.width * min(1.0, ind.threshold_mps / full))
            pygame.draw.line(surface, INDICATOR_RED, (u, bar.top), (u, bar.bottom), 1)
        self._ends(surface, bar, "0", f"{full:g} m/s")
        return y + 62

    def _ends(self, surface, bar: pygame.Rect, lo: str, hi: str) -> None:
        font = self.fonts.small
        surface.blit(font.render(lo, True, DIM), (bar.left, bar.bottom + 2))
        text = font.render(hi, True, DIM)
        surface.blit(text, text.get_rect(topright=(bar.right, bar.bottom + 2)))

    def _range_gauge(
        self,
        surface,
        label: str,
        value_deg: float,
        target_deg: float,
        range_deg: tuple[float, float],
        names: tuple[str, str],
        positive_left: bool,
        left: int,
        y: int,
        width: int,
    ) -> int:
        """A bar spanning the range of motion, zero marked, the lean as a fill from zero and the
        target as a tick. Frontal lean and twist are positive to the left (SPEC.md §2), so the
        bar puts their positive end on the left, as the rider sees it."""
        lo, hi = range_deg
        self._label_value(surface, label, _worded(value_deg, names, positive_left), left, y, width)
        bar = pygame.Rect(left, y + 24, width, 12)
        pygame.draw.rect(surface, BAR_BG, bar, border_radius=3)

        def at(v: float) -> int:
            frac = (min(max(v, lo), hi) - lo) / (hi - lo)
            return bar.left + round(bar.width * (1.0 - frac if positive_left else frac))

        u0, u = at(0.0), at(value_deg)
        near_limit = value_deg <= lo + 0.1 * (hi - lo) or value_deg >= hi - 0.1 * (hi - lo)
        fill = pygame.Rect(min(u0, u), bar.top, max(2, abs(u - u0)), bar.height)
        pygame.draw.rect(surface, WARN if near_limit else BAR_FILL, fill)
        pygame.draw.line(surface, TEXT, (u0, bar.top - 3), (u0, bar.bottom + 2), 1)
        ut = at(target_deg)
        pygame.draw.line(surface, BAR_TARGET, (ut, bar.top - 3), (ut, bar.bottom + 2), 3)
        left_end, right_end = (hi, lo) if positive_left else (lo, hi)
        self._ends(
            surface, bar, f"{names[0]} {abs(left_end):.0f}°", f"{abs(right_end):.0f}° {names[1]}"
        )
        return y + 62

    def _tilt_row(self, surface, frame: Frame, left: int, y: int, width: int) -> int:
        fonts = self.fonts
        tf, tl = math.degrees(frame.plane_f[1]), math.degrees(frame.plane_l[1])
        worst = max(abs(tf), abs(tl)) / self.fall_tilt_deg
        colour = WARN if worst > 0.5 else TEXT
        surface.blit(fonts.bold.render("Tilt", True, TEXT), (left, y))
        tilt = f"{_worded(tf, ('back', 'fwd'), False)}  {_worded(tl, ('left', 'right'), True)}"
        value = fonts.normal.render(tilt, True, colour)
        surface.blit(value, value.get_rect(topright=(left + width, y)))
        y += 24
        tp_f, tp_l = frame.tau_p
        moment = (
            f"{_worded(tp_f, ('back', 'fwd'), False, ' N m')}  "
            f"{_worded(tp_l, ('left', 'right'), True, ' N m')}  (ref {self.tau_p_ref_nm:.0f})"
        )
        surface.blit(fonts.bold.render("Interaction", True, TEXT), (left, y))
        tau = fonts.normal.render(moment, True, TEXT)
        surface.blit(tau, tau.get_rect(topright=(left + width, y)))
        surface.blit(fonts.small.render("moment", True, TEXT), (left, y + 20))
        return y + 44

    def _infraction_rows(self, surface, left: int, y: int) -> int:
        fonts = self.fonts
        surface.blit(fonts.bold.render("Infractions", True, TEXT), (left, y))
        x = left + 120
        for label, count in self.infractions.items():
            text = fonts.normal.render(f"{label} {count}", True, WARN if count else DIM)
            surface.blit(text, (x, y))
            x += text.get_width() + 14
        y += 24
        n_gates = len(self.course.checkpoints)
        if n_gates:
            gates = f"gates passed {len(self.gates)} of {n_gates}"
            surface.blit(fonts.normal.render(gates, True, DIM), (left + 120, y))
            y += 24
        return y + 8

    def _scheme_rows(self, surface, hud: HudState, left: int, y: int, width: int) -> None:
        fonts = self.fonts
        surface.blit(fonts.bold.render("Scheme", True, TEXT), (left, y))
        surface.blit(fonts.normal.render(hud.scheme.upper(), True, ACCENT), (left + 120, y))
        if hud.interactive:
            surface.blit(fonts.small.render("C switch", True, DIM), (left + 220, y + 2))
        y += 26
        for name, value in hud.sensitivities.items():
            chosen = name == hud.selected
            colour = ACCENT if chosen else TEXT
            row = pygame.Rect(left, y - 2, width, 24)
            if chosen:
                pygame.draw.rect(surface, BAR_BG, row, border_radius=4)
            surface.blit(
                fonts.normal.render(_SENS_LABEL.get(name, name), True, colour), (left + 8, y)
            )
            text = fonts.bold.render(f"{value:.2f}", True, colour)
            surface.blit(text, text.get_rect(topright=(left + 200, y)))
            if chosen and hud.interactive:
                surface.blit(fonts.small.render("+/− adjust", True, DIM), (left + 220, y + 2))
            y += 26
        y += 6
        if hud.interactive:
            hint = "Tab choose · H help · P pause · R restart"
            surface.blit(fonts.small.render(hint, True, DIM), (left, y))
        y += 30
        if hud.held:
            keys = "  ".join(_KEY_LABEL.get(k, k.upper()) for k in hud.held)
            surface.blit(fonts.bold.render("Keys", True, TEXT), (left, y))
            surface.blit(fonts.normal.render(keys, True, ACCENT), (left + 120, y))


_KEY_LABEL = {"up": "↑", "down": "↓", "left": "←", "right": "→"}
_SENS_LABEL = {"nu": "nu  (ν)", "nu_p": "nu_p  (ν_P)", "nu_i": "nu_i  (ν_I)", "nu_z": "nu_z  (ν_z)"}


def _worded(value: float, names: tuple[str, str], positive_first: bool, unit: str = "°") -> str:
    """``7.0° left`` / ``12 N m fwd``: the size and the side in words, as the bar's ends are
    labelled (``names`` = (left end, right end) of the bar; ``positive_first``: positive values
    are the left end's side, as frontal lean and twist are, SPEC.md §2)."""
    digits = 0 if unit.strip() == "N m" else 1
    text = f"{abs(value):.{digits}f}{unit}"
    if round(abs(value), digits) == 0:
        return text
    positive, negative = (names[0], names[1]) if positive_first else (names[1], names[0])
    return f"{text} {positive if value > 0 else negative}"
