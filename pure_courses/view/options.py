"""The ``--video``/``--fps`` and ``--show``/``--speed`` options and their observers (declared
without importing pygame, so ``pure-courses --help`` stays fast)."""

from __future__ import annotations

import argparse
import math
from typing import Any

from pure_courses.errors import PureCoursesError

__all__ = ["add_video_options", "attach_watchers"]


def _fps(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected frames per second, got {text!r}") from None
    if not (math.isfinite(value) and 1.0 <= value <= 60.0):
        raise argparse.ArgumentTypeError(f"expected 1 to 60 frames per second, got {value:g}")
    return value


def _speed(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a factor like 1 or 4, got {text!r}") from None
    if not (math.isfinite(value) and 0.1 <= value <= 100.0):
        raise argparse.ArgumentTypeError(f"expected 0.1 to 100 (1 = real time), got {value:g}")
    return value


def add_video_options(p: argparse.ArgumentParser, fps: bool = True, show: bool = False) -> None:
    """``--video FILE.mp4|.gif`` (and ``--fps N`` unless the command has its own; ``--show``
    and ``--speed X`` for ``run``)."""
    p.add_argument(
        "--video",
        metavar="FILE",
        help="write a video of the run: .mp4 (H.264) or .gif, headless, in real time",
    )
    if fps:
        p.add_argument(
            "--fps",
            type=_fps,
            default=None,
            help="video frames per second (default 30 for .mp4, 15 for .gif)",
        )
    if show:
        p.add_argument(
            "--show", action="store_true", help="watch the run in a window (Esc or Q ends it)"
        )
        p.add_argument(
            "--speed",
            type=_speed,
            default=1.0,
            metavar="X",
            help="with --show: X times real time (default 1)",
        )


def attach_watchers(sim: Any, args: argparse.Namespace, card: Any = None) -> list[Any]:
    """Add the observers ``--video`` and ``--show`` ask for (after the score keeper, so
    ``card()`` is ready at the end); returns them. Call before the run starts."""
    if not (getattr(args, "video", None) or getattr(args, "show", False)):
        return []  # no view: a plain run does not import pygame and the renderer (~0.1 s)
    from pure_courses.view.practice import display_available
    from pure_courses.view.show import ShowObserver
    from pure_courses.view.video import VideoObserver, check_video_path

    added: list[Any] = []
    if getattr(args, "video", None):
        gif = str(args.video).lower().endswith(".gif")
        fps = getattr(args, "video_fps", None) or getattr(args, "fps", None) or (15 if gif else 30)
        path = check_video_path(args.video, fps)
        added.append(VideoObserver(path, fps, card=card))
    if getattr(args, "show", False):
        if not display_available():
            raise PureCoursesError("--show: no display (write a video instead: --video FILE.mp4)")
        added.append(ShowObserver(args.speed, card=card))
    for observer in added:
        sim.add_observer(observer)
    return added
