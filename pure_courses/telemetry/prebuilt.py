"""What every recording of a course begins with, built once and kept: native chunks on disk.

A recording opens with the blueprint (:mod:`~pure_courses.telemetry.blueprint`) and the static
course (:mod:`~pure_courses.telemetry.course_static`); both depend only on the course (and the
scheme's sensitivities and the footprint). Building them through the SDK's archetypes and
blueprint classes costs ~15 ms of Python, and importing those classes (``import rerun``) another
0.25–0.35 s per process — more than a whole recorded run. So they are built once: what the SDK
classes would log is captured (:class:`Capture`: per entity, the descriptors and Arrow arrays
``rr.log`` would send), kept in memory for the process (:data:`CACHE_SIZE` courses) and on disk
for the next processes (:func:`cache_dir`: an Arrow IPC stream per course and kind, named by a
SHA-256 of everything the content depends on — the course, footprint and sensitivities, the
package and SDK versions, the sources that draw it), and each recording is handed the same native
chunks (``rerun_bindings.ChunkInternal``) in one ``send_chunks`` call. A process that finds them
on disk never imports ``rerun`` or ``pyarrow`` (the files are read with nanoarrow; pyarrow writes
them, on a miss, beside the SDK classes that need it anyway); a missing, stale or unreadable file
is built again and replaced (written atomically; a cache directory that cannot be written, or no
home directory, only means no cache); files no process has read for :data:`KEEP_DAYS` days are
removed when a new one is written.

:func:`blueprint_chunks` go to :meth:`~pure_courses.telemetry.sdk.Recording.send_blueprint`, the
others to ``send_chunks`` (the tests compare both with what the SDK's own calls write);
:func:`forget` drops what this process keeps in memory.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Callable, Iterable, Sequence
from functools import lru_cache
from pathlib import Path
from typing import Any

import nanoarrow as na
import numpy as np
import rerun_bindings as bindings

from pure_courses.course import Course
from pure_courses.telemetry import columns as C

__all__ = [
    "CACHE_ENV",
    "CACHE_SIZE",
    "Capture",
    "Message",
    "blueprint_chunks",
    "cache_dir",
    "capture",
    "chunks_of",
    "components",
    "course_chunks",
    "forget",
    "property_chunks",
]

Components = dict[Any, Any]  # {rerun_bindings.ComponentDescriptor: one-row Arrow list array}
Message = tuple[str, Components, bool]  # (entity path, components, static)
Chunk = Any  # rerun_bindings.ChunkInternal

CACHE_SIZE = 16  # courses kept per process
CACHE_ENV = "PURE_COURSES_CACHE_DIR"  # where the prebuilt content is kept (see cache_dir)
FORMAT = 1  # of the files; a change makes every file stale
KEEP_DAYS = 60  # a file no process has used for this long is removed when another is written
BLUEPRINT_TIMELINE = "blueprint"  # the sequence timeline blueprints are logged on (at 0)
_ONE_ROW = np.array([0, 0], dtype=np.int32)
_HERE = Path(__file__).parent
_SOURCES = ("blueprint.py", "course_static.py", "columns.py", "entities.py", "prebuilt.py")


def components(entity: Any) -> Components:
    """``{descriptor: Arrow array}`` of an archetype or of an iterable of component batches (what
    ``rr.log`` would send; a descriptor given twice keeps its first batch, as ``rr.log`` does)."""
    batches = entity.as_component_batches() if hasattr(entity, "as_component_batches") else entity
    out: Components = {}
    for batch in batches:
        if hasattr(batch, "as_component_batches"):  # an archetype inside a list
            for descriptor, array in components(batch).items():
                out.setdefault(descriptor, array)
            continue
        array = batch.as_arrow_array()
        if array is not None:
            out.setdefault(batch.component_descriptor(), array)
    return out


class Capture:
    """Stands in for a ``RecordingStream``: keeps what is logged to it as :data:`Message`\\ s
    (each component's batch as one row, what a one-row chunk holds)."""

    def __init__(self) -> None:
        self.messages: list[Message] = []

    def log(self, entity_path: str, entity: Any, *extra: Any, static: bool = False) -> None:
        """Like ``RecordingStream.log``: ``entity`` is an archetype or component batches."""
        comps = components([entity, *extra]) if extra else components(entity)
        rows = {descriptor: _one_row(array) for descriptor, array in comps.items()}
        self.messages.append((entity_path, rows, static))


def capture(build: Callable[[Capture], None]) -> list[Message]:
    """The messages ``build`` logs to a :class:`Capture`."""
    cap = Capture()
    build(cap)
    return cap.messages


def _one_row(array: Any) -> Any:
    """``array`` (any Arrow array: pyarrow's from the SDK classes, nanoarrow's) as one row."""
    values = na.c_array(array)
    offsets = _ONE_ROW.copy()
    offsets[1] = values.length
    return C.as_rows(values, offsets)


def chunks_of(messages: Iterable[Message], timelines: dict[str, Any] | None = None) -> tuple:
    """Native chunks of one-row ``messages``: static ones without a timeline, the others at
    ``timelines`` (``{name: one-element array}``)."""
    return tuple(
        bindings.ChunkInternal.from_columns(path, {} if static else (timelines or {}), comps)
        for path, comps, static in messages
    )


# ---------------------------------------------------------------------- the cache on disk


def cache_dir() -> Path:
    """Where prebuilt content is kept: ``$PURE_COURSES_CACHE_DIR``, else
    ``$XDG_CACHE_HOME/pure-courses``, else ``~/.cache/pure-courses`` (a ``rerun`` folder in it)."""
    root = os.environ.get(CACHE_ENV)
    if not root:
        xdg = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
        root = str(Path(xdg) / "pure-courses")
    return Path(root) / "rerun"


@lru_cache(maxsize=1)
def _sources_digest() -> str:
    """SHA-256 of what the content is made with: the sources that draw it, the versions."""
    from pure_courses import __version__

    h = hashlib.sha256(f"format {FORMAT} pure-courses {__version__}\n".encode())
    h.update(bindings.version().encode())
    for name in _SOURCES:
        try:
            h.update((_HERE / name).read_bytes())
        except OSError:  # an install without the sources: the versions decide alone
            h.update(f"no {name}".encode())
    return h.hexdigest()


def _key(kind: str, *parts: Any) -> str:
    h = hashlib.sha256(f"{_sources_digest()} {kind}\n".encode())
    for part in parts:
        h.update(repr(part).encode())
    return h.hexdigest()


def _write(path: Path, key: str, messages: Sequence[Message]) -> None:
    """``messages`` as one Arrow record batch (an IPC stream): a column per component (its one
    row), its entity, staticness and descriptor in the column's metadata. Atomic (write,
    rename). Written with pyarrow, which the SDK classes that built the messages import anyway."""
    import pyarrow as pa

    fields, columns = [], []
    for m, (entity, comps, static) in enumerate(messages):
        for d, row in comps.items():
            meta = {
                "message": str(m),
                "entity": entity,
                "static": "1" if static else "0",
                "component": d.component,
                "archetype": d.archetype or "",
                "component_type": d.component_type or "",
            }
            column = pa.array(row)
            fields.append(pa.field(f"{m}:{d.component}", column.type, metadata=meta))
            columns.append(column)
    meta = {"key": key, "messages": json.dumps([[e, s] for e, _, s in messages])}
    schema = pa.schema(fields, metadata=meta)
    batch = pa.record_batch(columns, schema=schema)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
    try:
        with pa.OSFile(str(tmp), "wb") as sink, pa.ipc.new_stream(sink, schema) as writer:
            writer.write_batch(batch)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    _prune(path.parent, keep=path)


def _prune(directory: Path, keep: Path) -> None:
    """Remove the files of ``directory`` no process has used for :data:`KEEP_DAYS` (a read
    touches its file): older courses, versions and sources would otherwise pile up."""
    import time

    old = time.time() - KEEP_DAYS * 86400.0
    for f in directory.glob("*.arrow"):
        try:
            if f != keep and f.stat().st_mtime < old:
                f.unlink()
        except OSError:  # another process pruned it, or it is not ours to remove
            pass


def _read(path: Path, key: str) -> list[Message] | None:
    """The messages in ``path``, or ``None`` if it is missing, unreadable or not ``key``'s
    (read with nanoarrow: no pyarrow import)."""
    from nanoarrow.ipc import InputStream

    try:
        with InputStream.from_path(str(path)) as source:
            stream = na.c_array_stream(source)
            schema = stream.get_schema()
            batch = stream.get_next()
        meta = dict(schema.metadata or {})
        if meta.get(b"key", b"").decode() != key or batch.length != 1:
            return None
        try:
            os.utime(path)  # in use: not pruned
        except OSError:
            pass
        messages: list[Message] = [
            (entity, {}, bool(static)) for entity, static in json.loads(meta[b"messages"])
        ]
        for i in range(schema.n_children):
            f = {k.decode(): v.decode() for k, v in dict(schema.child(i).metadata or {}).items()}
            d = bindings.ComponentDescriptor(
                f["component"],
                archetype=f["archetype"] or None,
                component_type=f["component_type"] or None,
            )
            messages[int(f["message"])][1][d] = batch.child(i)  # the component's one row
        return messages
    except (OSError, ValueError, KeyError, IndexError, TypeError, RuntimeError, StopIteration):
        return None


def _messages(kind: str, parts: tuple, build: Callable[[], list[Message]]) -> list[Message]:
    """What ``build`` captures, from the cache on disk if it is there (else built and kept)."""
    key = _key(kind, *parts)
    try:
        path: Path | None = cache_dir() / f"{kind}-{key[:40]}.arrow"
    except RuntimeError:  # no home directory and no cache directory set: no cache
        path = None
    messages = _read(path, key) if path is not None else None
    if messages is None:
        messages = build()
        if path is not None:
            try:
                _write(path, key, messages)
            except OSError:  # a cache that cannot be written is only not used
                pass
    return messages


def _build_blueprint(course: Course) -> list[Message]:
    from pure_courses.telemetry.blueprint import make_blueprint  # imports rerun.blueprint

    return capture(make_blueprint(course)._log_to_stream)


def _build_course(course: Course, footprint_radius: float, sens_keys: tuple) -> list[Message]:
    from pure_courses.telemetry.course_static import log_course  # imports rerun

    return capture(lambda log: log_course(log, course, footprint_radius, sens_keys))


@lru_cache(maxsize=CACHE_SIZE)
def blueprint_chunks(course: Course) -> tuple:
    """The default blueprint of ``course`` (:func:`~pure_courses.telemetry.blueprint.make_blueprint`)
    as native chunks at ``blueprint`` = 0, built once per course (kept on disk)."""
    messages = _messages("blueprint", (course,), lambda: _build_blueprint(course))
    return chunks_of(messages, {BLUEPRINT_TIMELINE: na.c_array([0], na.int64())})


@lru_cache(maxsize=CACHE_SIZE)
def course_chunks(course: Course, footprint_radius: float, sens_keys: tuple[str, ...]) -> tuple:
    """The static content of a recording on ``course`` as native chunks, built once per course
    (kept on disk): course geometry, shapes and series styles
    (:func:`~pure_courses.telemetry.course_static.log_course`)."""
    parts = (course, float(footprint_radius), tuple(sens_keys))
    return chunks_of(
        _messages("course", parts, lambda: _build_course(course, footprint_radius, sens_keys))
    )


def forget() -> None:
    """Drop the prebuilt content this process keeps in memory (the files stay): the next
    recording of a course reads them again."""
    for cached in (blueprint_chunks, course_chunks, _property_chunk):
        cached.cache_clear()


def property_chunks(properties: dict[str, dict[str, Any]]) -> list[Chunk]:
    """Recording properties ``{name: {field: value}}`` as chunks: what
    ``send_property(name, rr.AnyValues(**fields))`` logs (one static entity per property under
    ``/__properties``, a component per field named after it), without the conversion of
    ``AnyValues``. A property seen before in the process (the same course, rider or scheme) reuses
    its chunk."""
    return [
        _property_chunk(name, tuple((k, type(v), v) for k, v in fields.items()))
        for name, fields in properties.items()
    ]


@lru_cache(maxsize=8 * CACHE_SIZE)
def _property_chunk(name: str, fields: tuple[tuple[str, type, Any], ...]) -> Chunk:
    # The key holds each value's type: True == 1 == 1.0 must not share an Arrow array.
    return bindings.ChunkInternal.from_property(
        name, {bindings.ComponentDescriptor(key): _value(value) for key, _, value in fields}
    )


_PROPERTY_TYPES = ((bool, na.bool_()), (int, na.int64()), (float, na.float64()), (str, na.string()))


def _value(value: Any) -> Any:
    """A property's value as a one-element Arrow array (the type ``pa.array([value])`` gives)."""
    for kind, arrow in _PROPERTY_TYPES:  # bool before int: True is an int too
        if isinstance(value, kind):
            return na.c_array([value], arrow)
    raise TypeError(f"a recording property is a bool, int, float or str, not {value!r}")
