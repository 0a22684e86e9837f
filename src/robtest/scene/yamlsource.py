"""Reading a scene file's text into plain data, keeping the line of every value.

Contract: :func:`parse_document` turns YAML (safe: no Python objects) or JSON
text into plain ``dict`` / ``list`` / scalar data and a map from each value's
path (``("zones", 2, "radius")``) to its 1-based line, so that later checks can
say ``cell.yaml:12: zones[2].radius: ...``. A syntax error raises
:class:`~robtest.errors.SceneError` at once with its line; duplicate keys are
returned as problems (the first occurrence is kept) so that they are reported
together with everything else. Nothing of PyYAML leaves this module.

Numbers follow YAML 1.2 / JSON as users expect: ``1e3`` is a float (PyYAML's
YAML 1.1 rules would make it a string).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import yaml

from ..errors import SceneError

__all__ = ["Document", "parse_document", "format_path"]


# libyaml's parser when PyYAML was built with it (4-5 times faster on large
# scenes), else the pure-Python one; both give the same nodes and marks.
_BaseLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _SceneLoader(_BaseLoader):
    """Safe loader that also reads exponent floats without a dot (``1e3``, ``-2E-4``)."""


_SceneLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?[0-9]+(?:\.[0-9]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


@dataclass
class Document:
    """A parsed scene file.

    Attributes
    ----------
    data : object
        The plain data (``dict``, ``list``, ``str``, ``int``, ``float``, ``bool``, None).
    lines : dict of tuple to int
        1-based line of the value at each path (keys and indices from the root).
    problems : list of (int, str)
        Problems found while reading (duplicate keys, bad merges): the line and
        the message, which starts with the value's path.
    """

    data: object
    lines: dict[tuple, int] = field(default_factory=dict)
    problems: list[tuple[int, str]] = field(default_factory=list)


def format_path(path: tuple) -> str:
    """``("zones", 2, "radius")`` -> ``"zones[2].radius"``; the root is ``"(scene)"``."""
    text = ""
    for part in path:
        if isinstance(part, int):
            text += f"[{part}]"
        else:
            text += f".{part}" if text else str(part)
    return text or "(scene)"


def parse_document(text: str, name: str, *, json_text: bool = False) -> Document:
    """Parse scene text, keeping lines.

    Parameters
    ----------
    text : str
        The file's content.
    name : str
        How to name the file in messages (``cell.yaml``).
    json_text : bool
        The text is JSON: tabs between tokens (valid JSON, not valid YAML
        indentation) are read as spaces. JSON strings cannot hold a raw tab,
        so this changes no value and keeps every line.

    Returns
    -------
    Document

    Raises
    ------
    SceneError
        On a syntax error, with its line, or when the file holds more than
        one YAML document.

    Examples
    --------
    >>> doc = parse_document("robtest: 1\\nclearance: 1e1\\n", "s.yaml")
    >>> doc.data, doc.lines[("clearance",)]
    ({'robtest': 1, 'clearance': 10.0}, 2)
    """
    if json_text:
        text = text.replace("\t", " ")
    loader = _SceneLoader(text)
    try:
        root = loader.get_single_node()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"{name}:{mark.line + 1}" if mark is not None else name
        what = exc.problem or exc.context or "invalid syntax"
        raise SceneError([f"{where}: invalid {'JSON' if json_text else 'YAML'}: {what}"]) from None
    except yaml.YAMLError as exc:  # not marked: e.g. a bad character in the stream
        raise SceneError([f"{name}: invalid YAML: {exc}"]) from None
    finally:
        loader.dispose()
    doc = Document(data=None)
    if root is not None:
        doc.data = _plain(root, (), doc, _SceneLoader(""))
    return doc


def _plain(node: yaml.Node, path: tuple, doc: Document, loader: yaml.SafeLoader):
    """The plain value of ``node``, recording lines and duplicate keys in ``doc``."""
    doc.lines[path] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        result: dict = {}
        own = [(k, v) for k, v in node.value if k.tag != "tag:yaml.org,2002:merge"]
        if len(own) != len(node.value):
            merged = _merged_pairs(node, loader, own)
            if merged is None:
                doc.problems.append((
                    node.start_mark.line + 1,
                    f"{format_path(path)}: a merge key '<<' must name a mapping or a list of mappings",
                ))
            else:
                own = [pair for pair in merged if _scalar(pair[0], loader) not in
                       {_scalar(k, loader) for k, _ in own}] + own
        for key_node, value_node in own:
            key = _scalar(key_node, loader)
            if not isinstance(key, (str, int, float, bool)) and key is not None:
                key = str(key)
            if key in result:
                first = doc.lines[path + (key,)]
                doc.problems.append((
                    key_node.start_mark.line + 1,
                    f"{_join(path, key)}: duplicate key (first on line {first})",
                ))
                continue
            result[key] = _plain(value_node, path + (key,), doc, loader)
            # the key's own line is where the user looks for a scalar value
            doc.lines[path + (key,)] = key_node.start_mark.line + 1
        return result
    if isinstance(node, yaml.SequenceNode):
        return [_plain(item, path + (i,), doc, loader) for i, item in enumerate(node.value)]
    return _scalar(node, loader)


def _merged_pairs(node: yaml.MappingNode, loader: yaml.SafeLoader, own: list) -> list | None:
    """The ``(key, value)`` nodes a ``<<`` merge brings in, one per key.

    A mapping's own keys override merged ones; between merged mappings the
    precedence is that of PyYAML's safe loader, so a scene means what
    ``yaml.safe_load`` reads. None when a merge names something else.
    """
    flat = yaml.MappingNode(node.tag, list(node.value), node.flow_style,
                            node.start_mark, node.end_mark)
    try:
        loader.flatten_mapping(flat)
    except yaml.constructor.ConstructorError:
        return None
    own_ids = {id(k) for k, _ in own}
    pairs: dict = {}
    for key_node, value_node in flat.value:  # later pairs win, as when PyYAML constructs
        if id(key_node) not in own_ids:
            pairs[_scalar(key_node, loader)] = (key_node, value_node)
    return list(pairs.values())


def _scalar(node: yaml.Node, loader: yaml.SafeLoader):
    if isinstance(node, yaml.ScalarNode):
        try:
            return loader.construct_object(node, deep=True)
        except yaml.constructor.ConstructorError:
            return node.value  # an unknown tag: keep the text, the checks will reject it
    return f"<{node.id}>"  # a complex mapping key: never a valid key, reported as unknown


def _join(path: tuple, key) -> str:
    return format_path(path + (key,))
