"""Shapes of zones and workspaces: one dataclass and one record per kind.

Contract: this is a leaf package (it imports nothing of robtest but
:mod:`robtest.errors` and :mod:`robtest.tolerances`). Each kind is a frozen
dataclass in mm and a :class:`ShapeKind` record registered once, holding
everything about the kind: how the scene reads it, its exact segment tests,
its bounds, its point distance, its scalar reference and its drawing (see
:mod:`.kind`). The scene loader, :mod:`robtest.geometry`, the graph builder
and the picture look a kind up with :func:`kind_of`, so a new kind is one
:func:`register` call:

- :mod:`.primitives`: ``sphere``, ``box``, ``cylinder``, ``capsule`` (closed forms);
- :mod:`.implicit`: ``implicit``, inequalities over ``x, y, z`` read by :mod:`.expr`
  and tested by interval refutation;
- :mod:`.mesh`: ``mesh``, a triangle mesh file (STL, OBJ) tested with coal.

Examples
--------
>>> [kind.name for kind in kinds()]
['sphere', 'box', 'cylinder', 'capsule', 'implicit', 'mesh']
>>> list(workspace_kinds())
['sphere', 'implicit']
"""

from typing import Union

from .kind import (
    Lazy,
    ShapeKind,
    kind_named,
    kind_of,
    kinds,
    register,
    unregister,
    workspace_kinds,
    zone_kinds,
)
from .primitives import Box, Capsule, Cylinder, Sphere
from .implicit import Implicit  # noqa: I001  (registered after the primitives: the scene lists kinds in this order)
from .mesh import Mesh  # noqa: I001  (then the meshes)
from .reader import FieldReader

#: The built-in kinds' dataclasses (a registered kind may add its own).
Shape = Union[Sphere, Box, Cylinder, Capsule, Implicit, Mesh]

__all__ = [
    "Sphere",
    "Box",
    "Cylinder",
    "Capsule",
    "Implicit",
    "Mesh",
    "Shape",
    "ShapeKind",
    "Lazy",
    "FieldReader",
    "register",
    "unregister",
    "kinds",
    "kind_named",
    "kind_of",
    "zone_kinds",
    "workspace_kinds",
]
