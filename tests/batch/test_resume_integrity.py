"""Resume integrity (issue 21, class 6): results.csv is a journal that survives a cut at any
byte and any of the listed corruptions; a resumed batch has exactly one row per run key, the
same in csv and parquet, with the values of an uninterrupted batch."""

from __future__ import annotations

import csv
import errno
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pure_courses.batch import ResultsStore, expand, run_batch, spec_from_options
from pure_courses.errors import PureCoursesError
from pure_courses.journal import read_journal

from .conftest import COURSE, POLICY

FAST = settings(
    max_examples=300,
    deadline=10_000,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
    derandomize=True,
)


def _spec(root: Path, values: str = "0.2,0.5,0.8"):
    return spec_from_options(
        [str(root / "courses" / "*.yaml")],
        None,
        ["hacs1"],
        [f"nu_p={values}"],
        1,
        str(root / "lean.yaml"),
    )


def _setup(root: Path) -> None:
    (root / "courses").mkdir(parents=True, exist_ok=True)
    for name, limit in (("short-a", 3.0), ("short-b", 2.5)):
        (root / "courses" / f"{name}.yaml").write_text(COURSE.format(name=name, limit=limit))
    (root / "lean.yaml").write_text(POLICY)


@pytest.fixture(scope="module")
def full(tmp_path_factory):
    """One uninterrupted 6-run batch: its directory, csv bytes and rows by key."""
    root = tmp_path_factory.mktemp("journal")
    _setup(root)
    outcome = run_batch(_spec(root), root / "full", jobs=1)
    assert outcome.ran == 6 and outcome.failed == 0
    data = (root / "full" / "results.csv").read_bytes()
    rows, report = read_journal(root / "full" / "results.csv", _columns())
    assert not report.needs_rewrite and len(rows) == 6
    return root, data, rows


def _columns():
    from pure_courses.batch import COLUMNS

    return COLUMNS


def _reopen(data: bytes):
    """Write ``data`` as results.csv in a fresh directory and open it for resuming."""
    tmp = tempfile.mkdtemp(prefix="journal-")
    (Path(tmp) / "results.csv").write_bytes(data)
    warnings: list[str] = []
    store = ResultsStore(tmp, resume=True, warn=warnings.append)
    return Path(tmp), store, warnings


def _csv_rows(path: Path) -> list[dict]:
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


@FAST
@given(cut=st.integers(min_value=0, max_value=10**9))
@pytest.mark.slow
def test_a_cut_at_any_byte_keeps_every_whole_row_and_drops_the_torn_one(full, cut):
    _root, data, rows = full
    cut %= len(data) + 1
    tmp, store, warnings = _reopen(data[:cut])
    try:
        kept = {r["key"]: r for r in store.rows}
        header_end = data.index(b"\n") + 1
        whole = data[:cut].count(b"\n") - 1 if cut >= header_end else 0
        assert len(kept) == whole  # every row written whole survives, the cut one does not
        for key, row in kept.items():
            assert row == rows[key]  # no value changed
        store.close()
        repaired = (tmp / "results.csv").read_bytes()
        # The repaired file is exactly the original up to its last whole row.
        assert repaired == data[: max(header_end, data.rfind(b"\n", 0, cut) + 1)]
        torn = cut > header_end and data[cut - 1 : cut] != b"\n"
        assert bool(warnings) == torn  # a repair is said (one line); a cut header is no row
        assert pq.read_table(tmp / "results.parquet").num_rows == whole
    finally:
        shutil.rmtree(tmp)


def _corrupt(line: bytes, kind: str, pos: int, junk: bytes) -> bytes:
    cells = line.split(b",")
    if kind == "insert":
        p = pos % (len(line) + 1)
        return line[:p] + junk + line[p:]
    if kind == "overwrite":
        p = pos % len(line)
        return line[:p] + junk + line[p + len(junk) :]
    if kind == "quote":
        p = pos % (len(line) + 1)
        return line[:p] + b'"' + line[p:]
    if kind == "nul":
        p = pos % (len(line) + 1)
        return line[:p] + b"\x00" + line[p:]
    if kind == "non-numeric":
        i = 14 + pos % 6  # one of the numeric cells (score and after)
        cells[i] = b"abc"
        return b",".join(cells)
    if kind == "binary":
        return bytes(b ^ 0xFF for b in line[: len(line) // 2]) + line[len(line) // 2 :]
    raise AssertionError(kind)


@FAST
@given(
    which=st.integers(0, 5),
    kind=st.sampled_from(["insert", "overwrite", "quote", "nul", "non-numeric", "binary"]),
    pos=st.integers(0, 10_000),
    junk=st.binary(min_size=1, max_size=8),
)
@pytest.mark.slow
def test_a_corrupted_row_is_dropped_and_kept_aside_and_no_wrong_value_is_accepted(
    full, which, kind, pos, junk
):
    _root, data, rows = full
    lines = data.split(b"\n")  # header, 6 rows, b""
    bad = _corrupt(lines[1 + which], kind, pos, junk)
    if bad == lines[1 + which]:
        return
    lines[1 + which] = bad
    tmp, store, warnings = _reopen(b"\n".join(lines))
    try:
        kept = {r["key"]: r for r in store.rows}
        for key, row in kept.items():
            assert row == rows[key]  # wrong acceptance: none
        assert len(kept) == 5  # only the damaged row is lost (its run runs again)
        assert len(warnings) == 1 and "repaired" in warnings[0] and "\n" not in warnings[0]
        assert (tmp / "results.csv.damaged").read_bytes() == b"\n".join(lines)
        store.close()
        assert len(_csv_rows(tmp / "results.csv")) == 5
    finally:
        shutil.rmtree(tmp)


def test_a_zero_byte_file_and_a_torn_file_resume_to_exactly_one_row_per_run(full, tmp_path):
    root, data, rows = full
    for name, content in (("empty", b""), ("torn", data[: len(data) * 2 // 3])):
        out = tmp_path / name
        out.mkdir()
        (out / "results.csv").write_bytes(content)
        outcome = run_batch(_spec(root), out, jobs=1, resume=True)
        assert not outcome.interrupted and outcome.failed == 0
        got = _csv_rows(out / "results.csv")
        assert sorted(r["key"] for r in got) == sorted(rows)
        for r in got:
            assert {k: v for k, v in r.items() if k != "crc32"} == rows[r["key"]]
        table = pq.read_table(out / "results.parquet")
        assert sorted(table.column("key").to_pylist()) == sorted(rows)


def test_retried_failed_runs_leave_one_row_each_in_csv_and_parquet(full, tmp_path):
    root, _data, _rows = full
    work = tmp_path / "w"
    shutil.copytree(root / "courses", work / "courses")
    shutil.copy(root / "lean.yaml", work / "lean.yaml")
    good = (work / "courses" / "short-b.yaml").read_text()
    (work / "courses" / "short-b.yaml").write_text("name: short-b\narena: {min: [0, 0]}\n")
    first = run_batch(_spec(work), work / "out", jobs=1)
    assert first.failed == 3
    (work / "courses" / "short-b.yaml").write_text(good)
    again = run_batch(_spec(work), work / "out", jobs=1, resume=True)
    assert again.ran == 3 and again.skipped == 3 and again.failed == 0
    got = _csv_rows(work / "out" / "results.csv")
    assert len(got) == 6 and all(r["status"] == "ok" for r in got)
    table = pq.read_table(work / "out" / "results.parquet")
    assert table.num_rows == 6 and set(table.column("status").to_pylist()) == {"ok"}


def test_repeated_rows_of_a_key_keep_the_latest_attempt(full):
    _root, data, rows = full
    lines = data.split(b"\n")
    # An old error row of the first key, then its ok row later (a batch killed before compacting).
    from pure_courses.batch import COLUMNS
    from pure_courses.journal import _line

    key = next(iter(rows))
    err = dict(rows[key], status="error", error="RuntimeError: boom", score="")
    lines.insert(1, _line(err[c] for c in COLUMNS).rstrip("\n").encode())
    tmp, store, warnings = _reopen(b"\n".join(lines))
    try:
        assert len(store.rows) == 6 and store.journal.rows[key] == rows[key]
        assert "merged 1 repeated row" in warnings[0]
        store.close()
        assert len(_csv_rows(tmp / "results.csv")) == 6
    finally:
        shutil.rmtree(tmp)


def test_values_that_print_alike_are_different_runs(full):
    root, _data, _rows = full
    keys = [r.key for r in expand(_spec(root, "0.5,0.5000001"))]
    assert len(set(keys)) == 4 and any("nu_p=0.5000001|" in k for k in keys)
    with pytest.raises(PureCoursesError, match="comes twice"):
        _spec(root, "0.5,0.5")


def test_two_course_files_of_one_name_are_refused(full, tmp_path):
    root, _data, _rows = full
    (tmp_path / "other").mkdir()
    shutil.copy(root / "courses" / "short-a.yaml", tmp_path / "other" / "short-a.yaml")
    spec = spec_from_options(
        [str(root / "courses" / "short-a.yaml"), str(tmp_path / "other" / "short-a.yaml")],
        None,
        ["hacs1"],
        None,
        1,
        str(root / "lean.yaml"),
    )
    with pytest.raises(PureCoursesError, match="share a name"):
        expand(spec)


def test_a_file_that_is_not_a_results_journal_is_refused_and_left_alone(tmp_path, capsys):
    (tmp_path / "results.csv").write_text("name,value\nx,1\n")
    with pytest.raises(PureCoursesError, match="not the header of a results file"):
        ResultsStore(tmp_path, resume=True)
    assert (tmp_path / "results.csv").read_text() == "name,value\nx,1\n"
    from pure_courses.cli import main

    code = main(["batch", "--courses", "braking", "--out", str(tmp_path), "--resume"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and "not the header" in err
    (tmp_path / "results.csv").unlink()
    (tmp_path / "results.csv").mkdir()
    assert main(["batch", "--courses", "braking", "--out", str(tmp_path), "--resume"]) == 2
    assert capsys.readouterr().err.strip().endswith("results.csv: cannot read it: Is a directory")


def test_two_batches_cannot_write_one_directory(tmp_path):
    first = ResultsStore(tmp_path, resume=True)
    try:
        with pytest.raises(PureCoursesError, match="another batch is writing"):
            ResultsStore(tmp_path, resume=True)
    finally:
        first.close()
    ResultsStore(tmp_path, resume=True).close()  # free again


def test_a_full_disk_stops_the_batch_in_one_line_and_keeps_every_row_written(
    full, tmp_path, monkeypatch
):
    root, _data, rows = full
    import pure_courses.journal as journal

    real = journal.os.fsync
    calls = {"n": 0}

    def fsync(fd):
        calls["n"] += 1
        if calls["n"] == 6:  # the header's rewrite, then the third row
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(fd)

    monkeypatch.setattr(journal.os, "fsync", fsync)
    with pytest.raises(PureCoursesError, match=r"No space left on device.*--resume") as info:
        run_batch(_spec(root), tmp_path / "out", jobs=1)
    assert "\n" not in str(info.value)
    monkeypatch.setattr(journal.os, "fsync", real)
    again = run_batch(_spec(root), tmp_path / "out", jobs=1, resume=True)
    got = _csv_rows(tmp_path / "out" / "results.csv")
    assert sorted(r["key"] for r in got) == sorted(rows) and again.skipped >= 2


def _tmpfs_available() -> bool:
    if shutil.which("unshare") is None:
        return False
    probe = subprocess.run(
        ["unshare", "-m", "sh", "-c", "mount -t tmpfs -o size=64k tmpfs /mnt && umount /mnt"],
        capture_output=True,
    )
    return probe.returncode == 0


@pytest.mark.skipif(not _tmpfs_available(), reason="needs root to mount a small tmpfs")
@pytest.mark.slow
def test_a_really_full_disk_is_one_line_and_exit_2(full, tmp_path):
    root, _data, _rows = full
    disk = tmp_path / "disk"
    disk.mkdir()
    script = (
        f"mount -t tmpfs -o size=40k tmpfs {disk} && cd {root} && "
        f"{sys.executable} -m pure_courses.cli batch --courses 'courses/*.yaml' --schemes hacs1 "
        f"--sweep nu_p=0:1:0.05 --policy lean.yaml --jobs 1 --no-progress --out {disk}/out; "
        f"echo rc=$?; wc -l < {disk}/out/results.csv"
    )
    proc = subprocess.run(
        ["unshare", "-m", "sh", "-c", script], capture_output=True, text=True, timeout=300
    )
    assert "rc=2" in proc.stdout, proc.stderr
    err = [line for line in proc.stderr.splitlines() if "No space left" in line]
    assert len(err) == 1 and "--resume" in err[0], proc.stderr
    assert "Traceback" not in proc.stderr


@pytest.mark.slow
def test_the_cli_says_a_repair_in_one_line_and_completes_the_batch(batch_dir):
    from .conftest import cli

    cli("batch", "spec.yaml", "--jobs", "1", "--out", "o", "--no-progress", cwd=batch_dir)
    csv_path = batch_dir / "o" / "results.csv"
    full = csv_path.read_bytes()
    csv_path.write_bytes(full[: len(full) - 40])  # the last row cut mid-write
    out = cli("batch", "spec.yaml", "--out", "o", "--resume", "--no-progress", cwd=batch_dir)
    said = [line for line in out.stderr.splitlines() if "repaired" in line]
    assert len(said) == 1 and said[0].endswith("runs without a row run again"), out.stderr
    assert "1 run(s) in" in out.stderr and "11 already done" in out.stderr
    assert csv_path.read_bytes().count(b"\n") == 13  # header and 12 rows
