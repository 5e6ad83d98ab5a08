"""The compiled hot path: used only while fresh, and it simulates exactly what the sources do."""

from __future__ import annotations

import hashlib
import importlib.machinery
import json
import os
import subprocess
import sys

import pytest

from pure_courses import _speedups

SUFFIX = importlib.machinery.EXTENSION_SUFFIXES[0]


def _package(tmp_path, source: str = "x = 1\n"):
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "sub" / "mod.py").write_text(source)
    (pkg / "sub" / f"mod{SUFFIX}").write_bytes(b"")  # only its name matters to status()
    digest = hashlib.sha256(source.encode()).hexdigest()
    (pkg / "_compiled.json").write_text(json.dumps({"pkg.sub.mod": digest}))
    return pkg


def test_status_uses_a_compiled_module_only_while_its_source_is_unchanged(tmp_path):
    pkg = _package(tmp_path)
    assert _speedups.status(pkg, force_source=False) == {"pkg.sub.mod": "compiled"}
    (pkg / "sub" / "mod.py").write_text("x = 2\n")
    assert _speedups.status(pkg, force_source=False) == {"pkg.sub.mod": "source: stale"}


def test_a_changed_pxd_also_makes_a_compiled_module_stale(tmp_path):
    pkg = _package(tmp_path)
    (pkg / "sub" / "mod.pxd").write_text("cdef class A:\n    cdef public double x\n")
    assert _speedups.status(pkg, force_source=False) == {"pkg.sub.mod": "source: stale"}
    manifest = {"pkg.sub.mod": _speedups.source_digest(pkg / "sub" / "mod.py")}
    (pkg / "_compiled.json").write_text(json.dumps(manifest))
    assert _speedups.status(pkg, force_source=False) == {"pkg.sub.mod": "compiled"}


def test_a_module_built_against_a_stale_one_runs_from_source_too(tmp_path):
    pkg = _package(tmp_path)
    (pkg / "user.py").write_text("y = 1\n")
    (pkg / "user.pxd").write_text("from pkg.sub.mod cimport A\n")
    (pkg / f"user{SUFFIX}").write_bytes(b"")
    manifest = json.loads((pkg / "_compiled.json").read_text())
    manifest["pkg.user"] = _speedups.source_digest(pkg / "user.py")
    (pkg / "_compiled.json").write_text(json.dumps(manifest))
    assert _speedups.status(pkg, force_source=False)["pkg.user"] == "compiled"
    (pkg / "sub" / "mod.py").write_text("x = 3\n")
    assert _speedups.status(pkg, force_source=False) == {
        "pkg.sub.mod": "source: stale",
        "pkg.user": "source: needs pkg.sub.mod compiled",
    }


def test_status_without_manifest_or_when_forced_uses_the_sources(tmp_path):
    pkg = _package(tmp_path)
    assert _speedups.status(pkg, force_source=True) == {
        "pkg.sub.mod": "source: PURE_COURSES_PURE_PYTHON=1"
    }
    (pkg / "_compiled.json").unlink()
    assert _speedups.status(pkg, force_source=False) == {"pkg.sub.mod": "source: not in manifest"}


def test_the_switch_is_off_all_or_a_list_of_module_names():
    assert _speedups.forced_source("") is False
    assert _speedups.forced_source("0") is False
    assert _speedups.forced_source("1") is True
    assert _speedups.forced_source(" pure_courses.world, pure_courses.scoring ,") == {
        "pure_courses.world",
        "pure_courses.scoring",
    }


def test_a_listed_module_and_those_built_against_it_run_from_source(tmp_path):
    pkg = _package(tmp_path)
    manifest = json.loads((pkg / "_compiled.json").read_text())
    for name, pxd in (("user", "from pkg.sub.mod cimport A\n"), ("other", None)):
        (pkg / f"{name}.py").write_text(f"{name} = 1\n")
        if pxd:
            (pkg / f"{name}.pxd").write_text(pxd)
        (pkg / f"{name}{SUFFIX}").write_bytes(b"")
        manifest[f"pkg.{name}"] = _speedups.source_digest(pkg / f"{name}.py")
    (pkg / "_compiled.json").write_text(json.dumps(manifest))
    assert _speedups.status(pkg, force_source={"pkg.sub.mod"}) == {
        "pkg.other": "compiled",
        "pkg.sub.mod": "source: named in PURE_COURSES_PURE_PYTHON",
        "pkg.user": "source: needs pkg.sub.mod compiled",
    }
    assert _speedups.status(pkg, force_source={"pkg.other"}) == {
        "pkg.other": "source: named in PURE_COURSES_PURE_PYTHON",
        "pkg.sub.mod": "compiled",
        "pkg.user": "compiled",
    }


def test_no_compiled_modules_means_an_empty_status(tmp_path):
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "a.py").write_text("")
    assert _speedups.status(tmp_path / "pkg", force_source=False) == {}


_RUN = r"""
import hashlib, json, sys
import pure_courses.loop.sim as sim_module
from pure_courses import _speedups
from pure_courses.runner import build_simulation
from pure_courses.course import load_course
from pure_courses.paths import courses_dir
from pure_courses.body import nominal_profile

class Digest:
    def __init__(self):
        self.h = hashlib.sha256()
    def on_frame(self, f):
        self.h.update(repr((f.t, f.x, f.y, f.psi, f.plane_f, f.plane_l, f.tau, f.motors,
                            f.tau_p, f.target, f.f_wall, f.events)).encode())

course = load_course(courses_dir() / (sys.argv[1] + ".yaml"))
sim = build_simulation(course, nominal_profile(), "hacs3", None, 3, "scripted")
d = Digest()
sim.add_observer(d)
r = sim.run()
print(json.dumps({"file": sim_module.__file__, "compiled": _speedups.compiled_modules(),
                  "reason": r.reason, "steps": r.steps, "x": r.x, "y": r.y,
                  "frames": d.h.hexdigest()}))
"""


def _run(course: str, pure: bool) -> dict:
    env = dict(os.environ)
    env.pop(_speedups.ENV_PURE_PYTHON, None)
    if pure:
        env[_speedups.ENV_PURE_PYTHON] = "1"
    out = subprocess.run(
        [sys.executable, "-c", _RUN, course],
        env=env,
        capture_output=True,
        text=True,
        check=True,
        timeout=300,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.slow
@pytest.mark.parametrize("course", ["braking", "turn-left-0.6"])
def test_compiled_and_source_runs_give_identical_frames(course):
    if not (_speedups.PACKAGE_DIR / _speedups.MANIFEST).exists():
        pytest.skip("this install compiled nothing (no C compiler, or PURE_COURSES_NO_COMPILE=1)")
    compiled = _run(course, pure=False)
    source = _run(course, pure=True)
    # The install's compiled modules are really the ones running, and forcing the sources works.
    assert "pure_courses.loop.sim" in compiled["compiled"]
    assert compiled["file"].endswith(SUFFIX)
    assert source["compiled"] == [] and source["file"].endswith("loop/sim.py")
    # Bit for bit the same run: every frame, the end, the place.
    assert compiled == {**source, "file": compiled["file"], "compiled": compiled["compiled"]}
    assert compiled["reason"] in ("goal", "stopped")


_WHICH = r"""
import json, warnings
warnings.simplefilter("always")
with warnings.catch_warnings(record=True) as caught:
    from pure_courses import _speedups
import pure_courses.loop.sim, pure_courses.model.planar, pure_courses.scoring
print(json.dumps({"compiled": _speedups.compiled_modules(), "how": _speedups.describe(),
                  "warnings": [str(w.message) for w in caught],
                  "files": {m: __import__(m, fromlist=["x"]).__file__
                            for m in ("pure_courses.loop.sim", "pure_courses.model.planar",
                                      "pure_courses.scoring")}}))
"""


@pytest.mark.slow
def test_a_listed_module_runs_from_its_source_and_the_others_compiled():
    if not (_speedups.PACKAGE_DIR / _speedups.MANIFEST).exists():
        pytest.skip("this install compiled nothing (no C compiler, or PURE_COURSES_NO_COMPILE=1)")
    env = {**os.environ, _speedups.ENV_PURE_PYTHON: "pure_courses.scoring,pure_courses.nowhere"}
    out = subprocess.run(
        [sys.executable, "-c", _WHICH], env=env, capture_output=True, text=True, check=True
    )
    got = json.loads(out.stdout.strip().splitlines()[-1])
    assert got["files"]["pure_courses.scoring"].endswith("pure_courses/scoring.py")
    assert got["files"]["pure_courses.loop.sim"].endswith(SUFFIX)
    assert got["files"]["pure_courses.model.planar"].endswith(SUFFIX)
    assert "pure_courses.scoring" not in got["compiled"]
    assert "pure_courses.loop.sim" in got["compiled"]
    assert got["how"].startswith(f"{len(got['compiled'])} of ")
    assert got["how"].endswith(" modules compiled, the others run from source")
    # A misspelt name is said, not silently ignored.
    assert any(
        w.startswith("PURE_COURSES_PURE_PYTHON: pure_courses.nowhere: not among the compiled")
        for w in got["warnings"]
    )


def _version(pure: bool) -> str:
    env = dict(os.environ)
    env.pop(_speedups.ENV_PURE_PYTHON, None)
    if pure:
        env[_speedups.ENV_PURE_PYTHON] = "1"
    out = subprocess.run(
        [sys.executable, "-m", "pure_courses.cli", "--version"],
        env=env,
        capture_output=True,
        text=True,
        check=True,
        timeout=120,
    )
    return out.stdout.strip()


@pytest.mark.slow
def test_version_says_how_the_process_runs_the_hot_path():
    forced = _version(pure=True)
    assert forced.startswith("pure-courses ") and forced.endswith("(hot path: pure Python)")
    if (_speedups.PACKAGE_DIR / _speedups.MANIFEST).exists():
        assert _version(pure=False).endswith(f"(hot path: {_speedups.describe()})")
        assert "compiled" in _version(pure=False)
