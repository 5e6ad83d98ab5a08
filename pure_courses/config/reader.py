"""One bounded YAML reader for every file a user writes: data plus the line of every key.

libyaml (in PyYAML's wheels) parses and composes the node tree; the values are built here, so
the same rules hold in every file kind: YAML-1.2 scalars (``1e300`` is a number, ``yes`` a
string), no tags, no duplicate keys (also on one line), string keys only, bounded size, depth
and node count (aliases count each time they are used: no "billion laughs"), and integers
beyond 2**53 refused. Each fault is one :class:`~pure_courses.errors.ConfigError` line.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from typing import Any

import yaml
from yaml.nodes import ScalarNode, SequenceNode

from pure_courses.errors import ConfigError

__all__ = [
    "MAX_DEPTH",
    "MAX_FILE_BYTES",
    "MAX_NODES",
    "Document",
    "format_number",
    "index_key",
    "join_key",
    "parse_json",
    "parse_yaml",
]

MAX_FILE_BYTES = 2_000_000  # a course, profile or spec is a few KB; 2 MB leaves room
MAX_NODES = 200_000  # values built, aliases counted at each use
MAX_DEPTH = 32  # nesting of lists and mappings (a course needs 5)
MAX_INT = 2**53  # larger integers are not exact as floats
_PLAIN = "tag:pure-courses:plain"
_STR, _SEQ, _MAP = (f"tag:yaml.org,2002:{t}" for t in ("str", "seq", "map"))

# YAML 1.2 core schema
_NULL = re.compile(r"^(?:~|null|Null|NULL|)$")
_TRUE = re.compile(r"^(?:true|True|TRUE)$")
_FALSE = re.compile(r"^(?:false|False|FALSE)$")
_INT = re.compile(r"^[-+]?[0-9]+$")
_HEX = re.compile(r"^0x[0-9a-fA-F]+$")
_OCT = re.compile(r"^0o[0-7]+$")
_FLOAT = re.compile(r"^[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?$")
_INF = re.compile(r"^[-+]?\.(?:inf|Inf|INF)$")
_NAN = re.compile(r"^\.(?:nan|NaN|NAN)$")


def format_number(x: float) -> str:
    """A number as a short string (``0.6``, ``4``, ``1.25e-07``)."""
    return f"{x:.6g}"


def join_key(parent: str, name: str) -> str:
    """Key path of mapping entry ``name`` under ``parent`` (``a.b``)."""
    return f"{parent}.{name}" if parent else name


def index_key(parent: str, index: int) -> str:
    """Key path of list item ``index`` under ``parent`` (``a[3]``)."""
    return f"{parent}[{index}]"


class _Resolver(yaml.resolver.BaseResolver):
    """Marks plain scalars instead of guessing their type (YAML 1.1 rules); see _scalar."""

    def resolve(self, kind, value, implicit):
        if kind is ScalarNode:
            return _PLAIN if implicit[0] else _STR
        return _SEQ if kind is SequenceNode else _MAP


_CParser = getattr(getattr(yaml, "cyaml", None), "CParser", None)
if _CParser is not None:

    class _Fast(_CParser, _Resolver):
        """libyaml's parser and composer (~10x faster), with the marking resolver."""

        def __init__(self, stream):
            _CParser.__init__(self, stream)
            _Resolver.__init__(self)

else:  # pragma: no cover - PyYAML built without libyaml
    _Fast = None


class _Pure(
    yaml.reader.Reader,
    yaml.scanner.Scanner,
    yaml.parser.Parser,
    yaml.composer.Composer,
    _Resolver,
):
    """The pure-Python parser: its error messages are the ones reported."""

    def __init__(self, stream):
        yaml.reader.Reader.__init__(self, stream)
        yaml.scanner.Scanner.__init__(self)
        yaml.parser.Parser.__init__(self)
        yaml.composer.Composer.__init__(self)
        _Resolver.__init__(self)


@dataclass(frozen=True)
class Document:
    """A parsed file: its data (dicts, lists, str, int, float, bool, None) and key lines."""

    source: str
    data: Any
    lines: dict[str, int]
    text: str = ""

    def line_of(self, key: str) -> int | None:
        """Line of ``key``, or of its nearest parent (for a missing key)."""
        while True:
            if key in self.lines:
                return self.lines[key]
            if not key:
                return None
            cut = max(key.rfind("."), key.rfind("["))
            key = key[:cut] if cut > 0 else ""


def _compose(text: str, source: str) -> yaml.Node | None:
    try:
        loader = _Fast(text) if _Fast else _Pure(text)
        try:
            return loader.get_single_node()
        finally:
            loader.dispose()
    except yaml.YAMLError:
        pass
    try:  # the same fault, in the pure parser's words
        pure = _Pure(text)
        try:
            return pure.get_single_node()
        finally:
            pure.dispose()
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        what = " ".join(f"{err.problem or err.context or 'invalid YAML'}".split())
        where = f" (line {mark.line + 1})" if mark is not None else ""
        raise ConfigError(source, "", f"YAML syntax error: {what}{where}") from None
    except yaml.YAMLError as err:
        raise ConfigError(source, "", f"YAML syntax error: {' '.join(str(err).split())}") from None


class _Builder:
    def __init__(self, source: str):
        self.source = source
        self.lines: dict[str, int] = {}
        self.nodes = 0

    def fail(self, node: yaml.Node, key: str, message: str) -> ConfigError:
        return ConfigError(self.source, key, f"{message} (line {node.start_mark.line + 1})")

    def build(self, node: yaml.Node, key: str, depth: int) -> Any:
        self.nodes += 1
        if self.nodes > MAX_NODES:
            raise self.fail(
                node, key, f"more than {MAX_NODES} values (aliases counted at each use)"
            )
        if depth > MAX_DEPTH:
            raise self.fail(node, key, f"nested more than {MAX_DEPTH} levels deep")
        if node.tag not in (_PLAIN, _STR, _SEQ, _MAP):
            raise self.fail(node, key, f"YAML tags such as {node.tag!r} are not accepted")
        if isinstance(node, ScalarNode):
            return self.scalar(node, key)
        if isinstance(node, SequenceNode):
            out = []
            for i, item in enumerate(node.value):
                sub = index_key(key, i)
                self.lines.setdefault(sub, item.start_mark.line + 1)
                out.append(self.build(item, sub, depth + 1))
            return out
        mapping: dict[str, Any] = {}
        first: dict[str, int] = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, ScalarNode) or key_node.tag not in (_PLAIN, _STR):
                raise self.fail(key_node, key, "a key must be a plain word, not a list or mapping")
            name = key_node.value
            sub = join_key(key, name)
            line = key_node.start_mark.line + 1
            if name in first:
                raise ConfigError(
                    self.source, sub, f"duplicate key, first at line {first[name]} (line {line})"
                )
            first[name] = line
            self.lines.setdefault(sub, line)
            mapping[name] = self.build(value_node, sub, depth + 1)
        return mapping

    def scalar(self, node: ScalarNode, key: str) -> Any:
        value = node.value
        if node.tag == _STR:
            return value
        if _NULL.match(value):
            return None
        if _TRUE.match(value):
            return True
        if _FALSE.match(value):
            return False
        if _INT.match(value) or _HEX.match(value) or _OCT.match(value):
            if len(value) > 20:
                raise self.fail(node, key, f"integer {value[:20]}... is too large")
            n = int(value, 0) if value[:2] in ("0x", "0o") else int(value)
            if abs(n) > MAX_INT:
                raise self.fail(node, key, f"integer {value} is too large (more than 2^53)")
            return n
        if _FLOAT.match(value):
            return float(value)  # 1e999 becomes inf and is refused as not finite where checked
        if _INF.match(value):
            return -math.inf if value.startswith("-") else math.inf
        if _NAN.match(value):
            return math.nan
        return value


def parse_yaml(text: str, source: str) -> Document:
    """Parse YAML ``text`` (read from ``source``) into a :class:`Document`.

    Raises
    ------
    ConfigError
        Too large, YAML syntax, a tag, a duplicate key, a non-string key, too deep, too many
        values or an integer too large: one line naming the file (and the key and line).
    """
    if len(text) > MAX_FILE_BYTES:
        raise ConfigError(
            source, "", f"is {len(text)} characters long; at most {MAX_FILE_BYTES} are read"
        )
    if "\x00" in text:
        raise ConfigError(source, "", "is not a text file (it contains NUL bytes)")
    root = _compose(text, source)
    builder = _Builder(source)
    data = None if root is None else builder.build(root, "", 0)
    return Document(source, data, builder.lines, text)


def _json_lines(text: str) -> dict[str, int]:
    """Key lines of a JSON document, by the same rules (keys found by scanning the text)."""
    try:
        root = _compose(text, "<json>")
    except ConfigError:
        return {}
    builder = _Builder("<json>")
    try:
        if root is not None:
            builder.build(root, "", 0)
    except ConfigError:
        pass
    return builder.lines


def parse_json(text: str, source: str, max_chars: int = MAX_FILE_BYTES) -> Document:
    """Parse strict JSON (no NaN, no Infinity, no duplicate keys) into a :class:`Document`.

    Line numbers are looked up only when asked, so a large recording loads at JSON speed.
    """
    if len(text) > max_chars:
        raise ConfigError(
            source, "", f"is {len(text)} characters long; at most {max_chars} are read"
        )

    def pairs(items: list[tuple[str, Any]]) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for name, value in items:
            if name in out:
                raise ConfigError(source, name, "duplicate key")
            out[name] = value
        return out

    def constant(name: str) -> Any:
        raise ConfigError(source, "", f"{name} is not a number in strict JSON")

    def number(literal: str) -> float:
        x = float(literal)
        if not math.isfinite(x):
            raise ConfigError(source, "", f"number {literal[:30]} is too large for a float")
        return x

    try:
        data = json.loads(
            text, object_pairs_hook=pairs, parse_constant=constant, parse_float=number
        )
    except json.JSONDecodeError as err:
        raise ConfigError(source, "", f"invalid JSON: {err.msg} (line {err.lineno})") from None
    except RecursionError:
        raise ConfigError(source, "", "nested too deeply") from None
    _check_depth(data, source)
    return Document(source, data, _LazyLines(text) if len(text) < 200_000 else {}, text)


def _check_depth(data: Any, source: str) -> None:
    """Refuse JSON nested deeper than :data:`MAX_DEPTH` (the models recurse per level)."""
    stack = [(data, 0)]
    while stack:
        node, depth = stack.pop()
        if depth > MAX_DEPTH:
            raise ConfigError(source, "", f"nested more than {MAX_DEPTH} levels deep")
        if isinstance(node, dict):
            stack.extend((v, depth + 1) for v in node.values() if isinstance(v, dict | list))
        elif isinstance(node, list):
            stack.extend((v, depth + 1) for v in node if isinstance(v, dict | list))


class _LazyLines(dict):
    """Key lines of a JSON text, computed on first use (only error messages need them)."""

    def __init__(self, text: str):
        super().__init__()
        self._text: str | None = text

    def _fill(self) -> None:
        if self._text is not None:
            text, self._text = self._text, None
            self.update(_json_lines(text))

    def __contains__(self, key: object) -> bool:
        self._fill()
        return super().__contains__(key)

    def __getitem__(self, key: str) -> int:
        self._fill()
        return super().__getitem__(key)
