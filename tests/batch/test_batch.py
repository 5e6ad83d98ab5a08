"""Batch scoring (SPEC §12): determinism across workers, resume after interrupt, error rows, Ray."""

import csv
import importlib.util
import os
import signal
import subprocess
import sys
import time

import pytest

from pure_courses.batch import derive_seed, expand, load_batch_spec, parse_sweep, spec_from_options
from pure_courses.errors import ConfigError, PureCoursesError

from .conftest import cli


def rows(out_dir):
    with (out_dir / "results.csv").open(newline="") as fh:
        return sorted(csv.DictReader(fh), key=lambda r: r["key"])


@pytest.mark.slow
def test_spec_expansion_and_seeds(batch_dir):
    spec = load_batch_spec(batch_dir / "spec.yaml")
    runs = expand(spec)
    assert len(runs) == 2 * 2 * 3
    assert len({r.key for r in runs}) == len(runs)
    # Seeds come from the parameters only: the same run in another spec has the same seed.
    other = spec_from_options([str(batch_dir / "courses" / "short-a.yaml")], None, ["hacs1"],
                              ["nu_p=0.5"], 1, str(batch_dir / "lean.yaml"))  # fmt: skip
    (same,) = [r for r in runs if r.key == expand(other)[0].key]
    assert (
        same.seed == expand(other)[0].seed == derive_seed(same.key.rsplit("|", 1)[0] + "|seed=0", 0)
    )
    assert parse_sweep("nu_p=0:1:0.25") == ("nu_p", (0.0, 0.25, 0.5, 0.75, 1.0))


@pytest.mark.slow
def test_bad_specs_give_one_line_errors(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("courses: [x.yaml]\nschemes: {hacs9: {}}\n")
    with pytest.raises(ConfigError, match="unknown scheme 'hacs9'"):
        load_batch_spec(bad)
    bad.write_text("course: [x.yaml]\n")
    with pytest.raises(ConfigError, match="did you mean 'courses'"):
        load_batch_spec(bad)
    with pytest.raises(PureCoursesError, match=r"\[0, 1\]"):
        parse_sweep("nu=0:2:0.5")
    proc = cli("batch", str(bad), cwd=tmp_path, check=False)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and len(proc.stderr.strip().splitlines()) == 1


@pytest.mark.slow
def test_jobs_1_and_2_give_identical_rows(batch_dir):
    cli("batch", "spec.yaml", "--jobs", "1", "--out", "one", "--no-progress", cwd=batch_dir)
    cli("batch", "spec.yaml", "--jobs", "2", "--out", "two", "--no-progress", cwd=batch_dir)
    a, b = rows(batch_dir / "one"), rows(batch_dir / "two")
    assert len(a) == 12
    assert a == b
    assert all(r["status"] == "ok" for r in a)
    # The runs differ from each other (sensitivities matter), so equality is not trivial.
    assert len({r["path_length_m"] for r in a}) > 6
    assert (batch_dir / "one" / "results.parquet").exists()
    assert (batch_dir / "one" / "scores.png").stat().st_size > 1000
    import pyarrow.parquet as pq

    table = pq.read_table(batch_dir / "one" / "results.parquet")
    assert table.num_rows == 12 and table.schema.field("score").type.to_pandas_dtype() is not object


@pytest.mark.slow
def test_interrupt_then_resume_equals_uninterrupted(batch_dir):
    # 72 runs: long enough that the interrupt lands in the middle even on a fast machine.
    spec = batch_dir / "spec.yaml"
    spec.write_text(spec.read_text().replace("seeds: 1", "seeds: 6"))
    cli("batch", "spec.yaml", "--jobs", "1", "--out", "full", "--no-progress", cwd=batch_dir)
    env = dict(os.environ)
    proc = subprocess.Popen(
        [sys.executable, "-m", "pure_courses.cli", "batch", "spec.yaml", "--jobs", "2", "--out", "part", "--no-progress"],
        cwd=batch_dir, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
    )  # fmt: skip
    csv_path = batch_dir / "part" / "results.csv"
    deadline = time.time() + 120
    while time.time() < deadline:
        if csv_path.exists() and len(csv_path.read_text().splitlines()) >= 1 + 3:
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    partial = rows(batch_dir / "part")
    assert 3 <= len(partial) < 72, "interrupt came too late to test resuming"
    cli(
        "batch",
        "spec.yaml",
        "--jobs",
        "2",
        "--out",
        "part",
        "--resume",
        "--no-progress",
        cwd=batch_dir,
    )
    resumed = rows(batch_dir / "part")
    assert [r["key"] for r in resumed] == sorted({r["key"] for r in resumed})  # no duplicates
    assert resumed == rows(batch_dir / "full")


@pytest.mark.slow
def test_a_failing_run_is_an_error_row_and_the_rest_complete(batch_dir):
    (batch_dir / "courses" / "broken.yaml").write_text("name: broken\narena: {min: [0, 0]}\n")
    proc = cli(
        "batch",
        "spec.yaml",
        "--jobs",
        "2",
        "--out",
        "err",
        "--no-progress",
        cwd=batch_dir,
        check=False,
    )
    assert proc.returncode == 1  # some runs failed
    r = rows(batch_dir / "err")
    errors = [x for x in r if x["status"] == "error"]
    assert len(r) == 18 and len(errors) == 6
    assert all(x["course"] == "broken" for x in errors)
    assert all("broken.yaml: " in x["error"] and "ConfigError" in x["error"] for x in errors)
    assert all(x["status"] == "ok" for x in r if x["course"] != "broken")


@pytest.mark.skipif(importlib.util.find_spec("ray") is None, reason="ray is not installed")
@pytest.mark.slow
def test_ray_executor_gives_the_same_rows_as_local(batch_dir):
    cli("batch", "spec.yaml", "--jobs", "2", "--out", "local", "--no-progress", cwd=batch_dir)
    proc = cli("batch", "spec.yaml", "--jobs", "2", "--executor", "ray", "--out", "ray",
               "--no-progress", cwd=batch_dir, timeout=600)  # fmt: skip
    assert rows(batch_dir / "ray") == rows(batch_dir / "local")
    from pure_courses.cli.batch import _private_netns_prefix

    if _private_netns_prefix() is not None:  # root with unshare: nothing listens beyond loopback
        assert "private network namespace" in proc.stderr


@pytest.mark.slow
def test_rerun_dir_saves_one_recording_per_run(batch_dir, rerun_cli_env):
    cli("batch", "spec.yaml", "--jobs", "2", "--out", "rec", "--rerun-dir", "rrd", "--no-progress",
        cwd=batch_dir)  # fmt: skip
    files = sorted((batch_dir / "rrd").glob("*.rrd"))
    keys = [r["key"] for r in rows(batch_dir / "rec")]
    assert len(files) == len(keys) == 12
    assert all(f.stat().st_size > 10_000 for f in files)
    rerun_bin = os.path.join(os.path.dirname(sys.executable), "rerun")
    if not os.path.exists(rerun_bin):  # a venv on the system's site-packages: the system's
        import shutil

        rerun_bin = shutil.which("rerun") or rerun_bin
    check = subprocess.run([rerun_bin, "rrd", "verify", str(files[0])], capture_output=True,
                           text=True, timeout=120, env=rerun_cli_env)  # fmt: skip
    assert check.returncode == 0, check.stderr
