"""A hypothesis fuzz suite over CLI values (issue 21, classes 3, 5 and 8): every generated
command ends with exit code 0 or 2, never a traceback; a refusal is one line on stderr; no
example takes over 10 s or grows the process by 1 GB; and what is accepted is valid (the
oracle: the batch's size, its values in [0, 1], the cap, the output places).

Set ``PURE_COURSES_FUZZ_TALLY=FILE`` to append one JSON line per example (the counts in
RELIABILITY.md come from it)."""

from __future__ import annotations

import json
import math
import os
import resource
import shutil
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pure_courses.batch import MAX_JOBS, MAX_RUNS, MAX_RUNS_LIMIT, spec_from_options
from pure_courses.cli import main
from pure_courses.errors import PureCoursesError

from .test_outputs import COURSE

SETTINGS = settings(
    deadline=10_000,  # [ms] an example over 10 s is a hang
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
    derandomize=True,
)
_GB_KB = 1024 * 1024  # ru_maxrss is in KiB on Linux


def _tally(suite: str, outcome: str) -> None:
    path = os.environ.get("PURE_COURSES_FUZZ_TALLY")
    if path:
        with open(path, "a") as fh:
            fh.write(json.dumps({"suite": suite, "outcome": outcome}) + "\n")


def _call(capsys, argv, suite, passes=()):
    """Run the CLI in this process: (exit code, stderr); a traceback or a big allocation fails.
    ``passes``: exceptions of the test's own (raised by a stub) that are let through."""
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse inside a subparser (main already maps most of these)
        code = exc.code
    except passes:
        raise
    except BaseException:
        _tally(suite, "traceback")
        raise
    err = capsys.readouterr().err
    grown = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before
    assert grown < _GB_KB, f"{argv}: the process grew by {grown / _GB_KB:.1f} GB"
    assert code in (0, 2), (argv, code, err)
    if code == 2:
        lines = err.strip().splitlines()
        assert len(lines) == 1, (argv, err)
        assert "Traceback" not in err and "\x1b" not in err
    _tally(suite, f"clean, exit {code}")
    return code, err


_NUMBER_TEXT = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.floats(min_value=0, max_value=1).map(repr),
    st.sampled_from(
        ["0", "1", "0.5", "1e-9", "1e-300", "5e-324", "1e300", "inf", "-inf", "nan", "", "x"]
    ),
    st.integers(-(10**25), 10**25).map(str),
)
_SWEEP = st.one_of(
    st.builds(
        lambda n, a, b, c: f"{n}={a}:{b}:{c}",
        st.sampled_from(["nu_p", "nu_i", "nu", "nu_z", "bogus", ""]),
        _NUMBER_TEXT,
        _NUMBER_TEXT,
        _NUMBER_TEXT,
    ),
    st.builds(
        lambda n, vs: f"{n}={','.join(vs)}",
        st.sampled_from(["nu_p", "nu_i"]),
        st.lists(_NUMBER_TEXT, min_size=1, max_size=5),
    ),
    st.text(max_size=30),
)
_GOOD_SWEEP = st.builds(
    lambda n, a, span, step: f"{n}={a}:{min(1.0, a + span)}:{step}",
    st.sampled_from(["nu_p", "nu_i", "nu"]),
    st.floats(0, 1),
    st.floats(0, 1),
    st.floats(1e-4, 1),
)
_BIG_INT = st.one_of(
    st.integers(-5, 20), st.integers(-(10**20), 10**20), st.just(10**19), st.just(10**9)
)


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    root = tmp_path_factory.mktemp("fuzz")
    (root / "tiny.yaml").write_text(COURSE)
    (root / "afile").write_text("x")
    for ext in (".json", ".rec", ".rrd", ".png"):
        (root / f"dir{ext}").mkdir()  # a directory where a file is wanted
    return root


def _out_path(root: Path, kind: str, name: str) -> str:
    return {
        "fresh": str(root / "outs" / name),
        "under-file": str(root / "afile" / name),
        "dir": str(root),
        "empty": "",
        "long": str(root / ("x" * 300)),
        "proc": f"/proc/{name}",
    }[kind]


_NAMES = st.text(
    alphabet=st.characters(blacklist_characters="/\x00", blacklist_categories=("Cs",)),
    min_size=1,
    max_size=20,
).filter(lambda s: s not in (".", ".."))
_KINDS = st.sampled_from(["fresh", "under-file", "dir", "empty", "long", "proc"])


@settings(SETTINGS, max_examples=600)
@given(
    sweeps=st.lists(st.one_of(_SWEEP, _GOOD_SWEEP), max_size=2),
    seeds=st.one_of(st.integers(1, 50), _BIG_INT),
    jobs=st.one_of(st.none(), st.integers(1, 8), _BIG_INT),
    max_runs=st.one_of(st.none(), _BIG_INT, st.just(MAX_RUNS_LIMIT + 1)),
    scheme=st.sampled_from(["hacs1", "hacs3", "hics1", "baseline", "hacs1,hics1", "nope", ""]),
    out_kind=st.one_of(st.just("fresh"), _KINDS),
    out_name=_NAMES,
)
@pytest.mark.slow
def test_batch_values(capsys, world, sweeps, seeds, jobs, max_runs, scheme, out_kind, out_name):
    argv = ["batch", "--dry-run", "--courses", str(world / "tiny.yaml"), "--seeds", str(seeds)]
    argv += ["--schemes", scheme, "--out", _out_path(world, out_kind, out_name)]
    for s in sweeps:
        argv += [f"--sweep={s}"]
    if jobs is not None:
        argv += ["--jobs", str(jobs)]
    if max_runs is not None:
        argv += ["--max-runs", str(max_runs)]
    code, _err = _call(capsys, argv, "batch")
    if code != 0:
        return
    # Accepted: check it against an oracle, else it is a wrong acceptance.
    try:
        spec = spec_from_options(
            [str(world / "tiny.yaml")],
            None,
            [s.strip() for s in scheme.split(",")],
            sweeps,
            seeds,
        )
    except PureCoursesError:
        _tally("batch", "wrong acceptance")
        raise AssertionError(f"{argv}: accepted by the CLI, refused by the library") from None
    values = [v for grid in spec.schemes.values() for vs in grid.values() for v in vs]
    n = math.prod(len(vs) for grid in spec.schemes.values() for vs in grid.values())
    cap = MAX_RUNS if max_runs is None else max_runs
    ok = (
        all(math.isfinite(v) and 0 <= v <= 1 for v in values)
        and seeds >= 1
        and (jobs is None or 1 <= jobs <= MAX_JOBS)
        and 1 <= cap <= MAX_RUNS_LIMIT
        and seeds * max(1, n) <= cap
        and out_kind in ("fresh", "dir")  # an existing directory is a fine --out
    )
    if not ok:
        _tally("batch", "wrong acceptance")
    assert ok, f"{argv}: accepted"


@settings(SETTINGS, max_examples=300)
@given(
    option=st.sampled_from(["--json", "--record", "--rerun", "--snapshot"]),
    kind=_KINDS,
    name=_NAMES,
)
@pytest.mark.slow
def test_run_output_paths(capsys, world, monkeypatch, option, kind, name):
    import pure_courses.runner as runner

    class Stop(Exception):
        pass

    def refuse(*a, **k):  # the outputs were accepted: stop before riding (speed)
        raise Stop

    monkeypatch.setattr(runner, "build_simulation", refuse)
    ext = {"--json": ".json", "--record": ".rec", "--rerun": ".rrd", "--snapshot": ".png"}[option]
    path = _out_path(world, kind, name)
    value = {"empty": "", "dir": str(world / f"dir{ext}")}.get(kind, path + ext)
    if option == "--snapshot":
        value = f"t=end:{value}"
    argv = ["run", str(world / "tiny.yaml"), option, value, "--quiet"]
    try:
        code, _err = _call(capsys, argv, "run outputs", passes=(Stop,))
    except Stop:
        _tally("run outputs", "clean, accepted" if kind == "fresh" else "wrong acceptance")
        assert kind == "fresh", f"{argv}: accepted"
        return
    assert code == 2


@settings(SETTINGS, max_examples=60)
@given(
    nu=st.one_of(st.none(), st.floats(0, 1).map(repr), _NUMBER_TEXT),
    nu_p=st.one_of(st.none(), st.floats(0, 1).map(repr), _NUMBER_TEXT),
    scheme=st.sampled_from(["hacs3", "hacs1", "hics1", "baseline", "bogus"]),
    seed=st.integers(-(2**31), 2**31),
    with_json=st.booleans(),
)
@pytest.mark.slow
def test_run_values_ride_or_refuse(capsys, world, nu, nu_p, scheme, seed, with_json):
    tmp = tempfile.mkdtemp(prefix="fuzz-run-")
    try:
        argv = ["run", str(world / "tiny.yaml"), "--scheme", scheme, "--seed", str(seed), "--quiet"]
        if nu is not None:
            argv += [f"--nu={nu}"]
        if nu_p is not None:
            argv += [f"--nu-p={nu_p}"]
        if with_json:
            argv += ["--json", f"{tmp}/a/b/card.json"]
        code, _err = _call(capsys, argv, "run values")
        if code == 0 and with_json:

            def strict(name):
                raise AssertionError(f"{name} in the JSON")

            card = json.loads(Path(f"{tmp}/a/b/card.json").read_text(), parse_constant=strict)
            assert card["seed"] == seed
        if code == 0:
            for v in (nu, nu_p):
                if v is not None:
                    ok = math.isfinite(float(v)) and 0 <= float(v) <= 1
                    if not ok:
                        _tally("run values", "wrong acceptance")
                    assert ok
    finally:
        shutil.rmtree(tmp)


@settings(SETTINGS, max_examples=200)
@given(seconds=_NUMBER_TEXT)
@pytest.mark.slow
def test_max_seconds_values(seconds):
    import argparse

    from pure_courses.cli.practice import _positive_seconds

    try:
        value = _positive_seconds(seconds)
    except argparse.ArgumentTypeError as err:
        assert "\n" not in str(err)
        _tally("--max-seconds", "clean, refused")
        return
    ok = math.isfinite(value) and value > 0
    _tally("--max-seconds", "clean, accepted" if ok else "wrong acceptance")
    assert ok


@settings(SETTINGS, max_examples=20)
@given(kind=st.sampled_from(["dir", "missing", "empty-file", "under-file", "binary"]))
def test_replay_paths(capsys, world, kind):
    target = {
        "dir": str(world),
        "missing": str(world / "nope.rec"),
        "empty-file": str(world / "empty.rec"),
        "under-file": str(world / "afile" / "x.rec"),
        "binary": str(world / "bin.rec"),
    }[kind]
    (world / "empty.rec").write_bytes(b"")
    (world / "bin.rec").write_bytes(bytes(range(256)) * 4)
    code, _err = _call(capsys, ["replay", target, "--score"], "replay paths")
    assert code == 2
