"""Watching a run in a window (``run COURSE --show [--speed X]``), and the ``--video`` options.

A :class:`ShowObserver` draws every frame the simulation makes into the practice window's
renderer and, :data:`SHOW_HZ` times per second of wall time, paints the window and waits so that
simulated time runs at ``speed`` times the wall clock (1: real time). Esc, Q or closing the window
ends the run (reason ``quit``). At the end the whole trajectory with the score card beside it
stays up until a key is pressed or the window is closed (at most ``end_wait_s``).
"""

from __future__ import annotations

import time
from typing import Any

import pygame

from pure_courses.errors import PureCoursesError

__all__ = ["SHOW_HZ", "ShowObserver"]

SHOW_HZ = 60.0  # [Hz] window paints per wall second
END_WAIT_S = 60.0  # [s] the end image stays up at most this long


class ShowObserver:
    """Observer that shows the run in a pygame window at ``speed`` × real time.

    Parameters
    ----------
    speed : float
        Simulated seconds per wall second (1 real time, 4 four times faster).
    size : (int, int)
        Window size [px].
    card : callable, optional
        Returns the run's score card at the end (for the end image).
    end_wait_s : float
        Longest time the end image waits for a key [s].
    """

    def __init__(
        self,
        speed: float = 1.0,
        size: tuple[int, int] | None = None,
        card: Any = None,
        end_wait_s: float = END_WAIT_S,
    ):
        self.speed = float(speed)
        self.size = size
        self.card_source = card
        self.end_wait_s = end_wait_s
        self.renderer = None
        self.window: pygame.Surface | None = None
        self._sim = None
        self._t0 = 0.0
        self._next_paint = 0.0
        self.paints = 0

    def on_start(self, sim: Any) -> None:
        from pure_courses.view.render import SIZE_PX, Renderer

        pygame.display.init()
        pygame.font.init()
        size = self.size or SIZE_PX
        try:
            self.window = pygame.display.set_mode(size)
        except pygame.error as err:
            raise PureCoursesError(f"--show: cannot open a window ({err})") from None
        pygame.display.set_caption(f"PURE · {sim.course.name} · {sim.loop.scheme_name}")
        self._sim = sim
        self.renderer = Renderer.for_simulation(sim, size)
        self._t0 = time.perf_counter()
        self._next_paint = 0.0

    def on_frame(self, frame: Any) -> None:
        self.renderer.on_frame(frame)
        wall = time.perf_counter() - self._t0
        due = frame.t / self.speed  # [s] of wall time at which this frame is shown
        if due < self._next_paint:
            return
        if due > wall:
            time.sleep(due - wall)
        self._paint()
        self._next_paint = due + 1.0 / SHOW_HZ

    def _paint(self) -> None:
        from pure_courses.view.render import HudState

        for event in pygame.event.get():
            quit_key = event.type == pygame.KEYDOWN and event.key in (pygame.K_ESCAPE, pygame.K_q)
            if event.type == pygame.QUIT or quit_key:
                self._sim.request_stop()
        self.renderer.draw(self.window, None, HudState.from_sim(self._sim))
        pygame.display.flip()
        self.paints += 1

    def on_end(self, sim: Any, result: Any) -> None:
        from pure_courses.view.card import card_lines, card_title
        from pure_courses.view.render import OUTSIDE
        from pure_courses.view.video import _letterbox

        card = self.card_source() if self.card_source is not None else None
        if card is not None and self.window is not None:
            image = self.renderer.end_image(
                card_title(card), card_lines(card, listed=8), card.infractions[:8]
            )
            self.window.blit(_letterbox(image, self.window.get_size(), OUTSIDE), (0, 0))
            pygame.display.flip()
            end = time.perf_counter() + self.end_wait_s
            while time.perf_counter() < end:
                if any(e.type in (pygame.QUIT, pygame.KEYDOWN) for e in pygame.event.get()):
                    break
                time.sleep(0.02)
        pygame.display.quit()
