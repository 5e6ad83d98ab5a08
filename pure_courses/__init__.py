"""pure-courses: a simulator for PURE, a hands-free riding ballbot (see README.md, SPEC.md).

The Python API (:mod:`pure_courses.api`) is loaded on first use, so ``import pure_courses`` stays
light: :func:`run`, :func:`batch`, :func:`load_course`, :func:`load_profile`, :func:`generate`,
:class:`ScoreCard`; the Gymnasium environment is :class:`pure_courses.env.CourseEnv`
(``gymnasium.make("pure_courses/Course-v0")``).
"""

from importlib import metadata

from pure_courses._speedups import install_guard

install_guard()  # compiled hot path only while its sources are unchanged

try:
    __version__ = metadata.version("pure-courses")
except metadata.PackageNotFoundError:  # running from a source tree without an install
    __version__ = "0.0.0+source"

_API = ("ArgumentError", "ScoreCard", "batch", "generate", "load_course", "load_profile", "run")

__all__ = ["__version__", *_API]


def __getattr__(name: str):
    if name in _API:
        from pure_courses import api

        return getattr(api, name)
    if name == "env":  # the Gymnasium environment's module (imports gymnasium)
        import importlib

        return importlib.import_module("pure_courses.env")
    raise AttributeError(f"module 'pure_courses' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *_API})


from pure_courses import _gym_registration  # noqa: E402

_gym_registration.install()  # Course-v0 registered with gymnasium when (and if) it is imported
