"""pure-courses: a simulator for PURE, a hands-free riding ballbot (see README.md, SPEC.md)."""

from importlib import metadata

from pure_courses._speedups import install_guard

install_guard()  # compiled hot path only while its sources are unchanged

try:
    __version__ = metadata.version("pure-courses")
except metadata.PackageNotFoundError:  # running from a source tree without an install
    __version__ = "0.0.0+source"

__all__ = ["__version__"]
