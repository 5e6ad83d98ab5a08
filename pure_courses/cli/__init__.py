"""Command line: ``pure-courses <command> ...``; parsing only, the work is done by the modules.

Each subcommand is two small functions: ``_add_<name>`` declares its arguments and
``_run_<name>`` calls the module functions and prints. To add a command, write both and list
``_add_<name>`` in :data:`_SUBCOMMANDS`, or give a module an ``add_parser(sub)`` and list it in
:data:`_PLUGINS`. Errors a user can cause
(:class:`~pure_courses.errors.PureCoursesError`) are printed as one line on stderr with exit
code 2, never as a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import json
import signal
import sys
from collections.abc import Callable, Sequence

from pure_courses.config.schemas import KINDS  # the table only: no pydantic import
from pure_courses.control.schemes import scheme_names
from pure_courses.course import list_courses, load_course
from pure_courses.errors import PureCoursesError
from pure_courses.outputs import printable
from pure_courses.paths import courses_dir, rider_models_dir

__all__ = ["build_parser", "main", "run"]

EXIT_OK = 0
EXIT_USER_ERROR = 2
EXIT_INTERRUPTED = 130  # as a shell reports a SIGINT


_EPILOG = """\
examples:
  pure-courses validate courses/              check every shipped course
  pure-courses validate my-course.yaml        check one file of any kind; a fault prints
                                              as FILE: key.path: message (line N)
  pure-courses list                           shipped courses, rider profiles, control schemes
  pure-courses schema profile                 JSON Schema of a file kind (for editors)

The course format is documented in courses/README.md. Exit codes: 0 success, 2 a user error
(bad file, bad argument), 130 interrupted (Ctrl-C).
"""


# --- validate ---------------------------------------------------------------------------------

_KINDS = tuple(KINDS)  # every file kind the configuration layer declares


def _add_validate(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "validate",
        help="check courses, rider profiles, cohorts, batch specs, key scripts, policy and record "
        "files",
        description="Check files of any kind a user writes. The kind is told from the content\n"
        "(or given with --kind). Prints 'ok  PATH  (kind: name)' for each valid file and one\n"
        "'FILE: key.path: message (line N)' line on stderr for each invalid one; exits with 2\n"
        "if any is invalid.",
        epilog="examples:\n  pure-courses validate courses/ rider_models/\n"
        "  pure-courses validate --kind keys docs/practice-keys.yaml",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("paths", nargs="+", metavar="PATH", help="file, or directory of them")
    p.add_argument("--kind", choices=_KINDS, help="check as this kind (default: from content)")
    p.set_defaults(func=_run_validate)


def _run_validate(args: argparse.Namespace) -> int:
    from pure_courses.config.check import check_paths

    status = EXIT_OK
    for result in check_paths(args.paths, args.kind):
        if result.ok:
            print(printable(f"ok  {result.path}  ({result.kind}: {result.name})"))
        else:
            print(_one_line(str(result.error)), file=sys.stderr)
            status = EXIT_USER_ERROR
    return status


# --- list -------------------------------------------------------------------------------------


def _add_list(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "list",
        help="list shipped courses, rider profiles and control schemes",
        description="List the shipped courses (name and description), the rider profiles in "
        "rider_models/ and the control schemes.",
    )
    p.set_defaults(func=_run_list)


def _run_list(args: argparse.Namespace) -> int:
    status = EXIT_OK
    directory = courses_dir()
    print(f"Courses ({directory}):")
    for path in list_courses(directory):
        try:
            course = load_course(path)
        except PureCoursesError as err:
            print(_one_line(str(err)), file=sys.stderr)
            status = EXIT_USER_ERROR
            continue
        print("  " + printable(f"{course.name:<20} {course.description}"))
    riders = sorted(rider_models_dir().glob("*.yaml")) if rider_models_dir().is_dir() else []
    print(f"Rider profiles ({rider_models_dir()}):")
    from pure_courses.body import load_profile

    for path in riders:
        try:
            profile = load_profile(path)
        except PureCoursesError as err:
            print(_one_line(str(err)), file=sys.stderr)
            status = EXIT_USER_ERROR
            continue
        print(f"  {path.stem:<20} {_one_line(profile.description)}")
    if not riders:
        print("  (none)")
    print("Control schemes (sensitivities they take):")
    from pure_courses.control.schemes import SCHEMES

    for name in scheme_names():
        doc = (SCHEMES[name].__doc__ or "").strip().splitlines()[0].replace("``", "")
        takes = ", ".join(getattr(SCHEMES[name], "uses", ())) or "none"
        print(f"  {name:<20} {doc} [{takes}]")
    return status


# --- schema -----------------------------------------------------------------------------------


def _indent(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text[:40]!r}") from None
    if not 0 <= value <= 8:
        raise argparse.ArgumentTypeError(f"must be between 0 and 8, got {value}")
    return value


def _add_schema(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "schema",
        help="print the JSON Schema of a file kind (course, profile, batch, keys, policy, record, "
        "drivetrain, cohort)",
        description="Print the JSON Schema (draft 2020-12) of a file kind, with descriptions,\n"
        "units, ranges and defaults, for editor autocompletion. The repository's schemas/\n"
        "holds each; shipped YAML files point at them on their first line.",
        epilog="example:\n  pure-courses schema profile > profile.schema.json",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("kind", nargs="?", default="course", choices=_KINDS, help="default: course")
    p.add_argument("--indent", type=_indent, default=2, help="JSON indentation, 0-8 (default: 2)")
    p.set_defaults(func=_run_schema)


def _run_schema(args: argparse.Namespace) -> int:
    from pure_courses.config.schemas import json_schema

    print(json.dumps(json_schema(args.kind), indent=args.indent, ensure_ascii=False))
    return EXIT_OK


# --- tune -------------------------------------------------------------------------------------

_TUNE_EPILOG = """\
examples:
  pure-courses tune mwcu-novice           HACS3, default courses, 20 candidates
  pure-courses tune ab-novice --courses braking slalom --budget 30 --jobs 2
  pure-courses tune me.yaml --out t/me.yaml     again: continues the study

Writes FILE, the profile with human.tuned.SCHEME (run, batch and practice use
it for that scheme), the optuna study next to it (FILE with .db: resumable)
and a plot of the search (FILE with .png). Score ties are broken by the
route's lateral error and the braking effort.
"""


def _add_tune(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "tune",
        help="tune a scheme's sensitivities for one rider (optuna TPE over scored runs)",
        description="Search a scheme's sensitivities for one rider, as the study's training\n"
        "session does: optuna's TPE sampler (seeded) maximises the mean score over the\n"
        "courses, a few seeds each; the profile's own values are the first candidate.",
        epilog=_TUNE_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("rider", metavar="RIDER", help="rider profile name or file")
    p.add_argument("--scheme", default="hacs3", help="scheme to tune (default: hacs3)")
    p.add_argument(
        "--courses",
        nargs="*",
        metavar="COURSE",
        help="courses scored per candidate (default: braking turn-left-0.9 slalom projected-sweep)",
    )
    p.add_argument("--trials", type=int, default=2, help="seeds per course (default: 2)")
    p.add_argument("--budget", type=int, default=20, help="candidates in total (default: 20)")
    p.add_argument("--jobs", type=int, default=1, help="worker processes (default: 1)")
    p.add_argument("--seed", type=int, default=0, help="sampler seed (default: 0)")
    p.add_argument("--out", metavar="FILE", help="tuned profile (default: tuned/RIDER-SCHEME.yaml)")
    p.set_defaults(func=_run_tune)


def _run_tune(args: argparse.Namespace) -> int:
    from pure_courses.tune import DEFAULT_COURSES, tune

    courses = DEFAULT_COURSES if args.courses is None else tuple(args.courses)

    def progress(n: int, score: float, best: float) -> None:
        print(
            f"  candidate {n}/{args.budget}: score {score:5.1f}  best {best:5.1f}", file=sys.stderr
        )

    r = tune(
        args.rider,
        args.scheme,
        courses,
        args.trials,
        args.budget,
        args.jobs,
        args.out,
        args.seed,
        progress,
    )
    sens = ", ".join(f"{k} {v:.3f}" for k, v in r.best.items())
    print(f"tuned {r.profile.name} for {args.scheme}: {sens}")
    print(
        f"mean score {r.best_score:.1f} (profile defaults {r.default_score:.1f}), {r.trials} candidates"
    )
    print(f"profile: {r.out}  study: {r.storage}  plot: {r.plot}")
    return EXIT_OK


# --- entry point ------------------------------------------------------------------------------

_SUBCOMMANDS: tuple[Callable[[argparse._SubParsersAction], None], ...] = (
    _add_validate,
    _add_list,
    _add_schema,
    _add_tune,
)

_PLUGINS: tuple[str, ...] = (
    "pure_courses.cli.runs",
    "pure_courses.study.cli",
    "pure_courses.cli.practice",
    "pure_courses.telemetry.cli",
    "pure_courses.cli.generate",
)
"""Modules that add their own subcommands: each has ``add_parser(sub)`` (keep their imports of
heavy packages inside the handlers, so ``--help`` stays fast)."""


def _one_line(text: str) -> str:
    """One line, safe to print: whitespace runs become a space, control characters (ANSI
    escapes, lone surrogates) are shown escaped (:func:`pure_courses.outputs.printable`)."""
    return printable(" ".join(text.split()))


class _Parser(argparse.ArgumentParser):
    """An argparse parser whose usage errors are one line (the usage is one ``--help`` away)."""

    def error(self, message: str):  # type: ignore[override]
        self.exit(EXIT_USER_ERROR, f"{self.prog}: {message} (see {self.prog} --help)\n")


class _VersionAction(argparse.Action):
    """``--version``: the version and how this process runs the hot path (worked out only when
    asked, from what the package decided at import)."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, **kwargs):
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        from pure_courses import __version__, _speedups

        print(f"pure-courses {__version__} (hot path: {_speedups.describe()})")
        parser.exit()


def build_parser() -> argparse.ArgumentParser:
    """The ``pure-courses`` argument parser with every subcommand registered."""
    parser = _Parser(
        prog="pure-courses",
        description="Simulator for PURE, a hands-free riding ballbot: courses, riders, "
        "control schemes, scoring.",
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "--version",
        action=_VersionAction,
        help="show the version and whether the hot path runs compiled, then exit",
    )
    sub = parser.add_subparsers(title="commands", metavar="COMMAND", parser_class=_Parser)
    for add in _SUBCOMMANDS:
        add(sub)
    for name in _PLUGINS:
        importlib.import_module(name).add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code (0 ok, 2 user error).

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name; defaults to ``sys.argv[1:]``.
    """
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help (0) or a usage error (2): argparse already printed
        return exc.code if isinstance(exc.code, int) else EXIT_USER_ERROR
    if not hasattr(args, "func"):
        parser.print_help(sys.stderr)
        return EXIT_USER_ERROR
    args.argv = list(sys.argv[1:] if argv is None else argv)  # for commands that re-exec
    try:
        return args.func(args)
    except PureCoursesError as err:
        print(_one_line(str(err)), file=sys.stderr)
        return EXIT_USER_ERROR
    except BrokenPipeError:  # output piped into `head` and the like
        sys.stderr.close()
        return EXIT_OK
    except KeyboardInterrupt:  # Ctrl-C outside a command's own handling (e.g. while plotting)
        print(
            "pure-courses: interrupted (what a command had written, e.g. batch rows, is kept)",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED


def run() -> None:
    """The ``pure-courses`` program: :func:`main`, then exit with its code. Once the command has
    finished, a Ctrl-C or SIGTERM that comes while the interpreter shuts down is ignored, so it
    cannot turn a finished command into one killed by the signal."""
    try:
        code = main()
    except KeyboardInterrupt:  # between the command's end and main's return
        code = EXIT_INTERRUPTED
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    sys.exit(code)
