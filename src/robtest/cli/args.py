"""Argument types shared by the commands: each rejects with a message argparse prints.

Examples
--------
>>> positive_float("2.5"), non_negative_float("0"), whole_number(1)("3")
(2.5, 0.0, 3)
"""

from __future__ import annotations

import argparse
import math

__all__ = ["positive_float", "non_negative_float", "whole_number", "memory_size"]


def _finite_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be finite, got {text}")
    return value


def positive_float(text: str) -> float:
    """A finite number > 0."""
    value = _finite_float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


def non_negative_float(text: str) -> float:
    """A finite number >= 0."""
    value = _finite_float(text)
    if not value >= 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text}")
    return value


def whole_number(least: int, most: int | None = None):
    """The type of a whole number >= ``least`` (and <= ``most`` when given)."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
        if value < least:
            raise argparse.ArgumentTypeError(f"must be >= {least}, got {value}")
        if most is not None and value > most:
            raise argparse.ArgumentTypeError(f"must be <= {most}, got {value}")
        return value

    return parse


def worker_count(text: str) -> int:
    """``--workers``, ``-j``: a whole number from 1 to :data:`robtest.limits.MAX_WORKERS`."""
    from ..limits import MAX_WORKERS

    return whole_number(1, MAX_WORKERS)(text)


def memory_size(text: str) -> int:
    """``--max-memory``: a size in bytes (see :func:`robtest.limits.parse_size`)."""
    from ..limits import parse_size

    try:
        return parse_size(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
