"""Draw a simulation frame onto a pygame surface: the course, light on the floor, the device, a HUD.

The renderer is an observer of the loop (:meth:`Renderer.on_frame` keeps the trail and the
infractions so far) and a painter (:meth:`Renderer.draw` paints one frame). The map, on the left
of the surface, is top-down and metric (:class:`~pure_courses.view.camera.Camera`): walls, floor
tape, hallways, static obstacles, checkpoints, the route and the goal; projected obstacles and
speed indicators are drawn as translucent light on the floor; the device is its footprint circle
with a heading mark and a trail. The HUD panel on the right shows speed and command speed, the
sagittal and frontal lean against the rider's range of motion, twist, tilt against the fall limit,
the interaction moment, elapsed time, infractions so far, and the scheme with its sensitivities.

The device is drawn last and opaque in :data:`DEVICE`, and its heading mark stays off its centre,
so the pixel at the device's projected position has that exact colour (the tests check it).
"""

from __future__ import annotations

import itertools
import math
from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pygame

from pure_courses.course import Course
from pure_courses.rider.profile import RiderProfile
from pure_courses.view.camera import Camera

if TYPE_CHECKING:
    from pure_courses.sim import Frame

__all__ = [
    "DEVICE",
    "HUD_WIDTH_PX",
    "INDICATOR_GREEN",
    "INDICATOR_RED",
    "INFRACTION_KINDS",
    "SIZE_PX",
    "HudState",
    "Renderer",
    "save_png",
    "snapshot_observer",
]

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
        """The HUD state of a :class:`~pure_courses.sim.Simulation` (scheme, sensitivities)."""
        return cls(
            scheme=sim.loop.scheme_name,
            sensitivities=dict(sim.loop.sensitivities()),
            rider=sim.profile.name,
            **kw,
        )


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


class Renderer:
    """Paints frames of one course and rider onto a pygame surface.

    Parameters
    ----------
    course : Course
    profile : RiderProfile
        Its ranges of motion scale the lean and twist gauges.
    size : (int, int)
        Surface size [px] (default 1280×720); the map is everything left of the HUD panel.
    speed_max_mps : float
        Full scale of the speed gauge [m/s] (the ball speed at full command, 2.0 m/s).
    fall_tilt_deg : float
        Full scale of the tilt gauge [deg] (the fall limit).
    footprint_m : float
        Radius of the device footprint [m].
    tau_p_ref_nm : float, optional
        The rider's reference interaction moment [N m] (full scale of the τ_p readout).
    """

    def __init__(
        self,
        course: Course,
        profile: RiderProfile,
        size: tuple[int, int] = SIZE_PX,
        speed_max_mps: float = 2.0,
        fall_tilt_deg: float = 25.0,
        footprint_m: float | None = None,
        tau_p_ref_nm: float | None = None,
    ):
        self.course = course
        self.profile = profile
        self.size = (int(size[0]), int(size[1]))
        self.speed_max_mps = speed_max_mps
        self.fall_tilt_deg = fall_tilt_deg
        self.footprint_m = footprint_m or course.footprint_m
        self.tau_p_ref_nm = tau_p_ref_nm or profile.tau_p_ref_nm
        map_w = max(200, self.size[0] - HUD_WIDTH_PX)
        self.map_rect = pygame.Rect(0, 0, map_w, self.size[1])
        self.hud_rect = pygame.Rect(map_w, 0, self.size[0] - map_w, self.size[1])
        self.camera = Camera(course.arena.min, course.arena.max, tuple(self.map_rect))
        self._fonts: _Fonts | None = None
        self._static: pygame.Surface | None = None  # the fixed camera's course picture
        self._static_key: tuple | None = None
        self._hallways = [(*a, *b[::-1]) for a, b in (h.edge_lines() for h in course.hallways)]
        self._walls = [seg for _, seg in course.labelled_segments("wall")]
        self._tape = [seg for _, seg in course.labelled_segments("tape")]
        self.reset()

    @classmethod
    def for_simulation(cls, sim: Any, size: tuple[int, int] = SIZE_PX) -> Renderer:
        """A renderer scaled for ``sim``'s course, rider, drivetrain and fall limit."""
        params = sim.loop.params
        return cls(
            sim.course,
            sim.profile,
            size,
            speed_max_mps=params.drivetrain.max_ball_rate_rad_s * params.planar.r,
            fall_tilt_deg=sim.config.fall_tilt_deg,
            footprint_m=params.footprint_radius_m,
            tau_p_ref_nm=sim.profile.tau_p_ref_nm,
        )

    # ------------------------------------------------------------------ observer
    def reset(self) -> None:
        """Forget the trail, the infractions and the last frame (restart)."""
        self.trail: deque[tuple[float, float]] = deque(maxlen=TRAIL_POINTS)
        self.path: list[tuple[float, float]] = []  # the whole trajectory (end images)
        self.infractions = dict.fromkeys(INFRACTION_KINDS.values(), 0)
        self.gates: set[int] = set()
        self.last_frame: Frame | None = None

    def on_start(self, sim: Any) -> None:
        """Observer hook: a run (re)starts."""
        self.reset()

    def on_frame(self, frame: Frame) -> None:
        """Observer hook: keep the trail, the infractions so far and the frame to draw."""
        if not self.trail or math.dist(self.trail[-1], (frame.x, frame.y)) >= TRAIL_STEP_M:
            self.trail.append((float(frame.x), float(frame.y)))
            self.path.append(self.trail[-1])
        for event in frame.events:
            label = INFRACTION_KINDS.get(event.kind)
            if label is not None:
                self.infractions[label] += 1
            elif event.kind == "checkpoint":
                self.gates.add(event.index)
        self.last_frame = frame

    # ------------------------------------------------------------------ drawing
    @property
    def fonts(self) -> _Fonts:
        if self._fonts is None:
            self._fonts = _Fonts()
        return self._fonts

    def draw(
        self, surface: pygame.Surface, frame: Frame | None = None, hud: HudState | None = None
    ) -> None:
        """Paint ``frame`` (default: the last one observed) and the HUD onto ``surface``."""
        frame = frame if frame is not None else self.last_frame
        hud = hud or HudState()
        surface.fill(OUTSIDE)
        clip = surface.get_clip()
        surface.set_clip(self.map_rect)
        if frame is not None:
            self.camera.follow(frame.x, frame.y)
        self._draw_course(surface, frame)
        if frame is not None:
            self._draw_lights(surface, frame)
            self._draw_trail(surface)
            self._draw_device(surface, frame)
        self._draw_scale_bar(surface)
        self._draw_map_overlays(surface, hud)
        surface.set_clip(clip)
        self._draw_hud(surface, frame, hud)

    def snapshot(
        self, path: str | Path, frame: Frame | None = None, hud: HudState | None = None
    ) -> Path:
        """Paint ``frame`` on an off-screen surface of :attr:`size` and save it as PNG."""
        surface = pygame.Surface(self.size)
        self.draw(surface, frame, hud)
        return save_png(surface, path)

    def end_image(
        self, title: str, lines: Iterable[str], infractions: Iterable[Any] = ()
    ) -> pygame.Surface:
        """The end of a run as one picture: the whole arena with the whole trajectory and the
        places of the infractions (numbered as on the card), and the score card beside the map,
        not over it."""
        fonts = self.fonts
        title_img = fonts.large.render(title, True, ACCENT)
        line_imgs = [fonts.normal.render(line, True, TEXT) for line in lines]
        card_w = 48 + max([title_img.get_width(), *(i.get_width() for i in line_imgs)])
        map_w, height = self.map_rect.width, self.size[1]
        height = max(height, 110 + 24 * len(line_imgs))
        surface = pygame.Surface((map_w + card_w, height))
        surface.fill(OUTSIDE)
        saved = self.camera, self.map_rect, self.trail
        try:
            self.map_rect = pygame.Rect(0, 0, map_w, height)
            self.camera = Camera(
                self.course.arena.min, self.course.arena.max, tuple(self.map_rect), 0.0
            )  # the whole arena, however large
            self.trail = self.path
            surface.set_clip(self.map_rect)
            frame = self.last_frame
            self._draw_course(surface, frame)
            if frame is not None:
                self._draw_lights(surface, frame)
                self._draw_trail(surface)
                self._draw_device(surface, frame)
            for k, inf in enumerate(infractions, start=1):
                u, v = self.camera.to_screen(inf.x, inf.y)
                pygame.draw.line(surface, WARN, (u - 6, v - 6), (u + 6, v + 6), 3)
                pygame.draw.line(surface, WARN, (u - 6, v + 6), (u + 6, v - 6), 3)
                label = fonts.small.render(str(k), True, WARN)
                surface.blit(label, (u + 8, v - 18))
            self._draw_scale_bar(surface)
            surface.set_clip(None)
        finally:
            self.camera, self.map_rect, self.trail = saved
        card = pygame.Rect(map_w, 0, card_w, height)
        surface.fill(PANEL, card)
        pygame.draw.line(surface, DIM, card.topleft, card.bottomleft, 1)
        surface.blit(title_img, (card.left + 24, 16))
        y = 60
        for img in line_imgs:
            surface.blit(img, (card.left + 24, y))
            y += 24
        return surface

    def end_snapshot(
        self, path: str | Path, title: str, lines: Iterable[str], infractions: Iterable[Any] = ()
    ) -> Path:
        """Save :meth:`end_image` as PNG."""
        return save_png(self.end_image(title, lines, infractions), path)

    # ------------------------------------------------------------------ the map
    def _pts(self, points) -> list[tuple[int, int]]:
        to = self.camera.to_screen
        return [to(x, y) for x, y in points]

    def _draw_course(self, surface: pygame.Surface, frame: Frame | None) -> None:
        """The floor, walls, tape, goal and gates. With a fixed camera everything but the gates
        (their colour changes when passed) is painted once and reused: ~2 ms per frame less."""
        cam = self.camera
        if cam.follows:
            self._draw_static(surface)
        else:
            key = (cam.scale, cam.center, tuple(self.map_rect), surface.get_size())
            if self._static_key != key:
                self._static = pygame.Surface(surface.get_size())
                self._draw_static(self._static)
                self._static_key = key
            surface.blit(self._static, self.map_rect, self.map_rect)
        for i, (a, b) in enumerate(self.course.checkpoints):
            colour = GATE_DONE if i in self.gates else GATE
            pa, pb = self._pts((a, b))
            _dashed(surface, colour, (pa, pb), max(2, cam.px(0.03)), dash_px=10)
            number = self.fonts.small.render(str(i + 1), True, colour)  # gates count from 1
            mid = ((pa[0] + pb[0]) // 2, (pa[1] + pb[1]) // 2)
            surface.blit(number, number.get_rect(midbottom=(mid[0], mid[1] - 4)))

    def _draw_static(self, surface: pygame.Surface) -> None:
        cam, course = self.camera, self.course
        (x0, y0), (x1, y1) = course.arena.min, course.arena.max
        surface.fill(OUTSIDE, self.map_rect)
        floor = self._pts([(x0, y1), (x1, y1), (x1, y0), (x0, y0)])
        pygame.draw.polygon(surface, FLOOR, floor)
        self._draw_grid(surface)
        for outline in self._hallways:
            pygame.draw.polygon(surface, HALLWAY_FLOOR, self._pts(outline))
        for ob in course.static_obstacles:
            if ob.edges == "wall":
                pygame.draw.polygon(surface, OBSTACLE, self._pts(ob.outline()))
        if len(course.route) >= 2:
            _dashed(surface, ROUTE, self._pts(course.route), 1, dash_px=8)
        goal = course.goal
        gc, gr = cam.to_screen(*goal.center), cam.px(goal.radius)
        _alpha_circle(surface, GOAL, gc, gr, 60)
        pygame.draw.circle(surface, GOAL, gc, gr, max(2, cam.px(0.03)))
        for a, b in self._tape:
            pygame.draw.line(surface, TAPE, *self._pts((a, b)), max(2, cam.px(TAPE_WIDTH_M)))
        width = max(3, cam.px(WALL_WIDTH_M))
        for a, b in self._walls:
            p, q = self._pts((a, b))
            pygame.draw.line(surface, WALL, p, q, width)
            pygame.draw.circle(surface, WALL, p, width // 2)  # round joints
            pygame.draw.circle(surface, WALL, q, width // 2)

    def _draw_grid(self, surface: pygame.Surface) -> None:
        (x0, y0), (x1, y1) = self.course.arena.min, self.course.arena.max
        for gx in range(math.ceil(x0), math.floor(x1) + 1):
            pygame.draw.line(surface, GRID, *self._pts(((gx, y0), (gx, y1))))
        for gy in range(math.ceil(y0), math.floor(y1) + 1):
            pygame.draw.line(surface, GRID, *self._pts(((x0, gy), (x1, gy))))

    def _draw_lights(self, surface: pygame.Surface, frame: Frame) -> None:
        cam, font = self.camera, self.fonts.small
        for i, ind in enumerate(self.course.indicators):
            red = i < len(frame.indicator_red) and frame.indicator_red[i]
            colour = INDICATOR_RED if red else INDICATOR_GREEN
            centre, radius = cam.to_screen(*ind.center), cam.px(ind.radius)
            _light_circle(surface, colour, centre, radius)
            label = font.render(f"> {ind.threshold_mps:g} m/s", True, colour)
            surface.blit(label, label.get_rect(midbottom=(centre[0], centre[1] - radius - 4)))
        for ob, (x, y) in zip(self.course.projected_obstacles, frame.projected, strict=False):
            if ob.shape == "circle":
                _light_circle(surface, PROJECTED, cam.to_screen(x, y), cam.px(ob.radius))
            else:
                w, h = ob.size
                rect = pygame.Rect(0, 0, cam.px(w), cam.px(h))
                rect.center = cam.to_screen(x, y)
                _light_rect(surface, PROJECTED, rect)

    def _draw_trail(self, surface: pygame.Surface) -> None:
        pts = self._pts(self.trail)
        if len(pts) < 2:
            return
        chunks = 6  # older trail fades toward the floor colour
        n = len(pts)
        for k in range(chunks):
            a, b = k * n // chunks, min(n, (k + 1) * n // chunks + 1)
            if b - a >= 2:
                colour = _mix(FLOOR, TRAIL, 0.35 + 0.65 * (k + 1) / chunks)
                pygame.draw.lines(surface, colour, False, pts[a:b], 2)

    def _draw_device(self, surface: pygame.Surface, frame: Frame) -> None:
        cam = self.camera
        centre = cam.to_screen(frame.x, frame.y)
        radius = cam.px(self.footprint_m)
        pygame.draw.circle(surface, DEVICE, centre, radius)
        rim = CONTACT_RIM if frame.in_contact else DEVICE_RIM
        pygame.draw.circle(surface, rim, centre, radius, max(2, radius // 8))
        # Heading: a nose from 45 % to 95 % of the radius (the centre pixel stays DEVICE).
        c, s = math.cos(frame.psi), math.sin(frame.psi)
        tip = (centre[0] + 0.95 * radius * c, centre[1] - 0.95 * radius * s)
        base = (centre[0] + 0.45 * radius * c, centre[1] - 0.45 * radius * s)
        half = 0.32 * radius
        nose = [
            tip,
            (base[0] - half * s, base[1] - half * c),
            (base[0] + half * s, base[1] + half * c),
        ]
        pygame.draw.polygon(surface, DEVICE_RIM, nose)

    def _draw_scale_bar(self, surface: pygame.Surface) -> None:
        length = self.camera.px(1.0)
        x, y = self.map_rect.left + 16, self.map_rect.bottom - 18
        shade = pygame.Surface((length + 20, 34), pygame.SRCALPHA)
        shade.fill((*PANEL, 200))
        surface.blit(shade, (x - 10, y - 26))
        pygame.draw.line(surface, TEXT, (x, y), (x + length, y), 2)
        for u in (x, x + length):
            pygame.draw.line(surface, TEXT, (u, y - 5), (u, y + 5), 2)
        label = self.fonts.small.render("1 m", True, TEXT)
        surface.blit(label, label.get_rect(midbottom=(x + length // 2, y - 4)))

    def _draw_map_overlays(self, surface: pygame.Surface, hud: HudState) -> None:
        fonts, rect = self.fonts, self.map_rect
        if hud.paused and hud.card_lines is None:
            _banner(surface, fonts.large, "PAUSED — P to resume", (rect.centerx, rect.top + 30))
        if hud.message:
            _banner(surface, fonts.normal, hud.message, (rect.centerx, rect.bottom - 30))
        if hud.card_lines is not None:
            self._draw_card(surface, hud)
        elif hud.show_help:
            self._draw_help(surface)
            tip = "the clock starts after 3-2-1, at your first riding key · H closes this"
            _banner(surface, fonts.normal, tip, (rect.centerx, rect.bottom - 30))
        elif hud.countdown:
            font = fonts.title if len(hud.countdown) <= 2 else fonts.large
            _banner(surface, font, hud.countdown, rect.center)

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


# ---------------------------------------------------------------------- drawing helpers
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


def snapshot_observer(sim: Any, specs, size: tuple[int, int] = SIZE_PX):
    """A :class:`~pure_courses.view.snapshot.SnapshotObserver` for ``sim`` from
    ``t=SECONDS:PATH`` / ``t=end:PATH`` strings (``run --snapshot``); add it with
    ``sim.add_observer`` before ``sim.run()``."""
    from pure_courses.view.snapshot import SnapshotObserver

    observer = SnapshotObserver(specs, size)
    observer.on_start(sim)
    return observer
