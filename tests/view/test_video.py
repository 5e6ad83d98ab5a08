"""Watching and sharing runs: --video (MP4, GIF), --show, the end snapshot, --json - (issue 19)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import pygame
import pytest

from pure_courses.body import load_profile
from pure_courses.course import load_course
from pure_courses.loop.sim import Simulation
from pure_courses.paths import courses_dir
from pure_courses.policies import make_policy
from pure_courses.scoring import ScoreKeeper


def cli(*args, cwd, env=None, check=True):
    proc = subprocess.run(
        [sys.executable, "-m", "pure_courses.cli", *args],
        cwd=cwd, capture_output=True, text=True, timeout=300, env=env or dict(os.environ),
    )  # fmt: skip
    if check:
        assert proc.returncode == 0, proc.stderr
    return proc


def errors(proc):
    """stderr without the warning a development checkout prints (sources newer than the build)."""
    return [line for line in proc.stderr.splitlines() if "RuntimeWarning" not in line]


def scripted(course="hallway-forward"):
    course = load_course(courses_dir() / f"{course}.yaml")
    return Simulation(course, load_profile("nominal"), make_policy("scripted"), "hacs3")


@pytest.mark.slow
def test_mp4_has_one_picture_per_frame_period_and_shows_the_device_moving(tmp_path):
    import av
    import numpy as np

    from pure_courses.view.video import END_HOLD_S, VideoObserver

    sim = scripted()
    keeper = ScoreKeeper.for_simulation(sim)
    sim.add_observer(keeper)
    video = VideoObserver(tmp_path / "run.mp4", fps=10.0, card=lambda: keeper.card)
    sim.add_observer(video)
    result = sim.run(max_time=4.0)
    with av.open(str(tmp_path / "run.mp4")) as container:
        stream = container.streams.video[0]
        assert (stream.width, stream.height) == (1280, 720)
        assert float(stream.average_rate) == pytest.approx(10.0)
        pictures = [f.to_ndarray(format="rgb24") for f in container.decode(video=0)]
    # A picture every 0.1 s of simulated time from t = 0.005 s, the last frame, the end image.
    expected = len([k for k in range(result.steps) if (k + 1) * 0.005 + 1e-9 >= 0.0]) // 20
    assert len(pictures) == pytest.approx(expected + 1 + END_HOLD_S * 10, abs=2)
    renderer = video.renderer
    first, last = pictures[0], pictures[-round(END_HOLD_S * 10) - 1]
    assert np.abs(first.astype(int) - last.astype(int)).sum() > 1e5, "the run moves"

    def device_at(picture, x, y):
        u, v = renderer.camera.to_screen(x, y)
        return picture[v - 1 : v + 2, u - 1 : u + 2].reshape(-1, 3).mean(axis=0)

    start = sim.course.start
    assert device_at(first, start.x, start.y) == pytest.approx((36, 150, 255), abs=25)
    assert device_at(last, result.x, result.y) == pytest.approx((36, 150, 255), abs=25)
    assert video.saved == [tmp_path / "run.mp4"]


@pytest.mark.slow
def test_gif_from_the_command_line_and_one_line_errors(tmp_path):
    from PIL import Image

    cli("run", "hallway-forward", "--video", "run.gif", "--fps", "5", "--quiet", cwd=tmp_path)
    with Image.open(tmp_path / "run.gif") as gif:
        assert gif.size == (640, 360) and gif.n_frames > 20
        assert gif.info["duration"] == 200
    bad = cli("run", "hallway-forward", "--video", "run.avi", cwd=tmp_path, check=False)
    assert bad.returncode == 2 and errors(bad) == [
        "--video run.avi: the file must end in .mp4 or .gif"
    ]
    bad = cli("run", "hallway-forward", "--video", "r.mp4", "--fps", "500", cwd=tmp_path,
              check=False)  # fmt: skip
    assert bad.returncode == 2 and "1 to 60" in bad.stderr and "Traceback" not in bad.stderr


@pytest.mark.slow
def test_show_paces_the_run_at_the_requested_speed(tmp_path):
    from pure_courses.view.show import ShowObserver

    sim = scripted()
    keeper = ScoreKeeper.for_simulation(sim)
    sim.add_observer(keeper)
    show = ShowObserver(speed=4.0, card=lambda: keeper.card, end_wait_s=0.0)
    sim.add_observer(show)
    t0 = time.perf_counter()
    sim.run(max_time=2.0)
    wall = time.perf_counter() - t0
    assert 0.9 * 2.0 / 4.0 <= wall < 2.0 / 4.0 + 1.5  # not faster than 4x real time
    assert show.paints >= 20


@pytest.mark.slow
def test_show_without_a_display_is_one_line(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    proc = cli("run", "hallway-forward", "--show", cwd=tmp_path, env=env, check=False)
    assert proc.returncode == 2
    assert errors(proc) == ["--show: no display (write a video instead: --video FILE.mp4)"]


@pytest.mark.slow
def test_end_snapshot_puts_the_card_beside_the_whole_trajectory(tmp_path):
    proc = cli("run", "slalom", "--snapshot", "t=end:end.png", "--json", "-", cwd=tmp_path)
    card = json.loads(proc.stdout)  # --json -: the card on stdout, the readable one on stderr
    assert card["status"] == "completed" and "score" in proc.stderr
    pygame.init()
    image = pygame.image.load(tmp_path / "end.png")
    w, h = image.get_size()
    assert w > 1280 and h >= 720, "the card is beside the map, not over it"
    map_w = 1280 - 400
    # The card panel is right of the map; the map keeps the whole path, drawn in the trail colour.
    assert tuple(image.get_at((map_w + 5, h - 5)))[:3] == (30, 33, 39)
    rgb = pygame.surfarray.array3d(image)[:map_w].astype(int)  # (u, v, rgb)
    blue = (rgb[..., 2] > 150) & (rgb[..., 0] < 140) & (rgb[..., 2] - rgb[..., 0] > 60)
    rows = blue.any(axis=0).nonzero()[0]
    assert blue.sum() > 500, "the trajectory (blue) is drawn over the map"
    assert rows.max() - rows.min() > 0.6 * h, "from the start to the goal"


@pytest.mark.slow
def test_practice_video_per_attempt_and_replay_video(tmp_path):
    (tmp_path / "keys.yaml").write_text("[{t: 0.3, down: w}, {t: 1.5, up: w}]\n")
    cli("practice", "hallway-forward", "--headless", "--key-script", "keys.yaml",
        "--max-seconds", "2", "--video", "ride.mp4", "--record", "ride.json", cwd=tmp_path)  # fmt: skip
    assert (tmp_path / "ride.mp4").stat().st_size > 10_000
    cli("replay", "ride.json", "--video", "again.gif", "--fps", "5", cwd=tmp_path)
    from PIL import Image

    with Image.open(tmp_path / "again.gif") as gif:
        assert gif.n_frames >= 8
