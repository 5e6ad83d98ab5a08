"""Command line of the study: ``pure-courses study braking [options]`` (SPEC §14).

The top-level CLI registers it with :func:`add_parser`; the handler :func:`run_braking` takes the
parsed arguments and returns the exit code. Bad arguments raise
:class:`~pure_courses.study.options.StudyError` (a :class:`~pure_courses.errors.PureCoursesError`),
which the top-level CLI prints as one line with exit code 2. CasADi is imported only when a study
runs, so registering the command costs nothing.
"""

from __future__ import annotations

import argparse
import math
import sys

from pure_courses.study.options import STUDY_SCHEMES, StudyError, parse_grid, parse_schemes

__all__ = ["add_parser", "run_braking"]

_EPILOG = """\
examples:
  pure-courses study braking                                   the 33 conditions, nominal rider
  pure-courses study braking --schemes hacs1 --grid 0:1:0.25   one scheme, five sensitivities
  pure-courses study braking --rider mwcu-novice --out out/mwcu

Writes DIR/conditions.csv (one row per scheme x sensitivity), DIR/table.md (best condition per
scheme next to the published values, with ratios to HICS-1's best) and DIR/sweep.png.
Infeasible conditions are rows (feasible = False, failed = cruise | stop), not errors.
"""


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add ``study`` (with its ``braking`` subcommand) to the top-level ``subparsers``.

    Each leaf sets ``func``: ``study braking`` runs :func:`run_braking`; a bare ``study``
    prints its help and returns 2.
    """
    study = subparsers.add_parser(
        "study",
        help="optimisation studies (braking: SPEC §14)",
        description="Optimisation studies of the rider–ballbot system.",
    )
    study.set_defaults(func=lambda args: _print_help(study))
    sub = study.add_subparsers(dest="study_command", metavar="STUDY")
    from pure_courses.study import robustness

    robustness.add_parser(sub)  # study robustness (generated courses)
    p = sub.add_parser(
        "braking",
        help="optimal braking from 1.4 m/s per scheme and sensitivity (direct collocation)",
        description="Braking study: for each scheme and sensitivity, the rider's hip-torque "
        "trajectory that stops the device from a steady cruise with the least braking effort "
        "J, under the fixed controller (CasADi + IPOPT).",
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "--schemes",
        default=",".join(STUDY_SCHEMES),
        help=f"comma list of schemes (default: {','.join(STUDY_SCHEMES)})",
    )
    p.add_argument(
        "--grid",
        default="0:1:0.1",
        help="sensitivities: START:STOP:STEP (inclusive) or a comma list (default: 0:1:0.1)",
    )
    p.add_argument(
        "--rider", default="nominal", metavar="PROFILE", help="rider profile name or YAML file"
    )
    p.add_argument(
        "--out", default="study-braking", metavar="DIR", help="output directory (created)"
    )
    p.add_argument(
        "--nodes-per-second",
        type=float,
        default=20.0,
        metavar="N",
        help="collocation intervals per second of the 6 s time bound (default: 20)",
    )
    p.add_argument(
        "--collocation",
        default="trapezoidal",
        help="trapezoidal (default) or hermite-simpson",
    )
    p.add_argument(
        "--jobs", type=int, default=None, help="worker processes (default: up to 2 cores)"
    )
    p.add_argument(
        "--hip-torque-limit",
        type=float,
        default=None,
        metavar="NM",
        help="override the hip-torque bound [N m] (default: the profile's max torque)",
    )
    p.add_argument("--no-plot", action="store_true", help="skip sweep.png")
    p.add_argument("--quiet", action="store_true", help="print only the summary")
    p.set_defaults(func=run_braking)
    _add_human_braking(sub)
    return p


_HUMAN_EPILOG = """\
examples:
  pure-courses study human-braking --jobs 2 --out out/novices \\
      --cohort cohorts/novice-abi.yaml cohorts/novice-mwcu.yaml
  pure-courses study human-braking --cohort cohorts/experienced.yaml --tune \\
      --out out/pilots

Writes DIR/trials.csv (one row per trial), DIR/table.md (per group mean +- sd
of braking effort J, torso ROM, max interaction moment, braking distance and
time) and DIR/human-braking.png (one panel per metric, the individuals'
points). Cohort files: cohorts/README.md.
"""


def _add_human_braking(sub: argparse._SubParsersAction) -> None:
    h = sub.add_parser(
        "human-braking",
        help="a cohort rides the braking protocol (scripted human riders)",
        description="Each individual of the cohort files rides the braking test TRIALS times\n"
        "(optionally after tuning the scheme's sensitivities for them, as the study's\n"
        "training session did); per-group mean +- sd of the braking metrics.",
        epilog=_HUMAN_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    h.add_argument("--cohort", nargs="+", required=True, metavar="FILE", help="cohort files")
    h.add_argument("--trials", type=int, default=3, help="braking trials each (default: 3)")
    h.add_argument("--scheme", default="hacs3", help="scheme (default: hacs3)")
    h.add_argument("--tune", action="store_true", help="tune each individual's sensitivities first")
    h.add_argument("--tune-budget", type=int, default=8, help="candidates per tuning (default: 8)")
    h.add_argument("--jobs", type=int, default=1, help="worker processes (default: 1)")
    h.add_argument("--out", required=True, metavar="DIR", help="output directory (created)")
    h.set_defaults(func=run_human_braking_cli)


def run_human_braking_cli(args: argparse.Namespace) -> int:
    """Handler of ``study human-braking``."""
    from pure_courses.control.schemes import SchemeError, run_sensitivities
    from pure_courses.study.human_braking import run_human_braking

    for name, value in (
        ("--trials", args.trials),
        ("--jobs", args.jobs),
        ("--tune-budget", args.tune_budget),
    ):
        if value < 1:
            raise StudyError(f"{name}: expected a whole number >= 1, got {value}")
    try:
        run_sensitivities(args.scheme)
    except SchemeError as err:
        raise StudyError(f"--scheme: {err}") from None

    def progress(i: int, n: int, rows: list) -> None:
        ok = sum(bool(r["completed"]) for r in rows)
        print(f"  {i}/{n} {rows[0]['id']}: {ok}/{len(rows)} trials completed", file=sys.stderr)

    res = run_human_braking(
        args.cohort,
        args.out,
        args.trials,
        args.scheme,
        args.tune,
        args.tune_budget,
        args.jobs,
        progress,
    )
    print(res.table.read_text())
    print(f"trials: {res.csv}  table: {res.table}  figure: {res.figure}")
    return 0


def _print_help(parser: argparse.ArgumentParser) -> int:
    parser.print_help(sys.stderr)
    return 2


def _check_options(args: argparse.Namespace) -> None:
    if not (math.isfinite(args.nodes_per_second) and args.nodes_per_second > 0):
        raise StudyError(f"--nodes-per-second must be > 0, got {args.nodes_per_second:g}")
    if args.collocation not in ("trapezoidal", "hermite-simpson"):
        raise StudyError(
            f"--collocation: unknown {args.collocation!r}; valid: trapezoidal, hermite-simpson"
        )
    if args.jobs is not None and args.jobs < 1:
        raise StudyError(f"--jobs must be at least 1, got {args.jobs}")
    if args.hip_torque_limit is not None and not args.hip_torque_limit > 0:
        raise StudyError(f"--hip-torque-limit must be > 0 N m, got {args.hip_torque_limit:g}")
    from pure_courses.outputs import check_dir

    check_dir("--out", args.out)  # made once the other arguments are checked too


def run_braking(args: argparse.Namespace) -> int:
    """Run ``study braking``: check the arguments, solve, print progress and a summary, and
    write ``conditions.csv``, ``table.md`` and ``sweep.png`` into ``--out``. Returns 0."""
    schemes = parse_schemes(args.schemes)
    grid = parse_grid(args.grid)
    _check_options(args)
    from pure_courses.body import load_profile

    profile = load_profile(args.rider)
    from pure_courses.outputs import OutputPath, check_outputs

    check_outputs([OutputPath("--out", args.out, directory=True)])
    try:
        from pure_courses.study import braking, report, sweep
    except ModuleNotFoundError as err:
        if err.name != "casadi":
            raise
        raise StudyError(
            "the braking study needs CasADi: pip install 'pure-courses[study]'"
        ) from None
    config = braking.StudyConfig(
        nodes_per_second=args.nodes_per_second,
        collocation=args.collocation,
        hip_torque_max_nm=args.hip_torque_limit,
    )
    total = len(schemes) * len(grid)
    done = 0
    out = sys.stdout

    def progress(res: braking.ConditionResult) -> None:
        nonlocal done
        done += 1
        if args.quiet:
            return
        if res.feasible:
            text = (
                f"J {res.J:.4f}  ROM {res.rom_deg:4.1f} deg  |tau_p| {res.max_tau_p_nm:4.1f} N m"
                f"  {res.braking_distance_m:.2f} m  {res.braking_time_s:.2f} s"
            )
        else:
            text = f"infeasible: cannot {res.failed} ({res.reason})"
        print(
            f"[{done:>{len(str(total))}}/{total}] {res.scheme:<5} {res.nu:4.2f}  {text}"
            f"  ({res.solve_time_s:.2f} s)",
            file=out,
            flush=True,
        )

    if not args.quiet:
        print(
            f"braking study: {', '.join(schemes)} x {len(grid)} sensitivities, rider "
            f"{profile.name}, {config.collocation} N = {config.intervals}",
            file=out,
            flush=True,
        )
    study = sweep.run_study(schemes, grid, profile, config, jobs=args.jobs, progress=progress)
    paths = report.write_outputs(study, args.out, plot=not args.no_plot)
    print(f"{total} conditions in {study.wall_time_s:.1f} s; best per scheme:", file=out)
    for s in study.schemes:
        best = study.best(s)
        bad = sum(not r.feasible for r in study.for_scheme(s))
        if best is None:
            print(f"  {s:<5} no feasible condition", file=out)
            continue
        print(
            f"  {s:<5} nu {best.nu:g}: J {best.J:.4f}, ROM {best.rom_deg:.1f} deg, |tau_p| "
            f"{best.max_tau_p_nm:.1f} N m, {best.braking_distance_m:.2f} m in "
            f"{best.braking_time_s:.2f} s" + (f"  ({bad} infeasible)" if bad else ""),
            file=out,
        )
    print("wrote " + ", ".join(str(p) for p in paths), file=out)
    return 0
