"""Batch size and up-front checks (issue 21, class 5): a batch too big for its cap, riders,
policies and outputs are refused in one line with exit 2 before anything runs (not error rows
and exit 1); ``--max-runs`` is the explicit override."""

from __future__ import annotations

import resource

import pytest

from pure_courses.batch import MAX_RUNS, batch_size, load_batch_spec, parse_sweep
from pure_courses.cli import main
from pure_courses.errors import PureCoursesError


def _refused(capsys, argv, needle):
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and needle in err, err
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before < 200_000  # KiB
    return err


def test_a_spec_with_a_billion_seeds_is_refused_without_making_its_runs(batch_dir, capsys):
    spec = batch_dir / "spec.yaml"
    text = spec.read_text()
    spec.write_text(text.replace("seeds: 1", "seeds: 1000000000"))
    _refused(capsys, ["batch", str(spec), "--out", str(batch_dir / "o")], "seeds: must be")
    # within the spec's ranges, but 2 courses x (51 + 3) settings x 10,000 seeds
    grid = ", ".join(f"{i / 50:g}" for i in range(51))
    spec.write_text(
        text.replace("seeds: 1", "seeds: 10000").replace("nu_p: [0.2, 0.5, 0.8]", f"nu_p: [{grid}]")
    )
    assert batch_size(load_batch_spec(spec)) == 2 * 54 * 10**4
    err = _refused(capsys, ["batch", str(spec), "--out", str(batch_dir / "o")], "1,080,000")
    assert "at most 1,000,000 runs fit in one batch" in err
    assert not (batch_dir / "o").exists()


def test_max_runs_is_the_explicit_override(batch_dir, capsys):
    spec = str(batch_dir / "spec.yaml")
    out = str(batch_dir / "o")
    err = _refused(capsys, ["batch", spec, "--out", out, "--max-runs", "5"], "more than the cap")
    assert "give --max-runs 12 to run it anyway" in err
    assert main(["batch", spec, "--out", out, "--max-runs", "12", "--dry-run"]) == 0
    assert "batch: 12 runs" in capsys.readouterr().out
    spec_text = (batch_dir / "spec.yaml").read_text().replace("seeds: 1", f"seeds: {MAX_RUNS}")
    (batch_dir / "big.yaml").write_text(spec_text)
    _refused(capsys, ["batch", str(batch_dir / "big.yaml"), "--out", out], "cap of 10,000")
    for bad in ("0", "1000001", "99999999999999999999"):
        _refused(capsys, ["batch", spec, "--out", out, "--max-runs", bad], "--max-runs")


@pytest.mark.parametrize(
    ("sweep", "needle"),
    [
        ("nu_p=0:1:1e-9", "1,000,000,000 values"),
        ("nu_p=0:1:5e-324", "too many values"),
        ("nu_p=0:inf:0.1", "finite"),
        ("nu_p=0:1:nan", "finite"),
        ("nu_p=0.5,0.5", "comes twice"),
        ("nu_p=0:1e-11:1e-12", "comes twice"),
    ],
)
def test_sweeps_that_would_hang_or_double_are_one_line(batch_dir, capsys, sweep, needle):
    argv = ["batch", "--courses", "braking", "--schemes", "hacs1", "--sweep", sweep]
    _refused(capsys, [*argv, "--out", str(batch_dir / "o")], needle)
    with pytest.raises(PureCoursesError, match=needle):
        parse_sweep(sweep)


@pytest.mark.parametrize(
    ("extra", "needle"),
    [
        (["--jobs", "12345678901234567890"], "--jobs: expected a whole number from 1 to 1024"),
        (["--jobs", "0"], "--jobs"),
        (["--riders", "nosuch"], "--riders: "),
        (["--policy", "flying"], "--policy: unknown value 'flying'"),
        (["--sweep", "nu_p=0:1:0.5", "--sweep", "nu_p=0.2"], "swept twice"),
    ],
)
def test_riders_policies_and_jobs_are_checked_up_front(batch_dir, capsys, extra, needle):
    argv = ["batch", "--courses", str(batch_dir / "courses" / "*.yaml"), "--schemes", "hacs1"]
    _refused(capsys, [*argv, "--out", str(batch_dir / "o"), *extra], needle)
    assert not (batch_dir / "o" / "results.csv").exists()  # no error rows: nothing ran
