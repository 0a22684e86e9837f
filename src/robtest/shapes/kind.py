"""The record of a shape kind, and the one registry every stage looks kinds up in.

Contract: a :class:`ShapeKind` holds everything robtest knows about one kind
of zone or workspace (``sphere``, ``box``, ...): the key a scene file uses,
its dataclass, how it is read from the scene, its exact segment tests, its
bounding box, its point distance, its scalar reference and how it is drawn.
:func:`register` adds a kind once; the scene loader, the geometry, the graph
builder and the picture then find it with :func:`kind_of` (by a shape's
type) or :func:`zone_kinds` / :func:`workspace_kinds` (by the scene's key).

A hook is a function or the ``"module:function"`` name of one, imported on
its first call (:class:`Lazy`): the heavy implementations live in
:mod:`robtest.geometry` and :mod:`robtest.emit`, which import this package,
so this package names them instead of importing them, and a scene without
implicit zones never loads the interval solver.

Hook signatures (``a``, ``b``: segment ends ``(m, 3) float`` mm; codes
``(m,) int8`` FREE 0, BLOCKED 1, UNDECIDED 2 of :mod:`robtest.geometry.status`):

======================== ======================================================
``parse``                ``parse(field) -> shape | None``: read the kind's mapping
                         through a :class:`~.reader.FieldReader`, reporting every
                         problem (None after one)
``bounds``               ``bounds(shape) -> (low, high) | None``: ``(3,) float``
                         corners of a box holding the closed shape (None: unknown)
``zone_test``            ``test(shape, a, b, clearance) -> codes``: BLOCKED where a
                         segment comes within ``clearance`` mm (touching blocks)
``workspace_test``       ``test(shape, a, b) -> codes``: BLOCKED where a segment
                         leaves the shape; None: the kind cannot be the workspace
``point_distance``       ``distance(shape, points (n, 3)) -> (n,) float`` mm, 0 in
                         the shape; ``inf`` for a point outside whose distance the
                         kind does not know (the clearance is then asked of
                         ``zone_test`` on the point)
``segment_sq_distance``  ``sq(shape, a, b) -> (m,) float`` mm^2, the exact
                         squared distance; None for kinds without one
``scalar_reference``     ``prepare(shape) -> ScalarReference``: the distance one
                         segment at a time in plain Python, for the tests and the
                         benchmark's baseline; None for kinds without one
``outline``              ``outline(shape, frame) -> Outline`` of
                         :mod:`robtest.emit.outlines`; ``frame`` ``(low, high)``
                         bounds what the picture shows, for unbounded shapes
``surface``              ``surface(shape, frame) -> Surface`` of
                         :mod:`robtest.emit.surfaces`: a closed triangle mesh of
                         the boundary, faces outward; None: the drawings use the
                         level set of the outline's sampled field, if it has one
``clearance_test``       ``test(shape, a, b, clearances (m,)) -> codes``: the zone
                         test with one clearance per segment (the arm's link
                         checks grow each capsule by its own bound); None: the
                         kind's ``segment_sq_distance`` decides, else its
                         ``zone_test`` once per distinct clearance
``describe``             ``describe(shape) -> str``: a short note on one shape for
                         the graph's zone statistics and the report (a mesh's
                         triangles, watertight or not); None: nothing to add
======================== ======================================================
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from importlib import import_module
from typing import Any, Callable

__all__ = [
    "Lazy",
    "ShapeKind",
    "register",
    "unregister",
    "kinds",
    "kind_named",
    "kind_of",
    "zone_kinds",
    "workspace_kinds",
]


class Lazy:
    """The function named ``"module:function"``, imported on its first call.

    Examples
    --------
    >>> hypot = Lazy("math:hypot")
    >>> hypot(3.0, 4.0)
    5.0
    """

    __slots__ = ("ref", "_function")

    def __init__(self, ref: str):
        module, sep, name = ref.partition(":")
        if not sep or not module or not name:
            raise ValueError(f"a lazy hook is named 'module:function', got {ref!r}")
        self.ref = ref
        self._function: Callable | None = None

    def resolve(self) -> Callable:
        """The function itself (imported now if it was not yet)."""
        if self._function is None:
            module, _, name = self.ref.partition(":")
            self._function = getattr(import_module(module), name)
        return self._function

    def __call__(self, *args, **kwargs):
        return (self._function or self.resolve())(*args, **kwargs)

    def __repr__(self) -> str:
        return f"Lazy({self.ref!r})"


#: The fields of :class:`ShapeKind` that are hooks (functions or their names).
_HOOKS = (
    "parse",
    "bounds",
    "zone_test",
    "point_distance",
    "outline",
    "workspace_test",
    "segment_sq_distance",
    "scalar_reference",
    "surface",
    "clearance_test",
    "describe",
)


@dataclass(frozen=True)
class ShapeKind:
    """Everything about one kind of shape (see the module's table of hooks).

    Parameters
    ----------
    name : str
        The key a scene file uses (``zones: [{name: x, sphere: {...}}]``).
    shape_type : type
        The frozen dataclass of the kind's shapes.
    parse, bounds, zone_test, point_distance, outline : callable or str
        Required hooks; a ``"module:function"`` string is imported on first use.
    workspace_test, segment_sq_distance, scalar_reference, surface, clearance_test, describe : callable or str, optional
        Hooks a kind may lack (None).
    method : str
        How the segment tests decide, shown in the graph's zone statistics
        (``"closed form"``, ``"interval"``, ...).
    """

    name: str
    shape_type: type
    parse: Any
    bounds: Any
    zone_test: Any
    point_distance: Any
    outline: Any
    workspace_test: Any = None
    segment_sq_distance: Any = None
    scalar_reference: Any = None
    surface: Any = None
    clearance_test: Any = None
    describe: Any = None
    method: str = "closed form"

    def __post_init__(self):
        for field in fields(self):
            value = getattr(self, field.name)
            if field.name in _HOOKS and isinstance(value, str):
                object.__setattr__(self, field.name, Lazy(value))
            elif field.name in _HOOKS and value is not None and not callable(value):
                raise TypeError(f"hook {field.name!r} of kind {self.name!r} is not a function")

    @property
    def can_be_workspace(self) -> bool:
        """True when a scene may use the kind as its workspace."""
        return self.workspace_test is not None


_BY_NAME: dict[str, ShapeKind] = {}
_BY_TYPE: dict[type, ShapeKind] = {}


def register(kind: ShapeKind) -> ShapeKind:
    """Add ``kind`` to the registry; it is then usable everywhere at once.

    Returns
    -------
    ShapeKind
        ``kind`` itself.

    Raises
    ------
    ValueError
        Another kind has the same name or the same dataclass.
    """
    if kind.name in _BY_NAME or kind.shape_type in _BY_TYPE:
        raise ValueError(f"a shape kind named {kind.name!r} or of type "
                         f"{kind.shape_type.__name__} is registered already")
    _BY_NAME[kind.name] = kind
    _BY_TYPE[kind.shape_type] = kind
    return kind


def unregister(name: str) -> None:
    """Remove the kind registered as ``name`` (KeyError if there is none)."""
    kind = _BY_NAME.pop(name)
    del _BY_TYPE[kind.shape_type]


def kinds() -> tuple[ShapeKind, ...]:
    """Every registered kind, in the order of registration."""
    return tuple(_BY_NAME.values())


def kind_named(name: str) -> ShapeKind:
    """The kind a scene file calls ``name`` (KeyError if there is none)."""
    return _BY_NAME[name]


def kind_of(shape) -> ShapeKind:
    """The registered kind of ``shape``.

    Raises
    ------
    TypeError
        No kind is registered for the shape's type (nor for a base class of it).

    Examples
    --------
    >>> import numpy as np
    >>> from robtest.shapes import Sphere
    >>> kind_of(Sphere(np.zeros(3), 1.0)).name
    'sphere'
    """
    for cls in type(shape).__mro__:
        kind = _BY_TYPE.get(cls)
        if kind is not None:
            return kind
    raise TypeError(f"no shape kind registered for a {type(shape).__name__}")


def zone_kinds() -> dict[str, ShapeKind]:
    """Scene key -> kind, for zones (every kind), in the order of registration."""
    return dict(_BY_NAME)


def workspace_kinds() -> dict[str, ShapeKind]:
    """Scene key -> kind, for the workspace (kinds with a workspace test)."""
    return {name: kind for name, kind in _BY_NAME.items() if kind.can_be_workspace}
