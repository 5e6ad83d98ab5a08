"""Arguments of the braking study that a user types: schemes and sensitivity grids.

Kept free of CasADi so that the command line can check its arguments (and print one-line errors)
without importing the optimiser.
"""

from __future__ import annotations

import difflib
import math

from pure_courses.errors import PureCoursesError

__all__ = ["DEFAULT_GRID", "STUDY_SCHEMES", "StudyError", "parse_grid", "parse_schemes"]

STUDY_SCHEMES: tuple[str, ...] = ("hics1", "hics2", "hacs1")
"""Schemes of the braking study (SPEC §14). HACS2/3 integrate the state and are outside it."""

DEFAULT_GRID: tuple[float, ...] = tuple(i / 10 for i in range(11))
"""Sensitivities 0, 0.1, ..., 1."""


class StudyError(PureCoursesError, ValueError):
    """A bad study argument (unknown scheme, bad sensitivity grid, bad option): one line."""


def parse_schemes(text: str) -> tuple[str, ...]:
    """Parse ``--schemes``: a comma list of study schemes, in the given order, without repeats.

    Examples
    --------
    >>> parse_schemes("hacs1, HICS1")
    ('hacs1', 'hics1')
    """
    names = tuple(s.strip().lower() for s in text.split(",") if s.strip())
    valid = ", ".join(STUDY_SCHEMES)
    if not names:
        raise StudyError(f"--schemes: no scheme given; valid: {valid}")
    for name in names:
        if name in STUDY_SCHEMES:
            continue
        if name in ("hacs2", "hacs3"):
            hint = " (it integrates the state and is outside this study)"
        elif name == "baseline":
            hint = " (it has no sensitivity: it is hics1 at nu = 1 and hacs1 at nu_p = 0)"
        else:
            close = difflib.get_close_matches(name, STUDY_SCHEMES, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise StudyError(f"--schemes: unknown study scheme {name!r}{hint}; valid: {valid}")
    return tuple(dict.fromkeys(names))


def parse_grid(text: str) -> tuple[float, ...]:
    """Parse ``--grid``: ``START:STOP:STEP`` (STOP included) or a comma list, each in [0, 1].

    Returns the sorted distinct sensitivities.

    Examples
    --------
    >>> parse_grid("0:1:0.25")
    (0.0, 0.25, 0.5, 0.75, 1.0)
    >>> parse_grid("1, 0.5,0")
    (0.0, 0.5, 1.0)
    """
    text = text.strip()
    usage = "expected START:STOP:STEP (e.g. 0:1:0.1) or a comma list (e.g. 0,0.5,1)"
    try:
        parts = [float(p) for p in text.split(":" if ":" in text else ",") if p.strip()]
    except ValueError:
        raise StudyError(f"--grid {text!r}: {usage}") from None
    if ":" in text:
        if len(parts) != 3:
            raise StudyError(f"--grid {text!r}: {usage}")
        start, stop, step = parts
        if not (all(map(math.isfinite, parts)) and step > 0) or stop < start:
            raise StudyError(f"--grid {text!r}: need STEP > 0 and STOP >= START; {usage}")
        count = math.floor((stop - start) / step + 1e-9)
        values = [round(start + i * step, 12) for i in range(count + 1)]
    else:
        values = parts
    if not values:
        raise StudyError(f"--grid {text!r}: no sensitivities; {usage}")
    bad = [v for v in values if not 0.0 <= v <= 1.0]
    if bad:
        raise StudyError(f"--grid {text!r}: sensitivity {bad[0]:g} is outside [0, 1]")
    return tuple(sorted(set(values)))
