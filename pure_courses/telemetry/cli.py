"""Command line of the telemetry: ``pure-courses replay`` and the ``--rerun`` arguments.

``replay FILE``:

* an ``.rrd`` recording opens in a new Rerun viewer, bound to 127.0.0.1;
* a recorded-input file (``pure-courses run --record OUT``) is simulated again — same course,
  rider, scheme, sensitivities, seed and rider targets, so the same run — and, by default,
  streamed to a spawned viewer; ``--rerun PATH.rrd`` writes a fresh recording instead, ``--score``
  prints the score card as JSON and ``--json OUT`` writes it.

For the commands that run simulations (``run``, ``practice``, ``batch``):
:func:`add_rerun_argument` declares ``--rerun PATH.rrd | spawn | connect[=ADDR]`` (or
``--rerun-dir DIR`` for a batch), :func:`rerun_setup` turns its value into a ``setup(sim)`` hook
that attaches the sink, and :func:`batch_rerun_path` names one file per batch run. Nothing here
imports ``rerun`` before a handler runs, so ``pure-courses --help`` stays fast.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from pure_courses.errors import PureCoursesError
from pure_courses.telemetry.viewer import RerunTarget, parse_target

__all__ = [
    "RRD_MAGIC",
    "add_parser",
    "add_rerun_argument",
    "batch_rerun_path",
    "check_rrd",
    "is_rrd",
    "rerun_setup",
    "rerun_target_arg",
    "rrd_file_name",
    "run_replay",
]

RRD_MAGIC = b"RRF"  # first bytes of a Rerun recording (``RRF2`` in 0.41)

_EPILOG = """\
examples:
  pure-courses replay run.rrd                       open a recording in the viewer
  pure-courses replay run.rec                       simulate a recorded run again, in the viewer
  pure-courses replay run.rec --rerun again.rrd     ... and save it instead
  pure-courses replay run.rec --score               ... and print its score card (JSON)

A viewer started here listens on 127.0.0.1 only.
"""


def rerun_target_arg(value: str) -> RerunTarget:
    """``argparse`` type of ``--rerun``: a :class:`RerunTarget`, or a usage error."""
    if value.strip().lower().endswith(".rrd") and value.strip() not in (".rrd",):
        # The command checks the path with its other outputs and makes a missing directory.
        return RerunTarget("file", path=Path(value.strip()).expanduser())
    try:
        return parse_target(value, option="")
    except PureCoursesError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


def add_rerun_argument(parser: argparse.ArgumentParser, *, directory: bool = False) -> None:
    """Declare ``--rerun TARGET`` (``args.rerun``: a :class:`RerunTarget` or ``None``), or with
    ``directory=True`` ``--rerun-dir DIR`` (``args.rerun_dir``: a str or ``None``)."""
    if directory:
        parser.add_argument(
            "--rerun-dir",
            metavar="DIR",
            default=None,
            help="save one Rerun recording (.rrd) per run in DIR (off by default)",
        )
        return
    parser.add_argument(
        "--rerun",
        metavar="TARGET",
        type=rerun_target_arg,
        default=None,
        help="Rerun telemetry: PATH.rrd (save), spawn (a viewer on 127.0.0.1) or "
        "connect[=HOST:PORT] (a running viewer; default 127.0.0.1:9876)",
    )


def rerun_setup(
    target: RerunTarget | str | None, *, name: str | None = None
) -> Callable[[Any], Callable[[Any], None]] | None:
    """A ``setup(sim)`` hook that attaches a Rerun sink to ``target`` (``None``: no hook).

    The hook returns the sink's :meth:`~pure_courses.telemetry.rerun.RerunSink.close`: call it
    with the run's score card after the run (``runner.run_once`` does), and the card is in the
    recording.
    """
    if target is None:
        return None
    parsed = parse_target(target) if isinstance(target, str) else target

    def setup(sim: Any) -> Callable[[Any], None]:
        from pure_courses.telemetry.rerun import attach_rerun

        return attach_rerun(sim, parsed, name=name).close

    return setup


def rrd_file_name(key: str) -> str:
    """A run key made a safe ``.rrd`` file name.

    >>> rrd_file_name("braking|nominal|hacs3|nu_p=0.2|seed=1")
    'braking_nominal_hacs3_nu_p=0.2_seed=1.rrd'
    """
    stem = re.sub(r"[^A-Za-z0-9._=+-]+", "_", key).strip("_.") or "run"
    return f"{stem}.rrd"


def batch_rerun_path(directory: str | Path, key: str) -> Path:
    """``DIR/<key>.rrd`` for a batch run (:func:`rrd_file_name`); ``DIR`` is created."""
    folder = Path(directory)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise PureCoursesError(f"--rerun-dir {directory}: {err.strerror}") from None
    return folder / rrd_file_name(key)


def is_rrd(path: str | Path) -> bool:
    """Whether ``path`` is meant as a Rerun recording: its suffix ``.rrd``, or its first bytes."""
    p = Path(path)
    if p.suffix.lower() == ".rrd":
        return True
    try:
        with p.open("rb") as f:
            return f.read(len(RRD_MAGIC)) == RRD_MAGIC
    except OSError:
        return False


def check_rrd(path: str | Path) -> None:
    """Read the recordings' list of ``path`` (and its footer); a damaged file is a one-line
    :class:`PureCoursesError` instead of a viewer that opens on an error."""
    import warnings

    from rerun.chunk import RrdReader

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "no footer": the read below says what is wrong
            reader = RrdReader(str(path))
            recordings = reader.recordings()
            for _ in reader.stream():
                pass
    except (RuntimeError, OSError, ValueError) as err:
        reason = " ".join(str(err).split())
        reason = reason.split(f"{path}: ", 1)[-1]
        raise PureCoursesError(f"{path}: not a readable Rerun recording ({reason})") from None
    if not recordings:
        raise PureCoursesError(f"{path}: not a readable Rerun recording (no recording in it)")


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add ``replay FILE [--rerun TARGET] [--score] [--json OUT]`` to ``subparsers``."""
    p = subparsers.add_parser(
        "replay",
        help="open a Rerun recording, or simulate a recorded run again",
        description="Open a Rerun recording (.rrd) in a viewer bound to 127.0.0.1, or simulate "
        "a recorded-input file\n(pure-courses run --record) again - the same run - and show it, "
        "save it (--rerun PATH.rrd)\nor print its score card (--score).",
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("file", metavar="FILE", help="an .rrd recording or a recorded-input file")
    p.add_argument(
        "--rerun",
        metavar="TARGET",
        type=rerun_target_arg,
        default=None,
        help="for a recorded-input file: PATH.rrd, spawn or connect[=HOST:PORT] "
        "(default: spawn, unless --score or --json is given)",
    )
    p.add_argument(
        "--score", action="store_true", help="print the score card of the replayed run as JSON"
    )
    p.add_argument("--json", metavar="OUT", default=None, help="write that score card to OUT")
    from pure_courses.view.options import add_video_options  # declares options; no pygame

    add_video_options(p)
    p.set_defaults(func=run_replay)
    return p


def run_replay(args: argparse.Namespace) -> int:
    """Handler of ``replay``; returns the exit code."""
    from pure_courses.outputs import printable

    path = Path(args.file)
    if path.is_dir():
        raise PureCoursesError(
            f"{printable(path)}: is a directory; give an .rrd recording or a recorded-input file "
            "(pure-courses run --record OUT)"
        )
    if not path.is_file():
        raise PureCoursesError(f"{printable(path)}: no such file")
    if is_rrd(path):
        if args.rerun is not None or args.score or args.json is not None or args.video:
            raise PureCoursesError(
                f"{path}: a Rerun recording opens in the viewer; --rerun, --score, --json and "
                "--video apply to recorded-input files"
            )
        from pure_courses.telemetry.viewer import open_in_viewer

        check_rrd(path)
        return open_in_viewer(path)
    return _replay_recording(path, args)


def _replay_recording(path: Path, args: argparse.Namespace) -> int:
    from pure_courses.outputs import check_outputs, run_outputs, write_text
    from pure_courses.recording.record import (
        load_recording,
        replay_score_keeper,
        simulation_from_recording,
    )

    recording = load_recording(path)
    check_outputs(run_outputs(args))
    sim = simulation_from_recording(recording)
    keeper = replay_score_keeper(sim, recording, str(path))  # scored as the recorded run was
    target = args.rerun
    if target is None and not (args.score or args.json or args.video):
        target = parse_target("spawn")
    from pure_courses.view.options import attach_watchers

    attach_watchers(sim, args, card=lambda: keeper.card)
    sink = None
    if target is not None:
        from pure_courses.telemetry.rerun import attach_rerun

        sink = attach_rerun(sim, target, name=f"replay of {path.name}")
    sim.run(max_time=recording.stop_time_s)  # a run stopped on request ends where it did
    viewer_error = None
    if sink is not None:
        try:
            sink.close(keeper.card)
        except PureCoursesError as err:  # a viewer gone: the score is still written
            viewer_error = err
    card = keeper.card.to_dict() if keeper.card is not None else {}
    text = json.dumps(card, indent=2, default=str)
    if args.json:
        write_text("--json", args.json, text + "\n")
    if args.score:
        sys.stdout.write(text + "\n")
    if viewer_error is not None:
        raise viewer_error
    return 0
