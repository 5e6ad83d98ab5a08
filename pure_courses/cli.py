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
import sys
from collections.abc import Callable, Sequence

from pure_courses.control.schemes import scheme_names
from pure_courses.course import course_json_schema, list_courses, load_course, validate_paths
from pure_courses.errors import PureCoursesError
from pure_courses.paths import courses_dir, rider_models_dir

__all__ = ["build_parser", "main"]

EXIT_OK = 0
EXIT_USER_ERROR = 2
EXIT_INTERRUPTED = 130  # as a shell reports a SIGINT


_EPILOG = """\
examples:
  pure-courses validate courses/              check every shipped course
  pure-courses validate my-course.yaml        check one file; a fault prints as
                                              FILE: key.path: message (line N)
  pure-courses list                           shipped courses, rider profiles, control schemes
  pure-courses schema > course.schema.json    JSON Schema of the course format (for editors)

The course format is documented in courses/README.md. Exit codes: 0 success, 2 a user error
(bad file, bad argument), 130 interrupted (Ctrl-C).
"""


# --- validate ---------------------------------------------------------------------------------


def _add_validate(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "validate",
        help="check course files",
        description="Check course files. Prints 'ok  PATH  (name)' for each valid course\n"
        "and one 'FILE: key.path: message' line on stderr for each invalid one;\n"
        "exits with 2 if any is invalid.",
        epilog="example:\n  pure-courses validate courses/ my-course.yaml",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("paths", nargs="+", metavar="PATH", help="course file or directory of them")
    p.set_defaults(func=_run_validate)


def _run_validate(args: argparse.Namespace) -> int:
    status = EXIT_OK
    for result in validate_paths(args.paths):
        if result.course is not None:
            print(f"ok  {result.path}  ({result.course.name})")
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
        print(f"  {course.name:<20} {course.description}")
    riders = sorted(rider_models_dir().glob("*.yaml")) if rider_models_dir().is_dir() else []
    print(f"Rider profiles ({rider_models_dir()}):")
    from pure_courses.rider import load_profile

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


def _add_schema(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "schema",
        help="print the JSON Schema of the course format",
        description="Print the JSON Schema (draft 2020-12) of course files, with\n"
        "descriptions, units and defaults, for editor autocompletion.",
        epilog="example:\n  pure-courses schema > course.schema.json",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--indent", type=int, default=2, help="JSON indentation (default: 2)")
    p.set_defaults(func=_run_schema)


def _run_schema(args: argparse.Namespace) -> int:
    print(json.dumps(course_json_schema(), indent=args.indent, ensure_ascii=False))
    return EXIT_OK


# --- entry point ------------------------------------------------------------------------------

_SUBCOMMANDS: tuple[Callable[[argparse._SubParsersAction], None], ...] = (
    _add_validate,
    _add_list,
    _add_schema,
)

_PLUGINS: tuple[str, ...] = (
    "pure_courses.cli_runs",
    "pure_courses.study.cli",
    "pure_courses.view.cli",
    "pure_courses.telemetry.cli",
)
"""Modules that add their own subcommands: each has ``add_parser(sub)`` (keep their imports of
heavy packages inside the handlers, so ``--help`` stays fast)."""


def _one_line(text: str) -> str:
    return " ".join(text.split())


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


if __name__ == "__main__":
    raise SystemExit(main())
