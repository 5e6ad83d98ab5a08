"""The local executor's worker processes: fresh workers after a number of tasks, a worker that
dies mid-run becomes that run's error row (the batch goes on), nothing runs twice."""

from __future__ import annotations

import os

import pytest

import pure_courses.batch.executors as batch
from pure_courses.batch import expand, spec_from_options


def _runs(batch_dir):
    spec = spec_from_options(
        [str(batch_dir / "courses" / "*.yaml")],
        None,
        ["hacs1"],
        ["nu_p=0.2,0.5,0.8"],
        1,
        str(batch_dir / "lean.yaml"),
    )
    return expand(spec)


@pytest.mark.slow
def test_workers_are_replaced_after_their_tasks_and_every_run_comes_back_once(
    batch_dir, monkeypatch
):
    monkeypatch.setattr(batch, "_TASKS_PER_WORKER", 2)
    real = batch.execute

    def execute(run, rerun_dir=None):
        row = real(run, rerun_dir)
        row["error"] = str(os.getpid())  # which worker ran it (the test reads it back)
        return row

    monkeypatch.setattr(batch, "execute", execute)
    runs = _runs(batch_dir)
    rows = list(batch._local(runs, 2, None))
    seen_pids = [r["error"] for r in rows]
    assert sorted(r["key"] for r in rows) == sorted(r.key for r in runs)
    assert all(r["status"] == "ok" for r in rows)
    assert len(set(seen_pids)) >= 3  # 6 runs, 2 tasks a worker: at least 3 processes
    assert all(seen_pids.count(p) <= 2 for p in set(seen_pids))


@pytest.mark.slow
def test_a_worker_that_dies_is_an_error_row_and_the_batch_goes_on(batch_dir, monkeypatch):
    runs = _runs(batch_dir)
    doomed = runs[1].key
    real = batch.execute

    def execute(run, rerun_dir=None):
        if run.key == doomed:
            os._exit(3)  # as a segfault or the OOM killer would end it
        return real(run, rerun_dir)

    monkeypatch.setattr(batch, "execute", execute)
    rows = {r["key"]: r for r in batch._local(runs, 2, None)}
    assert sorted(rows) == sorted(r.key for r in runs)
    assert rows[doomed]["status"] == "error"
    assert rows[doomed]["error"] == "WorkerDied: the process running it ended with code 3"
    assert all(r["status"] == "ok" for k, r in rows.items() if k != doomed)
