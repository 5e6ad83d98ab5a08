"""The ``practice`` subcommand (argument parsing and wiring only; the loop is
:mod:`pure_courses.view.practice`). pygame is imported by the handler, not here, so
``pure-courses --help`` stays fast."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from pure_courses.errors import PureCoursesError

__all__ = ["add_parser", "parse_size", "run_practice"]

PRACTICE_EPILOG = """\
keys (also on screen with H):
  W/S or Up/Down     lean forward / back        A/D or Left/Right  lean left / right
  Q/E                twist left / right (spin)  Tab                choose a sensitivity
  + / -              raise / lower it by 0.05   P pause   H help (time stands still)
  C / Shift+C        next / previous scheme, live (a key script may press c too)
  R                  restart (the attempt so far is kept)
  Esc                end the attempt and show the score card; Esc again or Q quits

The clock starts at your first riding key after a 3-2-1. Each attempt is written: the first
to --json/--record FILE, attempt N to FILE-attemptN.json. Ctrl-C ends the attempt, writes its
files and exits with 130.

examples:
  pure-courses practice slalom                          ride a shipped course in a window
  pure-courses practice braking --rider mwcu-novice --scheme hacs1 --nu-p 0.4
  pure-courses practice hallway-forward --headless --key-script keys.yaml --max-seconds 10
  pure-courses practice projected-sweep --snapshot t=3:start.png --snapshot t=end:end.png
  pure-courses practice slalom --headless --key-script keys.yaml --video ride.gif

A key script lists timed key downs/ups in simulated seconds:
  [{t: 0.5, down: w}, {t: 3.0, up: w}, {t: 3.5, down: s}, {t: 5.0, up: s}]
At the end (goal, fall, time limit, Esc) the score card is shown and printed. Without a
display, practice refuses to start (use --headless --key-script FILE).
"""


def parse_size(text: str) -> tuple[int, int]:
    """``1280x720`` → ``(1280, 720)`` (argparse type; at least 640×400)."""
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected WIDTHxHEIGHT like 1280x720, got {text!r}"
        ) from None
    if w < 640 or h < 400:
        raise argparse.ArgumentTypeError(f"the window must be at least 640x400, got {w}x{h}")
    return w, h


def _positive_seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds > 0, got {text!r}") from None
    if not 0.0 < value < math.inf:
        raise argparse.ArgumentTypeError(f"expected a finite number of seconds > 0, got {value:g}")
    return value


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add ``practice COURSE ...`` to the ``pure-courses`` subcommands."""
    from pure_courses.cli.options import add_output_options, add_rider_options
    from pure_courses.view.options import add_video_options

    p = sub.add_parser(
        "practice",
        help="ride a course with the keyboard in a real-time window",
        description="Ride a course yourself: a real-time pygame window, the keyboard rider, a HUD\n"
        "with speed, lean and twist gauges against the rider's range of motion, and live\n"
        "adjustment of the scheme's sensitivities. --headless runs the same loop without a\n"
        "display, as fast as it can, from a key script.",
        epilog=PRACTICE_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("course", metavar="COURSE", help="course file, or the name of a shipped course")
    add_rider_options(p)
    p.add_argument(
        "--headless", action="store_true", help="no window: run the key script as fast as possible"
    )
    p.add_argument("--key-script", metavar="FILE", help="timed key downs/ups (YAML or JSON)")
    p.add_argument(
        "--max-seconds",
        type=_positive_seconds,
        metavar="S",
        help="end the run after S simulated seconds (default: the course's time limit)",
    )
    p.add_argument(
        "--size", type=parse_size, default=(1280, 720), metavar="WxH", help="window size"
    )
    p.add_argument(
        "--fps",
        type=float,
        default=None,
        help="window frames per second (default 60) and --video frames per second "
        "(default 30 for .mp4, 15 for .gif)",
    )
    add_output_options(p)
    add_video_options(p, fps=False)
    p.set_defaults(func=run_practice)


def run_practice(args: argparse.Namespace) -> int:
    """Build the simulation with the keyboard rider and ride it; 0 when the ride ends."""
    from pure_courses.body import load_profile
    from pure_courses.cli.options import sensitivities_from
    from pure_courses.runner import build_simulation, resolve_course
    from pure_courses.view.practice import NO_DISPLAY, PracticeSession, display_available
    from pure_courses.view.snapshot import parse_snapshot_spec

    if not args.headless and not display_available():
        raise PureCoursesError(NO_DISPLAY)
    if args.headless and not args.key_script:
        raise PureCoursesError("--headless needs --key-script FILE (nobody is at the keyboard)")
    if args.key_script and not Path(args.key_script).is_file():
        raise PureCoursesError(f"--key-script: no such file: {args.key_script}")
    window_fps = 60.0 if args.fps is None else args.fps
    if not 1.0 <= window_fps <= 240.0:
        raise PureCoursesError(f"--fps: expected 1 to 240 frames per second, got {window_fps:g}")
    args.video_fps = args.fps  # None: the video's default (30 for .mp4, 15 for .gif)
    snapshots = [parse_snapshot_spec(s) for s in args.snapshot]
    from pure_courses.outputs import check_outputs, run_outputs

    check_outputs(run_outputs(args))
    course = resolve_course(args.course)
    profile = load_profile(args.rider)
    options = {"key_script": args.key_script} if args.key_script else {}
    sim = build_simulation(
        course, profile, args.scheme, sensitivities_from(args), args.seed, "keyboard", options
    )
    session = PracticeSession(
        sim,
        headless=args.headless,
        max_seconds=args.max_seconds,
        fps=window_fps,
        size=args.size,
        snapshots=snapshots,
        json_out=args.json,
    )
    # After the session's score keeper, so the card is ready when these see the run end.
    if args.record:
        from pure_courses.recording.record import Recorder

        recorder = Recorder(args.record)
        sim.add_observer(recorder)
        session.set_recorder(recorder)
    sink = None
    if args.rerun:
        from pure_courses.telemetry import attach_rerun

        sink = attach_rerun(sim, args.rerun, name=f"practice · {course.name} · {profile.name}")
    from pure_courses.view.options import attach_watchers

    attach_watchers(sim, args, card=lambda: session.keeper.card)
    try:
        session.run()
    finally:  # also on Ctrl-C: the attempt was scored before it re-raises
        if sink is not None:
            sink.close(session.keeper.card)  # the last attempt's card goes into its recording
    return 0
