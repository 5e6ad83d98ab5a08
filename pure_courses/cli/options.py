"""Options shared by the commands that ride: the rider, policy, scheme and sensitivities, the seed,
and the output files (``--json``, ``--record``)."""

from __future__ import annotations

import argparse

from pure_courses.errors import PureCoursesError
from pure_courses.telemetry.cli import add_rerun_argument  # declares options; no rerun import

__all__ = ["add_output_options", "add_rider_options", "sensitivities_from"]


def _sensitivity(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number in [0, 1], got {text!r}") from None
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"must be in [0, 1], got {value:g}")
    return value


def add_rider_options(p: argparse.ArgumentParser) -> None:
    """Options shared by ``run`` and ``practice``: rider, scheme, sensitivities, seed."""
    p.add_argument(
        "--rider",
        default="nominal",
        metavar="PROFILE",
        help="rider profile name or file (default: nominal)",
    )
    p.add_argument(
        "--scheme",
        default="hacs3",
        help="baseline, hics1, hics2, hacs1, hacs2 or hacs3 (default: hacs3)",
    )
    p.add_argument("--nu", type=_sensitivity, help="HICS sensitivity nu in [0, 1]")
    p.add_argument(
        "--nu-p", dest="nu_p", type=_sensitivity, help="HACS proportional sensitivity in [0, 1]"
    )
    p.add_argument(
        "--nu-i", dest="nu_i", type=_sensitivity, help="HACS integral sensitivity in [0, 1] (1/s)"
    )
    p.add_argument("--nu-z", dest="nu_z", type=_sensitivity, help="spin sensitivity in [0, 1]")
    p.add_argument(
        "--seed", type=_seed, default=0, help="seed of sensor and rider noise (default: 0)"
    )


def _seed(text: str) -> int:
    """A seed that fits the simulation's 64-bit integer (larger ones overflowed)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text[:40]!r}") from None
    if not -(2**63) <= value < 2**63:
        raise argparse.ArgumentTypeError(f"must be between {-(2**63)} and {2**63 - 1}")
    return value


def sensitivities_from(args: argparse.Namespace) -> dict[str, float]:
    """The sensitivities given on the command line (the rest come from the profile)."""
    from pure_courses.control.schemes import SchemeError, run_sensitivities

    try:
        takes = run_sensitivities(args.scheme)
    except SchemeError as err:
        raise PureCoursesError(f"--scheme: {err}") from None
    return {k: getattr(args, k) for k in takes if getattr(args, k) is not None}


def add_output_options(p: argparse.ArgumentParser) -> None:
    """Options shared by ``run`` and ``practice``: --json, --record, --rerun, --snapshot."""
    p.add_argument(
        "--json", metavar="OUT", help="write the score card as JSON at the end (- : stdout)"
    )
    p.add_argument(
        "--record", metavar="OUT", help="record the rider's inputs and the run setup for `replay`"
    )
    add_rerun_argument(p)
    p.add_argument(
        "--snapshot",
        action="append",
        default=[],
        metavar="t=SECONDS:PATH",
        help="save a PNG of the view at a simulated time, or t=end (repeatable)",
    )
