"""Build script: the package is pure Python; its hot path is also compiled with Cython.

The modules in :data:`COMPILED` (the physics, controller, rider, loop and scoring code run at
200 Hz) are compiled from the very same ``.py`` sources into extension modules (a ``.pxd`` beside
a source types some classes' attributes as C doubles), which Python imports in place of the
sources. Nothing else changes: the sources stay the reference, and
``pure_courses._speedups`` falls back to them (with a warning) when a compiled module is missing
or was built from another version of its source. ``PURE_COURSES_PURE_PYTHON=1``, the one switch
for "run from the sources", also installs without compiling (``PURE_COURSES_NO_COMPILE=1``, its
older name, still works; a comma-separated list of module names compiles all but those); if
compiling fails (no C compiler), the install goes on in pure Python.
The generated C goes to ``build/cython/``; the extension modules themselves sit beside their
sources (an editable install imports them from there; they are git-ignored).
"""

from __future__ import annotations

import importlib.util
import json
import os
import shutil
import sys
from importlib.machinery import EXTENSION_SUFFIXES
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

HERE = Path(__file__).parent
MANIFEST = "_compiled.json"  # {module: sha256 of the source (+ .pxd) it was compiled from}

# Each earns its place: from source it slows whole runs by >= 2 %, or a kept one's .pxd cimports
# it (benchmarks/bench_compiled.py; the figures are in benchmarks/RESULTS.md).
COMPILED = [
    "pure_courses.model.planar",
    "pure_courses.model.motors",
    "pure_courses.control.balance",
    "pure_courses.control.schemes",
    "pure_courses.control.sensors",
    "pure_courses.control.spin",
    "pure_courses.body.torso",
    "pure_courses.policies.route",
    "pure_courses.policies.scripted",
    "pure_courses.loop.closed_loop",
    "pure_courses.loop.sim",
    "pure_courses.scoring",
]


def _source(module: str) -> Path:
    return HERE.joinpath(*module.split(".")).with_suffix(".py")


def _load_speedups():
    """``pure_courses/_speedups.py`` (stdlib only), for the digest the package checks at import."""
    spec = importlib.util.spec_from_file_location("_speedups", HERE / "pure_courses/_speedups.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class OptionalBuildExt(build_ext):
    """Compile in parallel; on failure warn and leave the package in pure Python."""

    def finalize_options(self) -> None:
        super().finalize_options()
        if self.parallel is None:
            self.parallel = os.cpu_count() or 1

    def run(self) -> None:
        self._built: set[str] = set()  # compiled (or up to date) in this build
        try:
            super().run()
        except Exception as exc:  # no compiler, no headers...
            self._skip(exc)
            return
        # Only what this build compiled: a module that failed keeps no entry, so an older
        # compiled copy of it left in place is never taken for the current source.
        digest = _load_speedups().source_digest
        built = {name: digest(_source(name)) for name in sorted(self._built)}
        name = COMPILED[0]  # the package directory is the module's ancestor by its depth
        out = Path(self.get_ext_fullpath(name)).parents[name.count(".") - 1] / MANIFEST
        out.write_text(json.dumps(built, indent=1, sort_keys=True) + "\n")
        # A module dropped from COMPILED (or not compiled this time) loses its older compiled
        # copy, so the package holds what this build compiled and nothing else.
        for so in out.parent.rglob("*.so"):
            rel = so.relative_to(out.parent.parent)
            module = ".".join((*rel.parent.parts, rel.name.split(".", 1)[0]))
            if so.name.endswith(tuple(EXTENSION_SUFFIXES)) and module not in built:
                so.unlink()

    def copy_file(self, infile, outfile, *args, **kwargs):
        """Put a compiled module in place by rename, never by rewriting it: a process that has
        the old one loaded keeps its copy (rewriting a loaded shared object can crash it)."""
        if not str(outfile).endswith(tuple(EXTENSION_SUFFIXES)):
            return super().copy_file(infile, outfile, *args, **kwargs)
        if not Path(infile).exists():  # it did not compile (already said): nothing to put
            return outfile, 0
        tmp = f"{outfile}.tmp{os.getpid()}"
        shutil.copyfile(infile, tmp)
        os.replace(tmp, outfile)
        return outfile, 1

    def build_extension(self, ext) -> None:
        try:
            super().build_extension(ext)
        except Exception as exc:
            self._skip(exc, ext.name)
        else:
            self._built.add(ext.name)

    @staticmethod
    def _skip(exc: Exception, name: str = "the hot path") -> None:
        print(
            f"pure-courses: not compiling {name} ({exc}); it runs as pure Python", file=sys.stderr
        )


def _extensions() -> list[Extension]:
    forced = _load_speedups().forced_source()  # True: compile nothing; a set: not those
    if forced is True:
        return []
    if os.environ.get("PURE_COURSES_NO_COMPILE") == "1":  # the older name of the same switch
        return []
    try:
        from Cython.Build import cythonize
    except ImportError:
        return []
    exts = [
        Extension(m, [str(_source(m).relative_to(HERE))])
        for m in COMPILED
        if m not in (forced or ())
    ]
    return cythonize(
        exts,
        language_level=3,
        quiet=True,
        build_dir="build/cython",  # generated C outside the source folders
        compiler_directives={"binding": True, "embedsignature": True},
    )


setup(ext_modules=_extensions(), cmdclass={"build_ext": OptionalBuildExt})
