"""Videos of runs (``--video FILE.mp4|.gif [--fps N]``), painted by the practice window's renderer.

A :class:`VideoObserver` is a simulation observer: it feeds its own
:class:`~pure_courses.view.render.Renderer` with every frame and paints one picture every
``1 / fps`` simulated seconds (the map, the device, the HUD), headless (an off-screen pygame
surface; no window, no display). At the end it holds the end image — the whole trajectory with
the score card beside the map — for :data:`END_HOLD_S`. Pictures go to

- ``.mp4``: H.264 through PyAV (its wheels carry FFmpeg), ``yuv420p`` so every player opens it;
- ``.gif``: Pillow, at half size and an adaptive palette (a GIF of a whole course stays small).

Simulated time maps to video time one to one, so the video plays the run in real time.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pygame

from pure_courses.errors import PureCoursesError

__all__ = ["END_HOLD_S", "VIDEO_SUFFIXES", "VideoObserver", "VideoWriter", "check_video_path"]

END_HOLD_S = 2.0  # [s] the end image at the end of the video
VIDEO_SUFFIXES = (".mp4", ".gif")
GIF_SCALE = 0.5  # GIF pictures at half the window size
MP4_PRESET = "ultrafast"  # x264's fastest preset: larger files, same quality
_XRGB_MASKS = (0xFF0000, 0x00FF00, 0x0000FF, 0)  # pygame's default 32-bit surface


def _xrgb_surface(size: tuple[int, int]) -> pygame.Surface:
    return pygame.Surface(size, 0, 32, _XRGB_MASKS)


MP4_CRF = "23"  # x264 quality (lower is better; 23 is its default)


def check_video_path(text: str, fps: float) -> Path:
    """The ``--video`` path and ``--fps``, checked before any work (one-line errors)."""
    path = Path(text)
    if path.suffix.lower() not in VIDEO_SUFFIXES:
        raise PureCoursesError(f"--video {text}: the file must end in .mp4 or .gif")
    if not (math.isfinite(fps) and 1.0 <= fps <= 60.0):
        raise PureCoursesError(f"--fps: expected 1 to 60 frames per second, got {fps:g}")
    if path.is_dir():
        raise PureCoursesError(f"--video {text}: is a directory")
    return path


class VideoWriter:
    """Pictures (pygame surfaces of one size) in, a video file out.

    Parameters
    ----------
    path : path
        ``.mp4`` (H.264, PyAV) or ``.gif`` (Pillow).
    fps : float
        Pictures per second of video.
    size : (int, int)
        Size of the pictures given [px] (a GIF is written at :data:`GIF_SCALE` of it).
    """

    def __init__(self, path: str | Path, fps: float, size: tuple[int, int]):
        self.path = Path(path)
        self.fps = float(fps)
        self.gif = self.path.suffix.lower() == ".gif"
        scale = GIF_SCALE if self.gif else 1.0
        w, h = (round(size[0] * scale), round(size[1] * scale))
        self.size = (w - w % 2, h - h % 2)  # H.264 needs even sizes
        self.frames = 0
        self._gif_frames: list[Any] = []
        self._container = None
        self._stream = None

    def _open_mp4(self) -> None:
        from fractions import Fraction

        import av

        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._container = av.open(str(self.path), mode="w")
        rate = Fraction(self.fps).limit_denominator(1000)
        stream = self._container.add_stream("libx264", rate=rate)
        stream.width, stream.height = self.size
        stream.pix_fmt = "yuv420p"
        stream.options = {"preset": MP4_PRESET, "crf": MP4_CRF}
        self._stream = stream

    def add(self, surface: pygame.Surface) -> None:
        """Append one picture (scaled to the video size if it differs)."""
        if surface.get_size() != self.size:
            surface = pygame.transform.smoothscale(surface, self.size)
        if surface.get_masks() != _XRGB_MASKS or surface.get_pitch() != 4 * self.size[0]:
            surface = surface.convert(_xrgb_surface(self.size))
        pixels = surface.get_buffer()  # B, G, R, X bytes per pixel: no conversion in Python
        if self.gif:
            from PIL import Image

            image = Image.frombuffer("RGB", self.size, pixels.raw, "raw", "BGRX", 0, 1)
            self._gif_frames.append(image.quantize(colors=128, method=Image.Quantize.FASTOCTREE))
        else:
            import av

            if self._container is None:
                self._open_mp4()
            frame = av.VideoFrame(self.size[0], self.size[1], "bgra")
            frame.planes[0].update(pixels)
            for packet in self._stream.encode(frame):  # x264 converts to yuv420p itself
                self._container.mux(packet)
        self.frames += 1

    def close(self) -> Path | None:
        """Finish the file; returns its path (None when no picture was given)."""
        if self.frames == 0:
            return None
        if self.gif:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            first, *rest = self._gif_frames
            first.save(
                self.path,
                save_all=True,
                append_images=rest,
                duration=round(1000.0 / self.fps),
                loop=0,
                optimize=False,
            )
            self._gif_frames = []
        elif self._container is not None:
            for packet in self._stream.encode():
                self._container.mux(packet)
            self._container.close()
            self._container = None
        return self.path


def _letterbox(image: pygame.Surface, size: tuple[int, int], fill) -> pygame.Surface:
    """``image`` scaled to fit ``size``, centred on a ``fill`` background."""
    w, h = image.get_size()
    k = min(size[0] / w, size[1] / h)
    scaled = pygame.transform.smoothscale(image, (max(1, round(w * k)), max(1, round(h * k))))
    out = pygame.Surface(size)
    out.fill(fill)
    out.blit(scaled, scaled.get_rect(center=(size[0] // 2, size[1] // 2)))
    return out


class VideoObserver:
    """Observer that writes a video of the run (a new file per attempt when restarted).

    Parameters
    ----------
    path : path
        ``.mp4`` or ``.gif``; attempt ``n > 1`` of a practice ride goes to ``NAME-attemptN``.
    fps : float
        Pictures per simulated second (the video plays in real time).
    size : (int, int)
        Picture size [px] (default: the practice window's).
    card : callable, optional
        Returns the run's :class:`~pure_courses.scoring.ScoreCard` at the end (for the end
        image); by default the observer scores the run itself.
    """

    def __init__(
        self,
        path: str | Path,
        fps: float = 30.0,
        size: tuple[int, int] | None = None,
        card: Any = None,
    ):
        self.base = Path(path)
        self.fps = float(fps)
        self.size = size
        self.card_source = card
        self.saved: list[Path] = []
        self.attempt = 0
        self.renderer = None
        self.writer: VideoWriter | None = None
        self.keeper = None
        self._sim = None
        self._next_t = 0.0
        self._surface: pygame.Surface | None = None

    def on_start(self, sim: Any) -> None:
        from pure_courses.view.practice import attempt_path
        from pure_courses.view.render import SIZE_PX, Renderer

        if self.writer is not None:  # restarted before the end: keep what was filmed
            self._close()
        if not pygame.font.get_init():
            pygame.font.init()
        self._sim = sim
        self.attempt += 1
        size = self.size or SIZE_PX
        self.renderer = Renderer.for_simulation(sim, size)
        self._surface = pygame.Surface(size)
        self.writer = VideoWriter(attempt_path(self.base, self.attempt), self.fps, size)
        self._next_t = 0.0
        if self.card_source is None:
            from pure_courses.scoring import ScoreKeeper

            self.keeper = ScoreKeeper.for_simulation(sim)

    def on_frame(self, frame: Any) -> None:
        if self.renderer is None:
            raise RuntimeError("VideoObserver.on_start(sim) was not called (use sim.run())")
        self.renderer.on_frame(frame)
        if self.keeper is not None:
            self.keeper.on_frame(frame)
        if frame.t + 1e-9 >= self._next_t:
            self._paint()
            self._next_t += 1.0 / self.fps

    def _paint(self) -> None:
        from pure_courses.view.render import HudState

        self.renderer.draw(self._surface, None, HudState.from_sim(self._sim))
        self.writer.add(self._surface)

    def on_end(self, sim: Any, result: Any) -> None:
        if self.writer is None:
            return
        from pure_courses.view.card import card_lines, card_title
        from pure_courses.view.render import OUTSIDE

        card = None
        if self.card_source is not None:
            card = self.card_source()
        elif self.keeper is not None and result is not None:
            self.keeper.run_info["sensitivities"] = dict(sim.loop.sensitivities())
            self.keeper.on_end(sim, result)
            card = self.keeper.card
        self._paint()  # the last frame
        if card is not None:
            image = self.renderer.end_image(
                card_title(card), card_lines(card, listed=8), card.infractions[:8]
            )
            still = _letterbox(image, self._surface.get_size(), OUTSIDE)
            for _ in range(max(1, round(END_HOLD_S * self.fps))):
                self.writer.add(still)
        self._close()

    def _close(self) -> None:
        path = self.writer.close() if self.writer is not None else None
        if path is not None:
            self.saved.append(path)
        self.writer = None
