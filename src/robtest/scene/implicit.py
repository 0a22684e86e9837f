"""The ``implicit`` zone and workspace kind of a scene file.

Contract: ``{inequalities: [TEXT, ...], box: [[xlo, xhi], [ylo, yhi], [zlo, zhi]]}``
reads into :class:`~.model.Implicit`, the region where every inequality over
``x, y, z`` holds (inside ``box`` when given). Each text is parsed here, so a
loaded scene's inequalities are always valid; a syntax error is reported at
``inequalities[i]`` with its column (``col 12: expected ')'``). The box needs
``low < high`` on every axis. Optional ``precision`` (mm, > 0, default
0.001) and ``max_boxes`` (>= 1, default 4000) bound the interval solver's
work per move.
"""

from __future__ import annotations

import numpy as np

from ..geometry.expr import ExpressionError, parse_inequality
from .fields import Field, describe, format_number
from .model import Implicit

__all__ = ["parse_implicit"]


def parse_implicit(f: Field) -> Implicit | None:
    """``{inequalities: [...], box?: [[lo, hi], [lo, hi], [lo, hi]], precision?, max_boxes?}``.

    Examples
    --------
    >>> from robtest.scene.fields import Problems
    >>> problems = Problems()
    >>> spec = {"inequalities": ["x^2 + y^2 <= (300"]}
    >>> parse_implicit(Field(spec, ("zones", 0, "implicit"), problems)) is None
    True
    >>> problems.items
    ["zones[0].implicit.inequalities[0]: col 18: expected ')', found the end of the text"]
    """
    if not f.mapping(required=("inequalities",), optional=("box", "precision", "max_boxes")):
        return None
    texts = _inequalities(f.at("inequalities"))
    box = _box(f.at("box"))
    precision = f.at("precision").number(above=0, default=Implicit.precision_mm)
    max_boxes = f.at("max_boxes").integer(minimum=1, default=Implicit.max_boxes)
    if texts is None or box is False or precision is None or max_boxes is None:
        return None
    return Implicit(inequalities=texts, box=box, precision_mm=precision, max_boxes=max_boxes)


def _inequalities(f: Field) -> tuple[str, ...] | None:
    if f.missing:
        return None
    if not isinstance(f.value, list) or not f.value:
        f.report(f"must be a non-empty list of inequalities (strings), got {describe(f.value)}")
        return None
    texts = []
    for item in f.items():
        text = item.text()
        if text is None:
            continue
        try:
            parse_inequality(text)
        except ExpressionError as exc:
            item.report(str(exc))
            continue
        texts.append(text)
    return tuple(texts) if len(texts) == len(f.value) else None


def _box(f: Field) -> np.ndarray | None | bool:
    """The box ``(3, 2) float``, None when absent, False after a problem."""
    if f.missing:
        return None
    if not isinstance(f.value, list) or len(f.value) != 3:
        f.report(
            f"must be a list of 3 [low, high] ranges for x, y, z, got {describe(f.value)}"
        )
        return False
    rows = [item.vector(2) for item in f.items()]
    if any(row is None for row in rows):
        return False
    ok = True
    for axis, (low, high) in enumerate(rows):
        if not low < high:
            f.at(axis).report(
                f"low must be < high, got [{format_number(low)}, {format_number(high)}]"
            )
            ok = False
    return np.array(rows, dtype=float) if ok else False
