"""Which hot-path modules run compiled, and a guard against stale compiled modules.

The install compiles the modules run at 200 Hz (setup.py's ``COMPILED``) with Cython from the same
``.py`` sources (plus a typing ``.pxd`` beside some) and records, in ``_compiled.json``, the
SHA-256 of each source (and its ``.pxd``) it compiled. A
compiled module is used only while its source is unchanged: after an edit (or a checkout) the
Python source is imported instead, with one warning naming the modules and how to rebuild
(``pip install -e .``). ``PURE_COURSES_PURE_PYTHON=1`` runs everything from the sources (for
comparisons and debugging); a comma-separated list of module names
(``PURE_COURSES_PURE_PYTHON=pure_courses.scoring,pure_courses.policies.route``) runs only those
from their sources, plus any compiled module whose ``.pxd`` cimports one of them. At install, the
same value keeps those modules from being compiled. The package behaves the same either way; only
the speed differs.
"""

from __future__ import annotations

import hashlib
import importlib.abc
import importlib.machinery
import importlib.util
import json
import os
import re
import sys
import warnings
from collections.abc import Iterable
from pathlib import Path

__all__ = [
    "ENV_PURE_PYTHON",
    "compiled_modules",
    "describe",
    "forced_source",
    "install_guard",
    "source_digest",
    "status",
]

ENV_PURE_PYTHON = "PURE_COURSES_PURE_PYTHON"
PACKAGE_DIR = Path(__file__).resolve().parent
MANIFEST = "_compiled.json"


def _module_name(package_dir: Path, so: Path) -> str:
    rel = so.relative_to(package_dir.parent)
    stem = rel.name.split(".", 1)[0]
    return ".".join((*rel.parent.parts, stem))


def forced_source(value: str | None = None) -> bool | frozenset[str]:
    """What ``PURE_COURSES_PURE_PYTHON`` (or ``value``) asks to run from source: ``True`` for
    every module (``1``), ``False`` for none (unset, empty or ``0``), else the set of module
    names in its comma-separated list."""
    if value is None:
        value = os.environ.get(ENV_PURE_PYTHON, "")
    value = value.strip()
    if value in ("", "0"):
        return False
    if value == "1":
        return True
    return frozenset(name.strip() for name in value.split(",") if name.strip())


def status(
    package_dir: Path = PACKAGE_DIR, force_source: bool | Iterable[str] | None = None
) -> dict[str, str]:
    """For every compiled module found under ``package_dir``: ``"compiled"`` when it will be
    used, else why its source is used instead (``"source: stale"``, ``"source: not in
    manifest"``, ``"source: PURE_COURSES_PURE_PYTHON=1"``, ``"source: named in
    PURE_COURSES_PURE_PYTHON"``, ``"source: needs M compiled"`` when its ``.pxd`` cimports a
    module ``M`` that runs from source). ``force_source`` defaults to :func:`forced_source`; a
    set of names forces only those."""
    if force_source is None:
        force_source = forced_source()
    named = frozenset() if isinstance(force_source, bool) else frozenset(force_source)
    suffixes = tuple(importlib.machinery.EXTENSION_SUFFIXES)
    found = sorted(p for p in package_dir.rglob("*.so") if p.name.endswith(suffixes))
    if not found:
        return {}
    try:
        manifest = json.loads((package_dir / MANIFEST).read_text())
    except (OSError, ValueError):
        manifest = {}
    out = {}
    for so in found:
        name = _module_name(package_dir, so)
        source = so.parent / (so.name.split(".", 1)[0] + ".py")
        if force_source is True:
            out[name] = f"source: {ENV_PURE_PYTHON}=1"
        elif name in named:
            out[name] = f"source: named in {ENV_PURE_PYTHON}"
        elif name not in manifest:
            out[name] = "source: not in manifest"
        elif not source.exists():
            out[name] = "compiled"
        elif source_digest(source) != manifest[name]:
            out[name] = "source: stale"
        else:
            out[name] = "compiled"
    # A compiled module built against another's C layout (its .pxd cimports it) can run only
    # with that one compiled too.
    needs = {name: _cimports(package_dir, name) for name in out}
    changed = True
    while changed:
        changed = False
        for name, deps in needs.items():
            bad = [d for d in deps if out.get(d) != "compiled"]
            if out[name] == "compiled" and bad:
                out[name] = f"source: needs {bad[0]} compiled"
                changed = True
    return out


def _cimports(package_dir: Path, name: str) -> list[str]:
    pxd = package_dir.parent.joinpath(*name.split(".")).with_suffix(".pxd")
    if not pxd.exists():
        return []
    return re.findall(r"^from\s+(\S+)\s+cimport\b", pxd.read_text(), flags=re.MULTILINE)


def source_digest(source: Path) -> str:
    """SHA-256 of a module's source and, if it has one, its typing ``.pxd`` (as setup.py)."""
    pxd = source.with_suffix(".pxd")
    data = source.read_bytes() + (pxd.read_bytes() if pxd.exists() else b"")
    return hashlib.sha256(data).hexdigest()


def compiled_modules() -> list[str]:
    """The modules that run compiled in this process."""
    return [name for name, how in _STATUS.items() if how == "compiled"]


def describe() -> str:
    """How this process runs the hot path, as decided at import: ``"12 compiled modules"``,
    ``"11 of 12 modules compiled, the others run from source"`` or ``"pure Python"``."""
    compiled = len(compiled_modules())
    if compiled and compiled == len(_STATUS):
        return f"{compiled} compiled modules"
    if compiled:
        return f"{compiled} of {len(_STATUS)} modules compiled, the others run from source"
    return "pure Python"


class _SourceFirst(importlib.abc.MetaPathFinder):
    """Import the ``.py`` source of the listed modules instead of their compiled module."""

    def __init__(self, names: set[str]):
        self.names = names

    def find_spec(self, fullname, path=None, target=None):
        if fullname not in self.names:
            return None
        tail = fullname.rsplit(".", 1)[-1]
        for entry in path or ():
            source = Path(entry) / f"{tail}.py"
            if source.exists():
                return importlib.util.spec_from_file_location(fullname, source)
        return None


_STATUS: dict[str, str] = {}


def install_guard() -> None:
    """Decide once per process which compiled modules are used (see the module docstring)."""
    global _STATUS
    if _STATUS or any(isinstance(f, _SourceFirst) for f in sys.meta_path):
        return
    _STATUS = status()
    use_source = {name for name, how in _STATUS.items() if how != "compiled"}
    if use_source:
        sys.meta_path.insert(0, _SourceFirst(use_source))
    forced = forced_source()
    unknown = sorted(forced - set(_STATUS)) if _STATUS and not isinstance(forced, bool) else []
    if unknown:
        warnings.warn_explicit(
            f"{ENV_PURE_PYTHON}: {', '.join(unknown)}: not among the compiled modules "
            f"({', '.join(sorted(_STATUS))})",
            RuntimeWarning,
            filename="pure-courses",
            lineno=0,
        )
    stale = sorted(name for name, how in _STATUS.items() if how.startswith("source: stale"))
    if stale:
        warnings.warn_explicit(  # one line: no source line is shown for this "file"
            f"compiled {', '.join(stale)} built from older sources; running the Python sources "
            "instead (slower). Rebuild: pip install -e .",
            RuntimeWarning,
            filename="pure-courses",
            lineno=0,
        )
