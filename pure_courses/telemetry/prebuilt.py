"""What every recording of a course begins with, built once per process as native chunks.

A recording opens with the blueprint (:mod:`~pure_courses.telemetry.blueprint`) and the static
course; both depend only on the course (and the scheme's sensitivities and the footprint), and
building them through the SDK's archetypes and blueprint classes costs ~15 ms of Python per
recording — more than the whole braking run's loop. Here they are built once per course and
process (a batch with ``--rerun-dir`` records many runs of few courses): what the SDK classes
would log is captured (:class:`Capture`), turned into the SDK's native chunks
(``rerun_bindings.ChunkInternal``: one per entity, the same descriptors and Arrow arrays ``rr.log``
would send) and each new recording is handed the same chunks in one ``send_chunks`` call.

:class:`PrebuiltBlueprint` is a ``BlueprintLike`` for ``RecordingStream.save`` /
``connect_grpc(default_blueprint=...)``: the SDK still creates the blueprint store and sends it
as the default blueprint; the prebuilt chunks fill it (on the ``blueprint`` timeline at 0, where
the SDK's blueprint classes log).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from functools import lru_cache
from typing import Any

import numpy as np
import pyarrow as pa
import rerun as rr
import rerun_bindings as bindings

from pure_courses.course import Course
from pure_courses.telemetry.blueprint import make_blueprint

__all__ = [
    "CACHE_SIZE",
    "Capture",
    "Message",
    "PrebuiltBlueprint",
    "capture",
    "chunks_of",
    "components",
    "prebuilt_blueprint",
    "property_chunks",
    "send_chunks",
]

Components = dict[rr.ComponentDescriptor, pa.Array]
Message = tuple[str, Components, bool]  # (entity path, components, static)
Chunk = Any  # rerun_bindings.ChunkInternal

CACHE_SIZE = 16  # courses kept per process
BLUEPRINT_TIMELINE = "blueprint"  # the sequence timeline blueprints are logged on (at 0)
_ONE_ROW = np.array([0, 0], dtype=np.int32)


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
    """Stands in for a ``RecordingStream``: keeps what is logged to it as :data:`Message`\\ s."""

    def __init__(self) -> None:
        self.messages: list[Message] = []

    def log(self, entity_path: str, entity: Any, *extra: Any, static: bool = False) -> None:
        """Like ``RecordingStream.log``: ``entity`` is an archetype or component batches."""
        comps = components([entity, *extra]) if extra else components(entity)
        self.messages.append((entity_path, comps, static))


def capture(build: Callable[[Capture], None]) -> list[Message]:
    """The messages ``build`` logs to a :class:`Capture`."""
    cap = Capture()
    build(cap)
    return cap.messages


def _one_row(array: pa.Array) -> pa.ListArray:
    offsets = _ONE_ROW.copy()
    offsets[1] = len(array)
    return pa.ListArray.from_arrays(offsets, array)


def chunks_of(messages: Iterable[Message], timelines: dict[str, pa.Array] | None = None) -> tuple:
    """Native chunks of one-row ``messages``: static ones without a timeline, the others at
    ``timelines`` (``{name: one-element array}``)."""
    return tuple(
        bindings.ChunkInternal.from_columns(
            path,
            {} if static else (timelines or {}),
            {descriptor: _one_row(array) for descriptor, array in comps.items()},
        )
        for path, comps, static in messages
    )


def send_chunks(chunks: Sequence[Chunk], recording: Any) -> None:
    """Queue ``chunks`` on ``recording`` (a ``RecordingStream``) in one call."""
    if chunks:
        bindings.send_chunks(chunks, recording=recording.to_native())


class PrebuiltBlueprint:
    """A blueprint as prebuilt chunks, usable wherever the SDK takes a ``BlueprintLike``."""

    def __init__(self, chunks: Iterable[Chunk]) -> None:
        self.chunks = tuple(chunks)

    def to_blueprint(self) -> PrebuiltBlueprint:
        return self

    def _log_to_stream(self, stream: Any) -> None:  # what the SDK calls on a blueprint
        send_chunks(self.chunks, stream)


@lru_cache(maxsize=CACHE_SIZE)
def prebuilt_blueprint(course: Course) -> PrebuiltBlueprint:
    """The default blueprint of ``course`` (:func:`~pure_courses.telemetry.blueprint.make_blueprint`),
    built once per course and process."""
    messages = capture(make_blueprint(course)._log_to_stream)
    return PrebuiltBlueprint(chunks_of(messages, {BLUEPRINT_TIMELINE: pa.array([0], pa.int64())}))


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
        name, {rr.ComponentDescriptor(key): pa.array([value]) for key, _, value in fields}
    )
