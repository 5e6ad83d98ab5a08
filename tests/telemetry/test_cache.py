"""A recording needs no ``import rerun``: the descriptors are written out, the blueprint and the
static course come from the cache on disk (built through the SDK's classes the first time), and
what the file holds is the same either way."""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
import textwrap

import numpy as np
import pyarrow as pa
import pytest
import rerun as rr

from pure_courses.telemetry import columns as C
from pure_courses.telemetry import prebuilt
from pure_courses.telemetry.blueprint import make_blueprint

from .conftest import braking_simulation, read_rrd
from .test_prebuilt import _blank_ids, _blueprint_rows


def _sdk_descriptors(archetype) -> dict:
    return {c.component_descriptor().component: c.component_descriptor() for c in archetype}


def test_written_out_descriptors_and_types_are_the_sdks():
    o = [[0.0, 0.0, 0.0]]
    sdk = {
        **_sdk_descriptors(rr.Scalars.columns(scalars=[0.0])),
        **_sdk_descriptors(rr.Ellipsoids3D.columns(centers=o, colors=[(1, 2, 3)])),
        **_sdk_descriptors(rr.Boxes3D.columns(centers=o)),
        **_sdk_descriptors(rr.Arrows3D.columns(origins=o, vectors=o)),
        **_sdk_descriptors(rr.LineStrips3D.columns(strips=[o], colors=[(1, 2, 3)], radii=[0.1])),
        **_sdk_descriptors(rr.Points3D.columns(positions=o, colors=[(1, 2, 3)], labels=["x"])),
        **_sdk_descriptors(rr.TextLog.columns(text=["x"], level=["INFO"])),
    }
    for b in rr.TextDocument("x", media_type="text/markdown").as_component_batches():
        sdk[b.component_descriptor().component] = b.component_descriptor()
    ours = [
        C.SCALARS, C.ELLIPSOID_CENTERS, C.ELLIPSOID_COLORS, C.BOX_CENTERS, C.ARROW_ORIGINS,
        C.ARROW_VECTORS, C.STRIPS, C.STRIP_COLORS, C.STRIP_RADII, C.POINT_POSITIONS,
        C.POINT_COLORS, C.POINT_LABELS, C.TEXT, C.LEVEL, C.DOCUMENT_TEXT, C.DOCUMENT_MEDIA_TYPE,
    ]  # fmt: skip
    for d in ours:
        s = sdk[d.component]
        assert (d.archetype, d.component_type) == (s.archetype, s.component_type), d.component
        assert d == s
    vec3, strip = (pa.field(t).type for t in (C.VEC3_TYPE, C.STRIP_TYPE))  # nanoarrow's types
    assert vec3 == rr.components.Translation3DBatch(o).as_arrow_array().type
    assert strip == rr.components.LineStrip3DBatch([o]).as_arrow_array().type
    # and what the builders make is what the SDK's batches hold
    p = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    assert pa.array(C.vec3(p)) == rr.components.Translation3DBatch(p).as_arrow_array()
    strip_rows = pa.array(C.strips(p, [(0, 2)]))
    assert strip_rows.flatten() == rr.components.LineStrip3DBatch([p]).as_arrow_array()
    assert pa.array(C.color_values([(1, 2, 3), (4, 5, 6, 7)])) == (
        rr.components.ColorBatch([(1, 2, 3), (4, 5, 6, 7)]).as_arrow_array()
    )
    assert pa.array(C.floats([0.5])) == rr.components.RadiusBatch([0.5]).as_arrow_array()
    assert pa.array(C.strings(["a", "é"])) == rr.components.TextBatch(["a", "é"]).as_arrow_array()
    assert pa.array(C.scalars(np.array([[1.0, 2.0]]))).type == pa.list_(pa.float64())
    assert pa.array(C.times([5])).type == pa.duration("ns")


_RECORD = textwrap.dedent(
    """
    import sys
    from pure_courses.telemetry import attach_rerun
    from tests.telemetry.conftest import braking_simulation

    sim = braking_simulation()
    attach_rerun(sim, sys.argv[1])
    sim.run()
    print("rerun imported" if "rerun" in sys.modules else "rerun not imported")
    print("pyarrow imported" if "pyarrow" in sys.modules else "pyarrow not imported")
    """
)


def _record(path, cache) -> str:
    """Record the braking run to ``path`` in a new process with the cache at ``cache``."""
    env = {**os.environ, prebuilt.CACHE_ENV: str(cache)}
    root = os.path.dirname(os.path.dirname(os.path.dirname(__file__)))
    out = subprocess.run(
        [sys.executable, "-c", _RECORD, str(path)],
        env=env,
        cwd=root,
        capture_output=True,
        text=True,
        check=True,
        timeout=120,
    )
    return out.stdout.strip()


def _same_recording(a, b, built_again: bool = False) -> None:
    ra, rb = read_rrd(a), read_rrd(b)
    for r in (ra, rb):
        r.static.pop("/__properties")  # the start time
    assert ra.static == rb.static
    assert ra.temporal == rb.temporal
    if built_again:  # new view and container ids
        assert _blank_ids(_blueprint_rows(a)) == _blank_ids(_blueprint_rows(b))
    else:
        assert _blueprint_rows(a) == _blueprint_rows(b)


def test_a_process_with_the_cache_never_imports_rerun_or_pyarrow(tmp_path):
    cache = tmp_path / "cache"
    assert _record(tmp_path / "cold.rrd", cache).split("\n")[0] == "rerun imported"  # built, kept
    files = sorted(p.name for p in (cache / "rerun").iterdir())
    assert [f.split("-")[0] for f in files] == ["blueprint", "course"]
    assert _record(tmp_path / "warm.rrd", cache).split("\n") == [
        "rerun not imported",
        "pyarrow not imported",  # the arrays are nanoarrow's
    ]
    _same_recording(tmp_path / "cold.rrd", tmp_path / "warm.rrd")
    # ... and its blueprint is the SDK's own
    sdk = tmp_path / "sdk.rrd"
    rec = rr.RecordingStream("pure-courses")
    rec.save(sdk, default_blueprint=make_blueprint(braking_simulation().course))
    rec.flush()
    rec.disconnect()
    assert _blank_ids(_blueprint_rows(tmp_path / "warm.rrd")) == _blank_ids(_blueprint_rows(sdk))


@pytest.fixture
def fresh(monkeypatch, tmp_path):
    """This process's cache at an empty directory, nothing kept in memory."""
    monkeypatch.setenv(prebuilt.CACHE_ENV, str(tmp_path / "cache"))
    prebuilt.forget()
    yield tmp_path / "cache" / "rerun"
    prebuilt.forget()


def _static(tmp_path, name):
    from pure_courses.telemetry import attach_rerun

    sim = braking_simulation()
    attach_rerun(sim, str(tmp_path / name))
    sim.run()
    prebuilt.forget()  # the next recording reads the disk again
    return tmp_path / name


def test_a_damaged_or_stale_file_is_built_again(fresh, tmp_path):
    good = _static(tmp_path, "good.rrd")
    files = sorted(fresh.iterdir())
    assert len(files) == 2
    blueprint, course = files
    blueprint.write_bytes(blueprint.read_bytes()[:100])  # cut short
    course.write_bytes(b"not arrow at all")
    _same_recording(good, _static(tmp_path, "rebuilt.rrd"), built_again=True)
    assert sorted(fresh.iterdir()) == files  # replaced in place, no temporary files left
    for f in files:  # readable again, under their own key only
        key = pa.ipc.open_stream(f).schema.metadata[b"key"].decode()
        assert prebuilt._read(f, key) and prebuilt._read(f, "another key") is None


def test_a_cache_that_cannot_be_written_is_only_not_used(monkeypatch, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("a file where the cache directory would be")
    monkeypatch.setenv(prebuilt.CACHE_ENV, str(blocker))
    prebuilt.forget()
    path = _static(tmp_path, "run.rrd")
    assert read_rrd(path).static  # recorded all the same


def test_the_key_follows_what_the_content_depends_on():
    sim = braking_simulation()
    course, r = sim.course, 0.3
    keys = {
        prebuilt._key("course", course, r, ("nu_p",)),
        prebuilt._key("course", course, r + 0.01, ("nu_p",)),
        prebuilt._key("course", course, r, ("nu_i", "nu_p")),
        prebuilt._key("course", dataclasses.replace(course, name="other"), r, ("nu_p",)),
        prebuilt._key("blueprint", course),
    }
    assert len(keys) == 5
    assert prebuilt._key("course", course, r, ("nu_p",)) == prebuilt._key(
        "course", braking_simulation().course, r, ("nu_p",)
    )


def test_no_home_directory_means_no_cache(monkeypatch, tmp_path):
    from pathlib import Path

    def no_home() -> Path:
        raise RuntimeError("Could not determine home directory.")

    monkeypatch.delenv(prebuilt.CACHE_ENV, raising=False)
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
    monkeypatch.setattr(Path, "home", staticmethod(no_home))
    prebuilt.forget()
    assert read_rrd(_static(tmp_path, "run.rrd")).static  # recorded all the same


def test_the_sdk_version_property_is_the_installed_packages():
    from importlib import metadata

    from pure_courses.telemetry.properties import _rerun_version

    assert _rerun_version() == metadata.version("rerun-sdk") == rr.__version__


def test_files_no_process_used_for_long_are_pruned(fresh, tmp_path):
    import time

    fresh.mkdir(parents=True)
    stale, recent = fresh / "course-old.arrow", fresh / "course-recent.arrow"
    for f in (stale, recent):
        f.write_bytes(b"an old course's content")
    long_ago = time.time() - (prebuilt.KEEP_DAYS + 1) * 86400.0
    os.utime(stale, (long_ago, long_ago))
    _static(tmp_path, "run.rrd")  # writes this course's files, and prunes
    names = {f.name for f in fresh.iterdir()}
    assert "course-old.arrow" not in names and "course-recent.arrow" in names
    ours = [f for f in fresh.iterdir() if f.name != "course-recent.arrow"]
    assert len(ours) == 2
    for f in ours:  # a read keeps a file young
        os.utime(f, (long_ago, long_ago))
    _static(tmp_path, "again.rrd")
    assert all(f.stat().st_mtime > long_ago + 86400 for f in ours)
