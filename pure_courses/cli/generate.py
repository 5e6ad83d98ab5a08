"""The ``generate`` subcommand: course files drawn from a family and a seed."""

from __future__ import annotations

import argparse
from pathlib import Path

from pure_courses.errors import PureCoursesError

__all__ = ["add_parser"]

_EPILOG = """\
examples:
  pure-courses generate --list                          the families, one per line
  pure-courses generate crossing --params               crossing's parameters and ranges
  pure-courses generate turn --seed 7                   writes generated/turn-s7.yaml
  pure-courses generate crossing --seed 0 --count 20 --out gen/ --param angle_deg=30
  pure-courses run generated/turn-s7.yaml               ride one
  pure-courses batch --generate crossing:20:0           score a generated set (no files by hand)

A parameter left out is drawn from its range with the seed, so FAMILY, --seed and --param give
the same course every time; each file's first line is the command that made it.
"""


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register ``generate``."""
    p = sub.add_parser(
        "generate",
        help="write generated course files (families of layouts drawn from a seed)",
        description="Write course YAML drawn from a family of layouts: hallways, S-bends,\n"
        "turns, doorways, furnished rooms, projected obstacles crossing at any angle,\n"
        "looping obstacles, braking lanes and composites. Every file is valid by\n"
        "construction; FILE names are FAMILY-sSEED.yaml.",
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("family", nargs="?", metavar="FAMILY", help="course family (see --list)")
    p.add_argument("--list", action="store_true", help="print the families and exit")
    p.add_argument(
        "--params", action="store_true", help="print FAMILY's parameters and ranges and exit"
    )
    p.add_argument("--seed", type=int, default=0, help="first seed (default: 0)")
    p.add_argument(
        "--count", type=int, default=1, help="courses to write, seeds SEED.. (default: 1)"
    )
    p.add_argument(
        "--out", default="generated", metavar="DIR", help="directory (default: generated/)"
    )
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="fix a parameter, e.g. width_m=0.9 (repeatable; see --params)",
    )
    p.set_defaults(func=_generate)


def _generate(args: argparse.Namespace) -> int:
    from pure_courses.course.generate import (
        course_yaml,
        families,
        family_params,
        generate_course,
        parse_param,
    )

    if args.list:
        for name, text in families().items():
            print(f"{name:<14} {text}")
        return 0
    if not args.family:
        raise PureCoursesError("generate: name a FAMILY (pure-courses generate --list shows them)")
    try:
        specs = family_params(args.family)
    except PureCoursesError as err:
        raise PureCoursesError(f"FAMILY: {err}") from None
    if args.params:
        print(f"{args.family}: {families()[args.family]}")
        print("(a parameter not given is drawn from its range with the seed; per obstacle for")
        print(" angle_deg, speed_mps, size_m and shape)")
        for key, spec in specs.items():
            print(f"{key:<14} {spec.describe():<16} {spec.doc}")
        return 0
    if args.count < 1:
        raise PureCoursesError(f"--count: expected a whole number >= 1, got {args.count}")
    if args.seed < 0:
        raise PureCoursesError(f"--seed: expected a whole number >= 0, got {args.seed}")
    params = dict(parse_param(text, args.family) for text in args.param)
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise PureCoursesError(f"--out: cannot create {out}: {err.strerror or err}") from None
    extra = "".join(f" --param {t}" for t in args.param)
    for seed in range(args.seed, args.seed + args.count):
        mapping = generate_course(args.family, seed, **params)
        path = out / f"{mapping['name']}.yaml"
        command = f"pure-courses generate {args.family} --seed {seed}{extra}"
        path.write_text(course_yaml(mapping, command), encoding="utf-8")
        print(f"wrote {path}  ({mapping['description']})")
    return 0
