"""Draw a simulation frame onto a pygame surface: the course, light on the floor, the device, a HUD.

The renderer is an observer of the loop (:meth:`Renderer.on_frame` keeps the trail and the
infractions so far) and a painter (:meth:`Renderer.draw` paints one frame). The map, on the left
of the surface, is top-down and metric (:class:`~pure_courses.view.camera.Camera`): walls, floor
tape, hallways, static obstacles, checkpoints, the route and the goal; projected obstacles and
speed indicators are drawn as translucent light on the floor; the device is its footprint circle
with a heading mark and a trail. The HUD panel on the right shows speed and command speed, the
sagittal and frontal lean against the rider's range of motion, twist, tilt against the fall limit,
the interaction moment, elapsed time, infractions so far, and the scheme with its sensitivities.
The HUD's widgets are :class:`~pure_courses.view.hud.HudPanel`; colours, fonts and the light
helpers :mod:`pure_courses.view.palette`.

The device is drawn last and opaque in :data:`DEVICE`, and its heading mark stays off its centre,
so the pixel at the device's projected position has that exact colour (the tests check it).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pygame

from pure_courses.body.profile import RiderProfile
from pure_courses.course import Course
from pure_courses.view.camera import Camera
from pure_courses.view.hud import HudPanel, HudState
from pure_courses.view.palette import (
    ACCENT,
    CONTACT_RIM,
    DEVICE,
    DEVICE_RIM,
    DIM,
    FLOOR,
    GATE,
    GATE_DONE,
    GOAL,
    GRID,
    HALLWAY_FLOOR,
    HUD_WIDTH_PX,
    INDICATOR_GREEN,
    INDICATOR_RED,
    INFRACTION_KINDS,
    OBSTACLE,
    OUTSIDE,
    PANEL,
    PROJECTED,
    ROUTE,
    SIZE_PX,
    TAPE,
    TAPE_WIDTH_M,
    TEXT,
    TRAIL,
    TRAIL_POINTS,
    TRAIL_STEP_M,
    WALL,
    WALL_WIDTH_M,
    WARN,
    _alpha_circle,
    _banner,
    _dashed,
    _Fonts,
    _light_circle,
    _light_rect,
    _mix,
    save_png,
)

if TYPE_CHECKING:
    from pure_courses.loop.sim import Frame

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
]


class Renderer(HudPanel):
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
        (their colour changes when passed) is painted once and reused."""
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
