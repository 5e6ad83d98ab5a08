"""The results of a batch: ``results.csv`` (the source of truth, one row per finished run) and
``results.parquet`` rewritten from it (:class:`ResultsStore`); :data:`COLUMNS` is their header."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from pure_courses.errors import PureCoursesError
from pure_courses.outputs import printable
from pure_courses.scoring import METRIC_UNITS, PENALISED

INFRACTION_COLUMNS = (*PENALISED, "fall", "timeout")
COLUMNS = (
    "key",
    "course",
    "rider",
    "scheme",
    "nu",
    "nu_p",
    "nu_i",
    "nu_z",
    "seed",
    "status",
    "error",
    "completed",
    "run_status",  # completed | fall | timeout | stopped | quit (status: the row's ok | error)
    "reason",
    "time_s",
    "score",
    "infractions",
    *INFRACTION_COLUMNS,
    *(m for m in METRIC_UNITS if m != "time_s"),
    "group",  # the rider's group and experience (a cohort's individuals: batch --cohort)
    "experience",
)


class ResultsStore:
    """``DIR/results.csv`` (a :class:`~pure_courses.journal.Journal`: appended per row, fsynced,
    one row per run key) and ``DIR/results.parquet`` (rewritten from the same rows)."""

    def __init__(
        self, out_dir: str | Path, resume: bool = False, warn: Callable[[str], None] | None = None
    ):
        from pure_courses.journal import Journal

        self.dir = Path(out_dir)
        self.csv_path = self.dir / "results.csv"
        self.parquet_path = self.dir / "results.parquet"
        self.dir.mkdir(parents=True, exist_ok=True)
        if self.csv_path.exists() and not resume:
            raise PureCoursesError(
                f"{printable(self.csv_path)}: results already exist; use --resume to continue, "
                "or a new --out"
            )
        self.journal = Journal(self.csv_path, COLUMNS, check=_check_row, warn=warn)
        self._last_parquet = 0.0

    @property
    def rows(self) -> list[dict[str, str]]:
        """One row per run key, the latest attempt of each."""
        return list(self.journal.rows.values())

    @property
    def done_keys(self) -> set[str]:
        return {k for k, r in self.journal.rows.items() if r.get("status") == "ok"}

    def append(self, row: dict[str, Any]) -> None:
        self.journal.append(row)
        if time.monotonic() - self._last_parquet > 1.0:
            self.write_parquet()

    def write_parquet(self) -> None:
        """Rewrite the Parquet file from the rows (typed columns), atomically."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        rows = self.rows
        table = pa.table({c: _column(c, [r.get(c, "") for r in rows]) for c in COLUMNS})
        tmp = self.parquet_path.with_suffix(".parquet.tmp")
        try:
            pq.write_table(table, tmp)
            tmp.replace(self.parquet_path)
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise
        self._last_parquet = time.monotonic()

    def close(self) -> None:
        try:
            self.journal.close()
        finally:
            self.write_parquet()


_TEXT_COLUMNS = (
    "key",
    "course",
    "rider",
    "scheme",
    "status",
    "error",
    "run_status",
    "reason",
    "group",
    "experience",
)
_INT_COLUMNS = ("seed", "infractions", *INFRACTION_COLUMNS)


def _check_row(row: dict[str, str]) -> str | None:
    """Why a row read back from results.csv is not one this module wrote (None: it is)."""
    if row["status"] not in ("ok", "error"):
        return f"status {printable(row['status'])!r} is not ok or error"
    if row["completed"] not in ("", "True", "False"):
        return f"completed {printable(row['completed'])!r} is not True or False"
    for name in COLUMNS:
        value = row[name]
        if name in _TEXT_COLUMNS or name == "completed" or value == "":
            continue
        try:
            int(value) if name in _INT_COLUMNS else float(value)
        except ValueError:
            kind = "a whole number" if name in _INT_COLUMNS else "a number"
            return f"cell {name} {printable(value)!r} is not {kind}"
    key = row["key"]
    head = f"{row['course']}|{row['rider']}|{row['scheme']}|"
    if not (key.startswith(head) and key.endswith(f"|seed={row['seed']}")):
        return "its key disagrees with its course, rider, scheme or seed cells"
    return None


def _utf8(value: object) -> str:
    return str(value).encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")


def _column(name: str, values: list[str]):
    import pyarrow as pa

    if name in _TEXT_COLUMNS:  # Arrow strings are UTF-8: a file name's stray byte shown as \xNN
        return pa.array([_utf8(v) for v in values], pa.string())
    if name == "completed":
        return pa.array([None if v in ("", None) else str(v) == "True" for v in values], pa.bool_())
    if name in _INT_COLUMNS:
        return pa.array([None if v in ("", None) else int(v) for v in values], pa.int64())
    return pa.array([None if v in ("", None) else float(v) for v in values], pa.float64())
