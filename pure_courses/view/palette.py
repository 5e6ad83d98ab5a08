"""The view's palette and drawing helpers: sizes, colours, line widths, fonts, translucent light."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import pygame

SIZE_PX = (1280, 720)
"""Default surface size [px]."""
HUD_WIDTH_PX = 400
"""Width of the HUD panel on the right [px]; the map takes the rest."""

Colour = tuple[int, int, int]
OUTSIDE: Colour = (22, 24, 28)
FLOOR: Colour = (48, 51, 58)
HALLWAY_FLOOR: Colour = (60, 64, 73)
GRID: Colour = (58, 62, 70)
WALL: Colour = (228, 228, 234)
TAPE: Colour = (242, 192, 44)
ROUTE: Colour = (120, 130, 148)
GATE: Colour = (96, 196, 236)
GATE_DONE: Colour = (110, 220, 140)
GOAL: Colour = (182, 140, 255)  # not green: green and red are the speed lights
OBSTACLE: Colour = (112, 114, 124)
PROJECTED: Colour = (255, 96, 200)
INDICATOR_GREEN: Colour = (60, 225, 95)
"""Indicator light below its speed threshold."""
INDICATOR_RED: Colour = (240, 50, 45)
"""Indicator light once the speed exceeded its threshold (it latches)."""
DEVICE: Colour = (36, 150, 255)
"""Fill of the device footprint (exact at its centre pixel)."""
DEVICE_RIM: Colour = (235, 240, 250)
CONTACT_RIM: Colour = (255, 70, 60)
TRAIL: Colour = (90, 170, 255)
PANEL: Colour = (30, 33, 39)
TEXT: Colour = (226, 229, 236)
DIM: Colour = (150, 156, 168)
ACCENT: Colour = (255, 210, 90)
BAR_BG: Colour = (62, 67, 78)
BAR_FILL: Colour = (80, 160, 250)
BAR_TARGET: Colour = (255, 210, 90)
WARN: Colour = (250, 110, 80)

TAPE_WIDTH_M = 0.05  # floor tape is ~5 cm wide
WALL_WIDTH_M = 0.06
TRAIL_STEP_M = 0.02  # a trail point every 2 cm of travel
TRAIL_POINTS = 3000  # 60 m of trail
LIGHT_ALPHA = 150  # 0-255: projected light over the floor

INFRACTION_KINDS = {"tape_enter": "tape", "wall_contact": "wall", "projected_hit": "projected"}
"""Frame events counted as infractions so far, and their HUD labels."""


def save_png(surface: pygame.Surface, path: str | Path) -> Path:
    """Write ``surface`` to ``path`` as PNG (parent directories are created)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    pygame.image.save(surface, str(path), "png")
    return path


class _Fonts:
    """DejaVu Sans when the system has it (arrows, Greek, degrees), else pygame's default."""

    def __init__(self) -> None:
        if not pygame.font.get_init():
            pygame.font.init()
        path = pygame.font.match_font("dejavusans")
        bold = pygame.font.match_font("dejavusans", bold=True) or path
        self.small = pygame.font.Font(path, 14)
        self.normal = pygame.font.Font(path, 17)
        self.bold = pygame.font.Font(bold, 17)
        self.large = pygame.font.Font(bold, 24)
        self.title = pygame.font.Font(bold, 30)


def _mix(a: Colour, b: Colour, w: float) -> Colour:
    return tuple(round(x + w * (y - x)) for x, y in zip(a, b, strict=True))  # type: ignore[return-value]


def _alpha_circle(surface, colour: Colour, centre, radius: int, alpha: int) -> None:
    size = 2 * radius + 2
    layer = pygame.Surface((size, size), pygame.SRCALPHA)
    pygame.draw.circle(layer, (*colour, alpha), (radius + 1, radius + 1), radius)
    surface.blit(layer, (centre[0] - radius - 1, centre[1] - radius - 1))


def _light_circle(surface, colour: Colour, centre, radius: int) -> None:
    """Projected light: a soft halo, a translucent disc and a bright rim."""
    _alpha_circle(surface, colour, centre, round(radius * 1.18), 45)
    _alpha_circle(surface, colour, centre, radius, LIGHT_ALPHA)
    pygame.draw.circle(surface, _mix(colour, (255, 255, 255), 0.35), centre, radius, 2)


def _light_rect(surface, colour: Colour, rect: pygame.Rect) -> None:
    layer = pygame.Surface(rect.size, pygame.SRCALPHA)
    layer.fill((*colour, LIGHT_ALPHA))
    surface.blit(layer, rect)
    pygame.draw.rect(surface, _mix(colour, (255, 255, 255), 0.35), rect, 2)


def _dashed(surface, colour: Colour, pts, width: int, dash_px: int = 8) -> None:
    """A dashed polyline (dash and gap of ``dash_px``)."""
    for (x0, y0), (x1, y1) in itertools.pairwise(pts):
        length = math.hypot(x1 - x0, y1 - y0)
        n = max(1, int(length // dash_px))
        for k in range(0, n, 2):
            a, b = k / n, min(1.0, (k + 1) / n)
            pygame.draw.line(
                surface,
                colour,
                (x0 + a * (x1 - x0), y0 + a * (y1 - y0)),
                (x0 + b * (x1 - x0), y0 + b * (y1 - y0)),
                width,
            )


def _banner(surface, font, text: str, midpoint) -> None:
    label = font.render(text, True, ACCENT)
    box = label.get_rect(center=midpoint).inflate(24, 12)
    shade = pygame.Surface(box.size, pygame.SRCALPHA)
    shade.fill((*PANEL, 220))
    surface.blit(shade, box)
    surface.blit(label, label.get_rect(center=midpoint))
