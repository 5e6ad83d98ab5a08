"""Reading a user's file into a :class:`~pure_courses.config.reader.Document`, one way for all."""

from __future__ import annotations

import os

from pure_courses.config.reader import MAX_FILE_BYTES, Document, parse_json, parse_yaml
from pure_courses.errors import ConfigError

__all__ = ["read_document", "read_text", "require_content"]


def read_text(
    path: str | os.PathLike[str], what: str, max_bytes: int = MAX_FILE_BYTES, gzipped: bool = False
) -> str:
    """Read a UTF-8 text file a user named (at most ``max_bytes``), or one ConfigError line.

    ``gzipped``: gzip data (a ``.gz`` recording) is decompressed, up to ``max_bytes`` too.
    """
    source = str(path)
    try:
        with open(path, "rb") as fh:
            raw = fh.read(max_bytes + 1)
    except FileNotFoundError:
        raise ConfigError(source, "", "no such file") from None
    except IsADirectoryError:
        raise ConfigError(source, "", f"is a directory, not {what}") from None
    except OSError as err:
        raise ConfigError(source, "", f"cannot read: {err.strerror or err}") from None
    if gzipped and raw[:2] == b"\x1f\x8b":
        import gzip
        import io

        try:
            with gzip.GzipFile(fileobj=io.BytesIO(raw)) as fh:
                raw = fh.read(max_bytes + 1)  # a gzip bomb stops here
        except (OSError, EOFError) as err:
            raise ConfigError(source, "", f"broken gzip data: {err}") from None
    if len(raw) > max_bytes:
        raise ConfigError(source, "", f"is larger than {max_bytes} bytes; not {what}")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ConfigError(source, "", "is not UTF-8 text") from None


def read_document(path: str | os.PathLike[str], what: str) -> Document:
    """Read and parse a YAML file (JSON when it ends in ``.json``) a user named."""
    text = read_text(path, what)
    source = str(path)
    if str(path).lower().endswith(".json"):
        return parse_json(text, source)
    return parse_yaml(text, source)


def require_content(doc: Document, needs: str) -> None:
    """Refuse an empty document: ``FILE: the file is empty; NEEDS``."""
    if doc.data is None:
        raise ConfigError(doc.source, "", f"the file is empty; {needs}")
