"""User-facing errors: one clear line naming the file, the key and what would be valid."""

from __future__ import annotations

__all__ = ["ConfigError", "PureCoursesError"]


class PureCoursesError(Exception):
    """An error a user can cause (bad file, bad value, bad CLI argument).

    The CLI prints ``str(error)`` as a single line on stderr and exits with code 2;
    it never shows a traceback for these.
    """


class ConfigError(PureCoursesError):
    """A fault in a YAML file: ``FILE: key.path: message``.

    Parameters
    ----------
    file : str
        Path of the file (or a label such as ``<string>``).
    key : str
        Dotted key path, with list indices in brackets, e.g. ``hallways[0].width``.
        Empty for faults of the whole document.
    message : str
        What is wrong and what would be valid.
    """

    def __init__(self, file: str, key: str, message: str):
        self.file = str(file)
        self.key = _one_line(key)
        self.message = message
        key = self.key
        where = f"{self.file}: {key}: " if key else f"{self.file}: "
        super().__init__(f"{where}{self.message}")


def _one_line(text: str) -> str:
    """Escape line breaks (a key in a file may contain one) so the error stays one line."""
    return str(text).replace("\r", "\\r").replace("\n", "\\n")
