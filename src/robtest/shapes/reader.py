"""What a shape parser needs of the scene's field-reading layer.

Contract: a parser (the ``parse`` hook of a :class:`~.kind.ShapeKind`) reads
its kind's mapping through an object of this protocol, the scene's
:class:`robtest.scene.fields.Field`, passed in by the scene loader (this
package does not import the scene). Every reader returns the checked value,
or None after reporting a located problem; nothing raises, so a scene's
problems are all reported at once.
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np

__all__ = ["FieldReader"]


class FieldReader(Protocol):
    """One value of the scene with its location (see :class:`robtest.scene.fields.Field`)."""

    #: The value as parsed from the file (a sentinel when the user did not write it).
    value: Any

    @property
    def missing(self) -> bool:
        """True when the user did not write this value."""

    def at(self, key) -> "FieldReader":
        """The child ``key`` of a mapping or index of a list."""

    def items(self) -> list["FieldReader"]:
        """The elements of a list (empty when not a list)."""

    def report(self, message: str) -> None:
        """Add a problem about this value, located at it."""

    def mapping(self, required: tuple[str, ...] = (), optional: tuple[str, ...] = ()) -> bool:
        """Check the keys of a mapping; False when it is not a mapping at all."""

    def number(self, *, minimum: float | None = None, above: float | None = None,
               default: Any = ...) -> float | None:
        """A finite number, ``>= minimum`` and ``> above`` when given."""

    def integer(self, *, minimum: int | None = None, maximum: int | None = None,
                default: Any = ...) -> int | None:
        """An integer ``>= minimum`` and ``<= maximum`` when given."""

    def text(self, *, default: Any = ..., nonempty: bool = True) -> str | None:
        """A string."""

    def vector(self, size: int = 3, *, default: Any = ...) -> np.ndarray | None:
        """A list of ``size`` finite numbers as a ``(size,) float`` array."""

    def file_bytes(self) -> tuple[str, bytes] | None:
        """``(name, data)`` of the file this string names (resolved against the
        scene's folder, read within its limits), or None after reporting why not."""

    def quaternion(self, *, default: Any = ...) -> tuple[float, float, float, float] | None:
        """A unit quaternion ``(w, x, y, z)``, normalised."""

    def describe(self, value) -> str:
        """How a wrong value is shown in a message (``null``, ``a list of 2``, ...)."""

    def format_number(self, value: float) -> str:
        """A number as shown in a message, as short as it is exact (``5``, ``0.25``)."""
