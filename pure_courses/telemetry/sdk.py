"""The Rerun SDK calls a recording makes, on the SDK's native module alone.

``import rerun`` costs 0.25–0.35 s per process (its archetype and blueprint classes, and
``pyarrow``), more than a whole recorded run of a shipped course; a recording needs none of it
once its blueprint and static course are built (:mod:`~pure_courses.telemetry.prebuilt` keeps
those on disk) and its arrays are built with nanoarrow (:mod:`~pure_courses.telemetry.columns`:
the SDK takes any object with ``__arrow_c_array__``). This module makes the calls
``rerun.RecordingStream`` would, as that class makes them, on ``rerun_bindings`` (the SDK's
compiled core, ~10–20 ms to import): a new recording, its file or gRPC sink, the default
blueprint, its name and start time, chunks, flush and close. It also
installs what ``import rerun`` would have: the SDK shut down at exit, recordings of a forked
child cleaned up.

>>> rec = Recording("pure-courses")                                 # doctest: +SKIP
>>> rec.save("out/run.rrd"); rec.send_chunks(chunks); rec.close()   # doctest: +SKIP
"""

from __future__ import annotations

import atexit
import os
import uuid
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import rerun_bindings as bindings

__all__ = ["Recording", "descriptor"]


def descriptor(archetype: str, field: str, component_type: str) -> Any:
    """The SDK's descriptor of an archetype's component column (``rerun_bindings``'
    ``ComponentDescriptor``): ``descriptor("Scalars", "scalars", "Scalar")`` is what
    ``rr.Scalars`` logs its values under."""
    return bindings.ComponentDescriptor(
        f"{archetype}:{field}",
        archetype=f"rerun.archetypes.{archetype}",
        component_type=f"rerun.components.{component_type}",
    )


class Recording:
    """A recording stream (what ``rr.RecordingStream(app, recording_id=..., send_properties=
    False)`` creates: not the global or thread default, enabled, no default properties).

    Parameters
    ----------
    application_id : str
        The application the viewer files the recording under.
    recording_id : uuid.UUID or str, optional
        A new random one by default.
    """

    def __init__(self, application_id: str, recording_id: uuid.UUID | str | None = None):
        self.application_id = application_id
        self.native = bindings.new_recording(
            application_id=application_id,
            recording_id=str(recording_id or uuid.uuid4()),
            make_default=False,
            make_thread_default=False,
            default_enabled=True,
            send_properties=False,
            batcher_config=None,
        )

    def to_native(self) -> Any:
        """The native stream (what ``RecordingStream.to_native()`` returns)."""
        return self.native

    def save(self, path: str | Path) -> None:
        """Stream to ``path`` (an .rrd with its footer), as ``RecordingStream.save``."""
        bindings.save(path=str(path), default_blueprint=None, recording=self.native)

    def connect_grpc(self, url: str) -> None:
        """Stream to the viewer at ``url``, as ``RecordingStream.connect_grpc``."""
        bindings.connect_grpc(url=url, default_blueprint=None, recording=self.native)

    def send_blueprint(self, chunks: Sequence[Any], *, make_default: bool = True) -> None:
        """Send a blueprint made of native ``chunks`` (logged at ``blueprint`` = 0), as
        ``RecordingStream.send_blueprint(..., make_active=False)`` does with a blueprint: its own
        blueprint store, filled in memory, then handed to this recording."""
        stream = bindings.new_blueprint(
            application_id=self.application_id,
            make_default=False,
            make_thread_default=False,
            default_enabled=True,
        )
        bindings.send_chunks(list(chunks), recording=stream)
        storage = bindings.memory_recording(recording=stream)
        bindings.send_blueprint(storage, False, make_default, recording=self.native)

    def send_recording_name(self, name: str) -> None:
        bindings.send_recording_name(name, recording=self.native)

    def send_recording_start_time_nanos(self, nanos: int) -> None:
        bindings.send_recording_start_time_nanos(nanos, recording=self.native)

    def send_chunks(self, chunks: Sequence[Any]) -> None:
        """Queue native chunks, in one call."""
        if chunks:
            bindings.send_chunks(chunks, recording=self.native)

    def flush(self, timeout_sec: float = 1e38) -> None:
        """Wait until everything sent is encoded into the sink (at most ``timeout_sec``)."""
        bindings.flush(timeout_sec=timeout_sec, recording=self.native)

    def disconnect(self) -> None:
        """Close the sink (a file gets its footer)."""
        bindings.disconnect(recording=self.native)


def _install() -> None:
    """What ``import rerun`` installs (``rerun/__init__.py``): the SDK shut down cleanly at exit
    (sinks flushed), and a forked child's copies of this process's recordings let go."""
    atexit.register(bindings.shutdown)
    if hasattr(os, "register_at_fork"):
        os.register_at_fork(after_in_child=bindings.cleanup_if_forked_child)


_install()
