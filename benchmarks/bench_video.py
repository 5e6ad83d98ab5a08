"""Encoding a 20 s run at 30 fps (``--video``): the time the video adds to the run.

    .venv/bin/python benchmarks/bench_video.py [--repeat 3] [--fps 30] [--seconds 20]

The scripted rider rides the slalom (HICS1, nu 0.9: about 22 s to the goal) for ``--seconds``
of simulated time, three ways in one process: no observer, with a
:class:`~pure_courses.view.video.VideoObserver` writing an MP4 (H.264, PyAV), and with one writing a
GIF (Pillow). The video pictures are painted by the practice window's renderer (1280×720, HUD
included), plus the end image held for 2 s. The table gives the median wall time of ``--repeat``
runs each, and the time the video adds (with video − without); the target is under 10 s for
20 s at 30 fps (600 pictures + 60 of the end image).
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

from _util import hot_path

from pure_courses.body import load_profile
from pure_courses.runner import build_simulation, resolve_course


def one_run(seconds: float, video: Path | None, fps: float) -> tuple[float, int]:
    from pure_courses.view.video import VideoObserver

    sim = build_simulation(resolve_course("slalom"), load_profile("nominal"), "hics1", {"nu": 0.9})
    observer = None
    if video is not None:
        observer = VideoObserver(video, fps)
        sim.add_observer(observer)
    t0 = time.perf_counter()
    sim.run(max_time=seconds)
    wall = time.perf_counter() - t0
    pictures = 0
    if observer is not None:
        pictures = observer_frames(observer)
    return wall, pictures


def observer_frames(observer) -> int:
    """Pictures written, read back from the file (MP4: the stream's frame count)."""
    path = observer.saved[-1]
    if path.suffix == ".gif":
        from PIL import Image

        with Image.open(path) as im:
            return im.n_frames
    import av

    with av.open(str(path)) as c:
        return c.streams.video[0].frames


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--fps", type=float, default=30.0)
    ap.add_argument("--seconds", type=float, default=20.0)
    args = ap.parse_args()
    print(hot_path())
    with tempfile.TemporaryDirectory() as tmp:
        rows = {}
        for label, name in (("no video", None), ("mp4", "run.mp4"), ("gif", "run.gif")):
            samples, pictures = [], 0
            for _ in range(args.repeat):
                wall, pictures = one_run(
                    args.seconds, None if name is None else Path(tmp) / name, args.fps
                )
                samples.append(wall)
            size = (Path(tmp) / name).stat().st_size / 1e6 if name else 0.0
            rows[label] = (statistics.median(samples), min(samples), max(samples), pictures, size)
    base = rows["no video"][0]
    print(f"\n{args.seconds:g} s of slalom at {args.fps:g} fps, median of {args.repeat} runs")
    print("| output | run wall [s] (min–max) | video adds [s] | pictures | file [MB] |")
    print("|---|---:|---:|---:|---:|")
    for label, (med, lo, hi, pictures, size) in rows.items():
        adds = "—" if label == "no video" else f"{med - base:.2f}"
        pics = "—" if label == "no video" else str(pictures)
        mb = "—" if label == "no video" else f"{size:.1f}"
        print(f"| {label} | {med:.2f} ({lo:.2f}–{hi:.2f}) | {adds} | {pics} | {mb} |")


if __name__ == "__main__":
    main()
