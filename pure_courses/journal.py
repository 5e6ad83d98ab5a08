"""A CSV results file kept as a journal: it survives a cut at any byte and holds one row per key.

Each row is one physical line ending in ``\\n`` (a backslash, a line break, a NUL or a lone
surrogate in a cell is escaped, so a line never spans two and is always UTF-8) and a last cell ``crc32``, the CRC-32 of the rest of
the line, so a changed byte anywhere in a row is seen; rows are appended, flushed and fsynced as
they come. Reading it back (``--resume``):

* a last line with no ``\\n`` is a row cut mid-write: it is dropped (its run runs again);
* a line whose CRC does not match, that is not UTF-8, not one CSV record (an unterminated
  quote, a NUL), has the wrong number of cells, a cell of the wrong type, or a key that
  disagrees with its cells, is dropped
  and the original file is kept beside as ``results.csv.damaged`` (said in one line);
* several rows of one key (a retried run, a batch killed before compaction) keep the latest;
* a 0-byte file, or one cut inside its header, is an empty journal;
* a first line that is not this version's header is refused (one line saying what to do), so a
  file that is not a results journal is never overwritten.

After a repair, and when the journal closes with a key written twice, it is rewritten atomically
(a temporary file, fsync, rename) with exactly one row per key.
"""

from __future__ import annotations

import csv
import fcntl
import io
import os
import re
import shutil
import zlib
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from pure_courses.errors import PureCoursesError
from pure_courses.outputs import printable

__all__ = ["Journal", "JournalReport", "read_journal"]

_ESCAPES = {"\\": "\\\\", "\n": "\\n", "\r": "\\r", "\x00": "\\0"}
_UNESCAPES = {v[1]: k for k, v in _ESCAPES.items()}
_NEEDS_ESCAPE = re.compile(r"[\\\n\r\x00\ud800-\udfff]")
_ESCAPED = re.compile(r"\\(u[0-9a-f]{4}|.)")

RowCheck = Callable[[dict[str, str]], str | None]
"""Returns why a row read back is not valid (None: valid)."""


def _escape(value: object) -> str:
    text = "" if value is None else str(value)
    return _NEEDS_ESCAPE.sub(lambda m: _ESCAPES.get(m.group()) or f"\\u{ord(m.group()):04x}", text)


def _unescape(text: str) -> str:
    if "\\" not in text:
        return text

    def one(m: re.Match) -> str:
        if len(m.group(1)) == 5:  # a lone surrogate (a file name's undecodable byte)
            return chr(int(m.group(1)[1:], 16))
        if m.group(1) not in _UNESCAPES:
            raise ValueError(f"unknown escape \\{m.group(1)}")
        return _UNESCAPES[m.group(1)]

    return _ESCAPED.sub(one, text)


CHECK_COLUMN = "crc32"


def _line(cells: Iterable[object]) -> str:
    """One row: the escaped cells as CSV, then the CRC-32 of that text, then ``\\n``."""
    buf = io.StringIO()
    csv.writer(buf, lineterminator="").writerow([_escape(c) for c in cells])
    text = buf.getvalue()
    return f"{text},{zlib.crc32(text.encode('utf-8')):08x}\n"


def _header(columns: tuple[str, ...]) -> bytes:
    return (",".join(columns) + f",{CHECK_COLUMN}\n").encode("utf-8")


@dataclass
class JournalReport:
    """What reading a journal found: rows dropped (line number, why), a torn tail, duplicates."""

    torn: bool = False
    bad: list[tuple[int, str]] = field(default_factory=list)
    duplicates: int = 0
    empty: bool = False

    @property
    def needs_rewrite(self) -> bool:
        return self.torn or bool(self.bad) or self.duplicates > 0


def read_journal(
    path: str | Path, columns: tuple[str, ...], check: RowCheck | None = None
) -> tuple[dict[str, dict[str, str]], JournalReport]:
    """The rows of the journal at ``path`` by key (latest attempt), and what was repaired."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as err:
        raise PureCoursesError(
            f"{printable(path)}: cannot read it: {err.strerror or err}"
        ) from None
    report = JournalReport()
    header = _header(columns)
    if not data:
        report.empty = True
        return {}, report
    end = data.find(b"\n")
    if end < 0:  # cut inside the header
        if header.startswith(data):  # no row was written yet: an empty journal
            report.empty = True
            return {}, report
        end = len(data)
    if data[: end + 1].replace(b"\r\n", b"\n") != header:
        raise PureCoursesError(
            f"{printable(path)}: line 1 is not the header of a results file of this version; "
            "move it away (or give another --out) and run the batch again"
        )
    rows: dict[str, dict[str, str]] = {}
    lines = data[end + 1 :].split(b"\n")
    report.torn = lines.pop() != b""  # what follows the last line break: a row cut mid-write
    for number, raw in enumerate(lines, start=2):
        raw = raw.removesuffix(b"\r")
        if not raw.strip():
            continue
        why, row = _parse_row(raw, columns)
        if why is None and check is not None:
            why = check(row)
        if why is not None:
            report.bad.append((number, why))
            continue
        if row["key"] in rows:
            report.duplicates += 1
            del rows[row["key"]]  # the latest attempt goes last
        rows[row["key"]] = row
    return rows, report


def _parse_row(raw: bytes, columns: tuple[str, ...]) -> tuple[str | None, dict[str, str]]:
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        return "not UTF-8 text", {}
    body, _, crc = text.rpartition(",")
    if not re.fullmatch(r"[0-9a-f]{8}", crc) or zlib.crc32(body.encode("utf-8")) != int(crc, 16):
        return "its CRC does not match (a changed or cut row)", {}
    try:
        records = list(csv.reader([body], strict=True))
    except csv.Error as err:
        return f"not one CSV record ({err})", {}
    if len(records) != 1 or len(records[0]) != len(columns):
        n = len(records[0]) if len(records) == 1 else 0
        return f"{n} cells, expected {len(columns)}", {}
    try:
        cells = [_unescape(c) for c in records[0]]
    except ValueError as err:
        return str(err), {}
    row = dict(zip(columns, cells, strict=True))
    if not row.get("key"):
        return "no key", {}
    return None, row


class Journal:
    """An open journal: ``rows`` by key (latest attempt), :meth:`append`, :meth:`close`.

    Parameters
    ----------
    path : str or Path
        The CSV file (created with its header when missing or empty).
    columns : tuple of str
        The header; ``key`` must be one of them.
    check : callable, optional
        Validates a row read back (wrong types, a key that disagrees with its cells).
    warn : callable, optional
        Receives the one-line report of a repair.
    """

    def __init__(
        self,
        path: str | Path,
        columns: tuple[str, ...],
        check: RowCheck | None = None,
        warn: Callable[[str], None] | None = None,
    ):
        self.path = Path(path)
        self.columns = columns
        self._fh = None
        # A lock on the directory: the file itself is replaced by each rewrite.
        self._lock_fd = os.open(self.path.parent, os.O_RDONLY)
        try:
            fcntl.flock(self._lock_fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(self._lock_fd)
            raise PureCoursesError(
                f"{printable(self.path)}: another batch is writing these results; wait for it "
                "or give another --out"
            ) from None
        self.rows: dict[str, dict[str, str]] = {}
        self.report = JournalReport(empty=True)
        try:
            self._open_existing(check, warn)
        except BaseException:
            os.close(self._lock_fd)
            raise
        self._written_twice = False
        self._fh = self.path.open("a", encoding="utf-8", newline="")

    def _open_existing(self, check: RowCheck | None, warn: Callable[[str], None] | None) -> None:
        if not self.path.exists():
            self.rewrite()
            return
        self.rows, self.report = read_journal(self.path, self.columns, check)
        if not (self.report.needs_rewrite or self.report.empty):
            return
        kept = self._keep_damaged() if self.report.bad else None
        if warn and self.report.needs_rewrite:
            warn(self._describe(kept))
        self.rewrite()

    def _describe(self, kept: Path | None) -> str:
        r = self.report
        parts = []
        if r.torn:
            parts.append("dropped a row cut mid-write")
        if r.bad:
            line, why = r.bad[0]
            parts.append(f"dropped {len(r.bad)} unreadable row(s) (line {line}: {why})")
        if r.duplicates:
            parts.append(f"merged {r.duplicates} repeated row(s), keeping each run's latest")
        text = f"{printable(self.path)}: repaired: {'; '.join(parts)}"
        if kept is not None:
            text += f"; the original is kept as {printable(kept)}"
        return text + "; runs without a row run again"

    def _keep_damaged(self) -> Path:
        target = self.path.with_name(self.path.name + ".damaged")
        n = 1
        while target.exists():
            n += 1
            target = self.path.with_name(f"{self.path.name}.damaged-{n}")
        shutil.copyfile(self.path, target)
        return target

    def rewrite(self) -> None:
        """Write the header and one row per key to a temporary file, fsync it, rename it over."""
        tmp = self.path.with_name(self.path.name + ".tmp")
        try:
            with tmp.open("w", encoding="utf-8", newline="") as fh:
                fh.write(_header(self.columns).decode("utf-8"))
                for row in self.rows.values():
                    fh.write(_line(row.get(c, "") for c in self.columns))
                fh.flush()
                os.fsync(fh.fileno())
        except BaseException:  # a full disk: the journal as it was stays the journal
            tmp.unlink(missing_ok=True)
            raise
        if self._fh is not None:
            self._fh.close()
        os.replace(tmp, self.path)
        _fsync_dir(self.path.parent)
        if self._fh is not None:
            self._fh = self.path.open("a", encoding="utf-8", newline="")

    def append(self, row: Mapping[str, object]) -> None:
        """Write one row (flushed and fsynced) and make it the key's latest."""
        cells = {c: "" if row.get(c) is None else str(row.get(c, "")) for c in self.columns}
        self._fh.write(_line(cells[c] for c in self.columns))
        self._fh.flush()
        os.fsync(self._fh.fileno())
        key = cells["key"]
        if key in self.rows:
            self._written_twice = True
            del self.rows[key]
        self.rows[key] = cells

    def close(self) -> None:
        """Compact (one row per key) if a key was written twice, and release the file."""
        try:
            if self._fh is not None and self._written_twice:
                self.rewrite()
        finally:
            if self._fh is not None:
                self._fh.close()
                self._fh = None
            os.close(self._lock_fd)


def _fsync_dir(directory: Path) -> None:
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
