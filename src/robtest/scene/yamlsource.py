"""Reading a scene file's text into plain data, keeping the line of every value.

Contract: :func:`parse_document` turns YAML or JSON text into plain ``dict`` /
``list`` / scalar data and a map from each value's path (``("zones", 2,
"radius")``) to its 1-based line, so that later checks can say
``cell.yaml:12: zones[2].radius: ...``. No tag builds an object. A syntax
error, or text beyond a :class:`~.limits.ReadLimits` (collections nested
deeper than ``max_depth``, aliases adding more than ``max_alias_nodes``
values, a string longer than ``max_string_chars``), raises
:class:`~robtest.errors.SceneError` at once with its line, before anything
beyond the limit is built; duplicate keys and bad merges are returned as
problems (the first occurrence of a key is kept) so that they are reported
together with everything else. Nothing of PyYAML leaves this module.

Scalars follow the YAML 1.2 core schema, as JSON and the scene format's
documentation do: ``0250`` is 250 (never octal 168), ``1:30`` and ``6_00``
are strings (never 90 and 600), ``0o17`` and ``0x1F`` are 15 and 31, ``1e3``
is a float, only ``true``/``false`` in three spellings are booleans (``yes``,
``on`` are strings) and only ``null``, ``~`` or nothing is null. A file that
declares ``%YAML 1.1`` is refused rather than read with other numbers than
its author meant. Merge keys (``<<``) mean what PyYAML's safe loader reads.

Only libyaml's (or PyYAML's) parser is used: its events are composed here,
without recursion, which is what lets every limit be checked as the text is
read. JSON text (a result or suite file, 20 times faster this way) is first
read by Python's JSON reader; when it holds nothing the YAML reading could
read otherwise or report (a duplicate key, NaN, a number or string
beyond the limits, nesting beyond ``max_depth``, a UTF-16 escape, invalid
JSON), that data is the document and its lines are found only if a message
asks for one; else the text is read as YAML, as before.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field

import yaml
from yaml.events import (
    AliasEvent,
    DocumentStartEvent,
    MappingEndEvent,
    MappingStartEvent,
    ScalarEvent,
    SequenceEndEvent,
    SequenceStartEvent,
    StreamEndEvent,
)

from ..errors import SceneError
from .limits import DEFAULT_LIMITS, ReadLimits

__all__ = ["Document", "parse_document", "format_path", "core_scalar"]


# libyaml's parser when PyYAML was built with it (4-5 times faster on large
# scenes), else the pure-Python one; both give the same events and marks.
_Parser = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

_STR = "tag:yaml.org,2002:str"
_MERGE = "tag:yaml.org,2002:merge"

# The YAML 1.2 core schema (yaml.org/spec/1.2.2, 10.3.2 Tag Resolution).
_NULLS = frozenset(("", "~", "null", "Null", "NULL"))
_BOOLS = {"true": True, "True": True, "TRUE": True, "false": False, "False": False, "FALSE": False}
_INT = re.compile(r"[-+]?[0-9]+\Z")
_OCTAL = re.compile(r"0o[0-7]+\Z")
_HEX = re.compile(r"0x[0-9a-fA-F]+\Z")
_FLOAT = re.compile(r"[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?\Z")
_INF = re.compile(r"[-+]?\.(?:inf|Inf|INF)\Z")
_NAN = re.compile(r"\.(?:nan|NaN|NAN)\Z")
#: The first characters a core-schema number can have.
_NUMBER_START = frozenset("0123456789+-.")
#: Decimal digits beyond which an integer is read as the float it cannot be
#: (inf): no float holds it, and Python refuses to parse more than 4300 digits.
_MAX_INT_DIGITS = 400


def core_scalar(text: str):
    """The value of an untagged plain scalar under the YAML 1.2 core schema.

    Examples
    --------
    >>> [core_scalar(t) for t in ["0250", "1:30", "6_00", "0o17", "0x1F", "1e3", "yes", "~"]]
    [250, '1:30', '6_00', 15, 31, 1000.0, 'yes', None]
    """
    if text in _NULLS:
        return None
    boolean = _BOOLS.get(text)
    if boolean is not None:
        return boolean
    if text[:1] not in _NUMBER_START:
        return text
    number = _core_number(text, integer=True, real=True)
    return text if number is None else number


def _core_number(text: str, *, integer: bool, real: bool):
    """An int (``integer``) or float (``real``) of the core schema's forms, else None."""
    if _INT.match(text):
        if len(text) > _MAX_INT_DIGITS:
            return float(text)  # inf: beyond any float, as the checks will say
        return int(text) if integer else float(text)
    if text.startswith("0o") and _OCTAL.match(text):
        return int(text[2:], 8) if integer else float(int(text[2:], 8))
    if text.startswith("0x") and _HEX.match(text):
        return int(text[2:], 16) if integer else float(int(text[2:], 16))
    if not real:
        return None
    if _FLOAT.match(text):
        return float(text)
    if _INF.match(text):
        return -math.inf if text[0] == "-" else math.inf
    if _NAN.match(text):
        return math.nan
    return None


def _tagged_scalar(text: str, tag: str):
    """A scalar with an explicit core tag; any other tag keeps the text (the checks reject it)."""
    kind = tag.rsplit(":", 1)[-1] if tag.startswith("tag:yaml.org,2002:") else None
    if kind == "int":
        value = _core_number(text, integer=True, real=False)
    elif kind == "float":
        value = _core_number(text, integer=False, real=True)
    elif kind == "bool":
        value = _BOOLS.get(text)
    elif kind == "null":
        return None if text in _NULLS else text
    else:
        return text
    return text if value is None else value


@dataclass
class Document:
    """A parsed scene file.

    Attributes
    ----------
    data : object
        The plain data (``dict``, ``list``, ``str``, ``int``, ``float``, ``bool``, None).
    lines : mapping of tuple to int
        1-based line of the value at each path (keys and indices from the root).
    problems : list of (int, str)
        Problems found while reading (duplicate keys, bad merges): the line and
        the message, which starts with the value's path.
    """

    data: object
    lines: Mapping[tuple, int] = field(default_factory=dict)
    problems: list[tuple[int, str]] = field(default_factory=list)


def format_path(path: tuple) -> str:
    """``("zones", 2, "radius")`` -> ``"zones[2].radius"``; the root is ``"(scene)"``."""
    text = ""
    for part in path:
        if isinstance(part, int) and not isinstance(part, bool):
            text += f"[{part}]"
        else:
            text += f".{part}" if text else str(part)
    return text or "(scene)"


def parse_document(
    text: str, name: str, *, json_text: bool = False, limits: ReadLimits | None = None
) -> Document:
    """Parse scene text, keeping lines.

    Parameters
    ----------
    text : str
        The file's content.
    name : str
        How to name the file in messages (``cell.yaml``).
    json_text : bool
        The text is JSON: tabs between tokens (valid JSON, not valid YAML
        indentation) are read as spaces, and a character beyond U+FFFF
        escaped as a UTF-16 pair (``"\\ud83d\\ude00"``, as ``json.dumps``
        writes it; YAML escapes it as ``\\U0001f600``) is read as that
        character. JSON strings cannot hold a raw tab, so this changes no
        value and keeps every line.
    limits : ReadLimits, optional
        Nesting, alias and string limits (:data:`~.limits.DEFAULT_LIMITS`).

    Returns
    -------
    Document

    Raises
    ------
    SceneError
        On a syntax error or a limit passed, with its line; when the file
        holds more than one YAML document or declares another YAML version.

    Examples
    --------
    >>> doc = parse_document("robtest: 1\\nclearance: 1e1\\nat: [0250, 1:30]\\n", "s.yaml")
    >>> doc.data, doc.lines[("clearance",)]
    ({'robtest': 1, 'clearance': 10.0, 'at': [250, '1:30']}, 2)
    """
    if json_text:
        plain = _plain_json(text, limits or DEFAULT_LIMITS)
        if plain is not _NOT_PLAIN:
            return Document(plain, _LinesOnDemand(text, name, limits))
        text = _json_for_yaml(text)
    return _read_document(text, name, "JSON" if json_text else "YAML", limits)


def _read_document(text: str, name: str, what: str, limits: ReadLimits | None) -> Document:
    """:func:`parse_document` by the YAML parser's events (``what`` names the format in messages)."""
    parser = _Parser(text)
    composer = _Composer(name, what, limits or DEFAULT_LIMITS)
    try:
        composer.run(parser)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"{name}:{mark.line + 1}" if mark is not None else name
        problem = exc.problem or exc.context or "invalid syntax"
        if problem == "exceeded maximum nesting depth":  # libyaml's own limit (1000), ahead of ours
            raise SceneError([f"{where}: collections nested deeper than "
                              f"{composer.limits.max_depth} levels"]) from None
        raise SceneError([f"{where}: invalid {what}: {problem}"]) from None
    except yaml.YAMLError as exc:  # not marked: e.g. a bad character in the stream
        raise SceneError([f"{name}: invalid {what}: {exc}"]) from None
    finally:
        parser.dispose()
    return composer.document()


def _json_for_yaml(text: str) -> str:
    """JSON text as the YAML parser reads it alike: tabs (JSON's whitespace) as spaces, UTF-16 pairs as one escape."""
    return _SURROGATE_PAIR.sub(_astral_escape, text.replace("\t", " "))


_NOT_PLAIN = object()


def _plain_json(text: str, limits: ReadLimits):
    """The data of JSON ``text`` that YAML would read alike without a problem, else ``_NOT_PLAIN``."""
    if "\\u" in text and _UTF16_ESCAPE.search(text):
        return _NOT_PLAIN  # lone surrogates and pairs: the YAML reading says what they are
    max_chars = limits.max_string_chars

    def mapping(pairs: list) -> dict:
        out = dict(pairs)
        if len(out) != len(pairs):
            raise ValueError  # the YAML reading reports the duplicate (a quoted "<<" never merges)
        return out

    def number(kind):
        def read(digits: str):
            if len(digits) > min(max_chars, _MAX_INT_DIGITS):
                raise ValueError
            return kind(digits)
        return read

    def constant(_):
        raise ValueError  # NaN, Infinity: not JSON

    try:
        data = json.loads(text, object_pairs_hook=mapping, parse_int=number(int),
                          parse_float=number(float), parse_constant=constant)
    except (ValueError, RecursionError):  # each: the YAML reading decides
        return _NOT_PLAIN
    return data if _within(data, limits, len(text)) else _NOT_PLAIN


def _within(data, limits: ReadLimits, text_chars: int) -> bool:
    """No string longer and no collection deeper than ``limits`` allow (as the YAML reading counts).

    Strings are looked at only when the text (``text_chars`` long) could hold one too long.
    """
    max_chars = limits.max_string_chars
    strings = text_chars > max_chars
    if not isinstance(data, (dict, list)):
        return not (strings and isinstance(data, str) and len(data) > max_chars)
    stack = [(data, 0)]
    while stack:
        value, depth = stack.pop()
        if depth >= limits.max_depth:
            return False
        if isinstance(value, dict):
            if strings and any(len(key) > max_chars for key in value):
                return False
            value = value.values()
        for item in value:
            if isinstance(item, (dict, list)):
                stack.append((item, depth + 1))
            elif strings and isinstance(item, str) and len(item) > max_chars:
                return False
    return True


class _LinesOnDemand(Mapping):
    """The line map of JSON text read by :func:`_plain_json`, made by the YAML reading on first use."""

    def __init__(self, text: str, name: str, limits: ReadLimits | None):
        self._source = (text, name, limits)
        self._lines: dict[tuple, int] | None = None

    def _filled(self) -> dict[tuple, int]:
        if self._lines is None:
            text, name, limits = self._source
            try:
                self._lines = _read_document(_json_for_yaml(text), name, "JSON", limits).lines
            except SceneError:
                self._lines = {}  # JSON that YAML cannot read (a control character, a 1025-character key): no lines
        return self._lines

    def __getitem__(self, key):
        return self._filled()[key]

    def __iter__(self):
        return iter(self._filled())

    def __len__(self):
        return len(self._filled())


#: A ``\\uD800``-``\\uDFFF`` escape: half of a UTF-16 pair (or a lone one).
_UTF16_ESCAPE = re.compile(r"\\u[dD][89a-fA-F]")

#: ``\\uD83D\\uDE00`` (not after an escaped backslash): a JSON escape YAML does not read.
_SURROGATE_PAIR = re.compile(r"(?<!\\)((?:\\\\)*)\\u(d[89ab][0-9a-f]{2})\\u(d[c-f][0-9a-f]{2})", re.IGNORECASE)


def _astral_escape(match: re.Match) -> str:
    high, low = int(match[2], 16), int(match[3], 16)
    return f"{match[1]}\\U{0x10000 + ((high - 0xD800) << 10) + (low - 0xDC00):08x}"


# A line tree mirrors the data: the line (an int) for a scalar, (line, {key:
# tree}) for a mapping (each child's line is its key's), (line, [tree, ...])
# for a sequence. An alias shares its anchor's subtree, so nothing is copied
# until the lines are flattened into paths, which the alias limit bounds.


def _moved(tree, line: int):
    """``tree`` as found at ``line`` (an alias, or a mapping value on its key's line)."""
    return line if type(tree) is int else (line, tree[1])


class _Frame:
    """A collection being composed."""

    __slots__ = ("is_map", "value", "children", "line", "anchor", "size", "path",
                 "key", "key_line", "key_merges", "has_key", "merges")

    def __init__(self, is_map: bool, line: int, anchor, path: tuple):
        self.is_map = is_map
        self.value = {} if is_map else []
        self.children = {} if is_map else []
        self.line = line
        self.anchor = anchor
        self.size = 1
        self.path = path
        self.key = None
        self.key_line = 0
        self.key_merges = False
        self.has_key = False  # a mapping's key is read: its value comes next
        self.merges: list = []  # (value, tree) of this mapping's '<<', if any


class _Composer:
    """Plain data and a line tree from parser events, checking the limits as it goes."""

    def __init__(self, name: str, what: str, limits: ReadLimits):
        self.name = name
        self.what = what
        self.limits = limits
        self.stack: list[_Frame] = []
        self.anchors: dict[str, tuple] = {}  # name -> (value, tree, size)
        self.alias_nodes = 0
        self.root = None
        self.root_tree = None
        self.problems: list[tuple[int, str]] = []
        self.in_key = 0  # > 0 while composing a complex mapping key (its lines are dropped)

    def fail(self, line: int, message: str):
        raise SceneError([f"{self.name}:{line}: {message}"])

    def path_here(self) -> tuple:
        """The path of the value about to be read (for messages)."""
        if not self.stack:
            return ()
        top = self.stack[-1]
        if top.is_map:
            return top.path + (top.key,) if top.has_key else top.path
        return top.path + (len(top.value),)

    def run(self, parser) -> None:
        """Compose every event of the stream (one document)."""
        get_event = parser.get_event
        max_chars = self.limits.max_string_chars
        max_depth = self.limits.max_depth
        stack = self.stack
        documents = 0
        while True:
            event = get_event()
            kind = type(event)
            if kind is ScalarEvent:
                text = event.value
                tag = event.tag
                line = event.start_mark.line + 1
                if len(text) > max_chars:
                    self.fail(line, f"{_short_path(self.path_here())}: a string of {len(text)} "
                                    f"characters, beyond the limit of {max_chars}")
                plain = tag is None and event.implicit[0]
                if plain:
                    value = core_scalar(text)
                elif tag is None or tag == "!" or tag == _STR:
                    value = text
                else:
                    value = _tagged_scalar(text, tag)
                self.add(value, line, 1, event.anchor, line, (plain and text == "<<") or tag == _MERGE)
            elif kind is MappingStartEvent or kind is SequenceStartEvent:
                line = event.start_mark.line + 1
                if len(stack) >= max_depth:
                    self.fail(line, f"{_short_path(self.path_here())}: collections nested deeper "
                                    f"than {max_depth} levels")
                if stack and stack[-1].is_map and not stack[-1].has_key:
                    self.in_key += 1
                stack.append(_Frame(kind is MappingStartEvent, line, event.anchor, self.path_here()))
            elif kind is MappingEndEvent or kind is SequenceEndEvent:
                frame = stack.pop()
                if frame.merges:
                    self.merge(frame)
                if stack and stack[-1].is_map and not stack[-1].has_key:
                    self.in_key -= 1
                self.add(frame.value, (frame.line, frame.children), frame.size, frame.anchor,
                         frame.line, False)
            elif kind is AliasEvent:
                line = event.start_mark.line + 1
                target = self.anchors.get(event.anchor)
                if target is None:
                    if any(frame.anchor == event.anchor for frame in stack):
                        self.fail(line, f"{_short_path(self.path_here())}: alias *{event.anchor} is "
                                        "inside the collection it names (it would never end)")
                    self.fail(line, f"invalid {self.what}: found undefined alias {event.anchor!r}")
                value, tree, size = target
                if not self.in_key:
                    self.alias_nodes += size
                    if self.alias_nodes > self.limits.max_alias_nodes:
                        self.fail(line, f"{_short_path(self.path_here())}: aliases (here *{event.anchor}) "
                                        f"would add more than {self.limits.max_alias_nodes} values to "
                                        "the scene; write the values out or use fewer aliases")
                self.add(value, _moved(tree, line), size, None, line, False)
            elif kind is DocumentStartEvent:
                documents += 1
                line = event.start_mark.line + 1
                if documents > 1:
                    self.fail(line, f"invalid {self.what}: a second document starts here "
                                    "(a scene is one document)")
                if event.version is not None and tuple(event.version) != (1, 2):
                    version = ".".join(map(str, event.version))
                    self.fail(line, f"%YAML {version}: scenes are read as YAML 1.2, whose numbers "
                                    "differ (0250 is octal in YAML 1.1); remove the directive")
            elif kind is StreamEndEvent:
                return

    def add(self, value, tree, size: int, anchor, line: int, merge_key: bool) -> None:
        """Place a finished value into the collection being composed (or make it the root)."""
        if anchor is not None:
            self.anchors[anchor] = (value, tree, size)
        stack = self.stack
        if not stack:
            self.root, self.root_tree = value, tree
            return
        top = stack[-1]
        if not top.is_map:
            top.value.append(value)
            top.children.append(tree)
            top.size += size
            return
        if not top.has_key:
            if isinstance(value, (dict, list)):
                value = "<mapping>" if isinstance(value, dict) else "<sequence>"  # never a valid key
            top.key, top.key_line, top.key_merges, top.has_key = value, line, merge_key, True
            return
        top.has_key = False
        top.size += size
        if top.key_merges:
            top.merges = [(value, tree)]  # of several '<<' keys the last counts, as in PyYAML 6.0.4+
            return
        key = top.key
        if key in top.value:
            first = _line(top.children[key])
            self.problems.append((
                top.key_line, f"{format_path(top.path + (key,))}: duplicate key (first on line {first})"
            ))
            return
        top.value[key] = value
        top.children[key] = _moved(tree, top.key_line)

    def merge(self, frame: _Frame) -> None:
        """Bring in the keys of the mapping's ``<<`` merges that it does not have itself.

        Precedence is that of PyYAML's safe loader, so a scene means what
        ``yaml.safe_load`` reads: the mapping's own keys win, and in a list
        ``[*a, *b]`` the first mapping that has a key gives it.
        """
        for value, _ in frame.merges:
            if not (isinstance(value, dict) or (
                    isinstance(value, list) and all(isinstance(item, dict) for item in value))):
                self.problems.append((
                    frame.line,
                    f"{format_path(frame.path)}: a merge key '<<' must name a mapping or a list of mappings",
                ))
                return
        values: dict = {}
        trees: dict = {}
        for value, tree in frame.merges:
            sources = [(value, tree)] if isinstance(value, dict) else list(zip(value, tree[1]))[::-1]
            for mapping, mapping_tree in sources:
                for key, item in mapping.items():
                    values[key] = item
                    trees[key] = mapping_tree[1][key]
        own, own_trees = frame.value, frame.children
        frame.value = {key: item for key, item in values.items() if key not in own}
        frame.children = {key: trees[key] for key in frame.value}
        frame.value.update(own)
        frame.children.update(own_trees)

    def document(self) -> Document:
        """The data, the line of every path and the problems found."""
        lines: dict[tuple, int] = {}
        if self.root_tree is not None:
            todo = [((), self.root_tree)]
            while todo:
                path, tree = todo.pop()
                if type(tree) is int:
                    lines[path] = tree
                    continue
                line, children = tree
                lines[path] = line
                if type(children) is dict:
                    todo.extend((path + (key,), child) for key, child in children.items())
                else:
                    todo.extend((path + (i,), child) for i, child in enumerate(children))
        return Document(data=self.root, lines=lines, problems=self.problems)


def _line(tree) -> int:
    return tree if type(tree) is int else tree[0]


def _short_path(path: tuple, parts: int = 6) -> str:
    """The path, its first ``parts`` parts only when deep (a message, not a dump)."""
    return format_path(path) if len(path) <= parts else format_path(path[:parts]) + "..."
