"""Mesh zones: decoding STL and OBJ files (trimesh) and exact segment tests (coal).

Contract: :func:`decode_mesh` turns a file's bytes into a
:class:`~robtest.shapes.Mesh` in mm in the scene frame, or raises
:class:`~robtest.errors.MeshError` saying what is wrong (with the file's line
for text formats). The tests of the ``mesh`` kind's record:

- :func:`mesh_clearance_status` (and :func:`mesh_status`, one clearance for
  all): BLOCKED where a segment comes within its clearance of the mesh
  (touching blocks), decided by coal's collision test of the segment against
  the mesh's bounding-volume hierarchy with the clearance as its security
  margin; for a watertight mesh also where the segment lies inside the solid
  (its start point inside, by the generalized winding number: a segment that
  does not touch the surface is wholly inside or wholly outside);
- :func:`mesh_sq_distance`, :func:`mesh_point_distance`: coal's exact
  distance to the surface (0 where touching and, for a watertight mesh,
  inside).

coal (the successor of hpp-fcl, BSD) is chosen over python-fcl: it is
maintained, its collision test takes a security margin (a capsule against a
5,120-triangle mesh decided in about 6 us here, its distance in about 24 us)
and its distance reports penetration, where python-fcl (FCL 0.7) returns -1
on contact. Neither has a batch query: the segments are culled by their
boxes and framed in numpy, then coal is called once per segment left.
Distances are in floating point; coal's GJK stops at 1e-6 mm.
"""

from __future__ import annotations

import io
import logging
import math
import weakref
from pathlib import Path

import coal
import numpy as np
import trimesh
from trimesh.exchange.obj import load_obj
from trimesh.exchange.stl import load_stl_ascii, load_stl_binary

from ..errors import MeshError
from ..geometry.status import BLOCKED
from ..shapes import Mesh
from ..tolerances import MAX_LENGTH_MM

__all__ = [
    "MESH_FORMATS",
    "decode_mesh",
    "mesh_status",
    "mesh_clearance_status",
    "mesh_sq_distance",
    "mesh_point_distance",
    "winding_numbers",
    "describe_mesh",
    "segment_frames",
]

# trimesh reports through logging; without a handler Python would print its warnings on stderr
logging.getLogger("trimesh").addHandler(logging.NullHandler())

#: Binary STL: an 80-byte header, a uint32 triangle count, 50 bytes per triangle.
_STL_HEADER = 84
_STL_TRIANGLE = 50


def _read_stl(data: bytes) -> tuple[np.ndarray, np.ndarray]:
    """Triangle corners of a binary or ASCII STL: ``vertices (3f, 3)``, ``faces (f, 3)``."""
    if len(data) >= _STL_HEADER:
        count = int.from_bytes(data[80:84], "little")
        if _STL_HEADER + _STL_TRIANGLE * count == len(data):
            loaded = load_stl_binary(io.BytesIO(data))
            return _arrays(loaded)
    if data.lstrip()[:5].lower() == b"solid" and b"\x00" not in data:
        text = _text(data)
        try:
            loaded = load_stl_ascii(io.BytesIO(text.encode("utf-8")))
        except ValueError:
            loaded = None
        vertices, faces = _arrays(loaded) if loaded is not None else (None, None)
        if vertices is None or not len(faces) or not np.isfinite(vertices).all():
            line, why = _ascii_stl_problem(text)
            raise MeshError(why, line)
        return vertices, faces
    if len(data) < _STL_HEADER:
        raise MeshError(f"not an STL file: {len(data)} bytes, shorter than a binary STL's header "
                        "(84 bytes), and not an ASCII STL (which starts with 'solid')")
    count = int.from_bytes(data[80:84], "little")
    raise MeshError(f"a binary STL whose header counts {count:,} triangles has {len(data):,} bytes, "
                    f"not {_STL_HEADER + _STL_TRIANGLE * count:,}: truncated or damaged")


def _text(data: bytes) -> str:
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise MeshError("not a UTF-8 text file (an ASCII STL or OBJ is text)") from None


def _numbers(tokens: list[str]) -> bool:
    try:
        return all(math.isfinite(float(t)) for t in tokens)
    except ValueError:
        return False


def _ascii_stl_problem(text: str) -> tuple[int | None, str]:
    """Where an ASCII STL that trimesh could not read goes wrong: ``(line, what)``."""
    corners = 0
    seen_end = False
    lines = text.splitlines()
    for number, line in enumerate(lines, start=1):
        words = line.split()
        if not words:
            continue
        key = words[0].lower()
        if key == "vertex":
            if len(words) != 4 or not _numbers(words[1:]):
                return number, "a vertex needs 3 finite numbers ('vertex x y z')"
            corners += 1
        elif key == "endloop":
            if corners != 3:
                return number, f"a facet needs 3 vertices, this one has {corners}"
            corners = 0
        elif key == "endsolid":
            seen_end = True
    if not seen_end:
        return len(lines) or None, "the file ends before 'endsolid': truncated"
    return None, "holds no triangles"


def _obj_problem(text: str) -> tuple[int | None, str]:
    """Where an OBJ that trimesh could not read goes wrong: ``(line, what)``."""
    lines = text.splitlines()
    vertices = sum(1 for line in lines if line.split()[:1] == ["v"])
    seen = 0
    for number, line in enumerate(lines, start=1):
        words = line.split()
        if not words:
            continue
        if words[0] == "v":
            seen += 1
            if len(words) < 4 or not _numbers(words[1:4]):
                return number, "a vertex needs 3 finite numbers ('v x y z')"
        elif words[0] == "f":
            if len(words) < 4:
                return number, "a face needs at least 3 vertices ('f i j k')"
            for word in words[1:]:
                head = word.split("/")[0]
                try:
                    index = int(head)
                except ValueError:
                    return number, f"a face's vertex must be an index, got {head[:20]!r}"
                # 1-based; negative counts back from the vertices read so far
                if index == 0 or index > vertices or index < -seen:
                    return number, f"vertex index {index} is out of range (the file has {vertices} vertices)"
    return None, "holds no triangles"


def _read_obj(data: bytes) -> tuple[np.ndarray, np.ndarray]:
    text = _text(data)
    try:
        loaded = load_obj(io.BytesIO(text.encode("utf-8")), skip_materials=True)
    except (ValueError, IndexError, KeyError, TypeError):
        loaded = None
    vertices, faces = (None, None)
    if loaded is not None:
        parts = [_arrays(g) for g in loaded.get("geometry", {}).values()]
        parts = [p for p in parts if p[0] is not None and len(p[1])]
        if parts:
            offsets = np.cumsum([0] + [len(v) for v, _ in parts[:-1]])
            vertices = np.concatenate([v for v, _ in parts])
            faces = np.concatenate([f + k for (_, f), k in zip(parts, offsets)])
    if vertices is None or not np.isfinite(vertices).all():
        line, why = _obj_problem(text)
        raise MeshError(why, line)
    return vertices, faces


def _arrays(loaded: dict) -> tuple[np.ndarray | None, np.ndarray | None]:
    if "vertices" not in loaded or "faces" not in loaded:
        return None, None
    vertices = np.asarray(loaded["vertices"], dtype=np.float64)
    if vertices.size % 3:  # a vertex line with fewer than 3 numbers (trimesh keeps them flat)
        return None, None
    vertices = vertices.reshape(-1, 3)
    faces = np.asarray(loaded["faces"], dtype=np.int64)
    if faces.ndim != 2 or faces.shape[1] != 3:
        return None, None
    return vertices, faces


#: File suffix -> reader of its triangles.
MESH_FORMATS = {".stl": _read_stl, ".obj": _read_obj}


def decode_mesh(data: bytes, name: str, unit_mm: float = 1.0, rotation=None, at=None) -> Mesh:
    """The mesh of a file's bytes, its coordinates times ``unit_mm`` then placed by ``rotation``, ``at``.

    Parameters
    ----------
    data : bytes
        The file's content (STL binary or ASCII, OBJ).
    name : str
        The file's name as the scene gives it (its suffix picks the format).
    unit_mm : float
        One unit of the file in mm (1000: a file in metres).
    rotation : (3, 3) float, optional
        The file's axes in the scene frame (identity).
    at : (3,) float, optional
        Where the file's origin is in the scene frame, mm (origin).

    Returns
    -------
    Mesh
        Duplicate vertices merged (STL repeats them per triangle);
        ``watertight`` when every edge is shared by two triangles with a
        consistent winding.

    Raises
    ------
    MeshError
        An unknown suffix, a damaged, truncated or empty file, non-finite
        coordinates, a mesh beyond 1 km.

    Examples
    --------
    >>> text = b"solid t\\nfacet normal 0 0 1\\nouter loop\\nvertex 0 0 0\\nvertex 1 0 0\\nvertex 0 1 0\\n"
    >>> mesh = decode_mesh(text + b"endloop\\nendfacet\\nendsolid t\\n", "t.stl", unit_mm=1000)
    >>> mesh.vertices.max(axis=0).tolist(), mesh.watertight
    ([1000.0, 1000.0, 0.0], False)
    >>> decode_mesh(text, "t.stl")
    Traceback (most recent call last):
    robtest.errors.MeshError: the file ends before 'endsolid': truncated
    """
    suffix = Path(name).suffix.lower()
    reader = MESH_FORMATS.get(suffix)
    if reader is None:
        raise MeshError(f"must be an STL or OBJ file ({', '.join(MESH_FORMATS)}), got "
                        f"{suffix or 'no suffix'!r}")
    vertices, faces = reader(data)
    if not len(faces):
        raise MeshError("holds no triangles")
    if np.any((faces < 0) | (faces >= len(vertices))):
        raise MeshError("a triangle refers to a vertex the file does not have")
    bad = ~np.isfinite(vertices).all(axis=1)
    if bad.any():
        raise MeshError(f"vertex {int(np.argmax(bad)) + 1} is not 3 finite numbers")
    rotation = np.eye(3) if rotation is None else np.asarray(rotation, dtype=float)
    at = np.zeros(3) if at is None else np.asarray(at, dtype=float)
    with np.errstate(over="ignore", invalid="ignore"):
        placed = (vertices * unit_mm) @ rotation.T + at
    if not np.all(np.abs(placed) <= MAX_LENGTH_MM):
        raise MeshError(f"reaches beyond ±{MAX_LENGTH_MM:g} mm (1 km) once scaled and placed: "
                        "is the scale right? (metres per unit of the file: 0.001 for millimetres)")
    mesh = trimesh.Trimesh(placed, faces, process=True)
    if not len(mesh.faces) or not mesh.area > 0:
        raise MeshError("holds no triangle of non-zero area")
    if mesh.is_watertight:
        trimesh.repair.fix_winding(mesh)
    solid = bool(mesh.is_watertight and mesh.is_winding_consistent)
    return Mesh(vertices=np.array(mesh.vertices, dtype=float), faces=np.array(mesh.faces, dtype=np.int64),
                watertight=solid, file=name)


def describe_mesh(mesh: Mesh) -> str:
    """``5,120 triangles, watertight`` or ``..., not watertight (its surface only)``."""
    closed = "watertight" if mesh.watertight else "not watertight (its surface only)"
    source = f"{mesh.file}: " if mesh.file else ""
    return f"{source}{len(mesh.faces):,} triangles, {closed}"


# -- coal ------------------------------------------------------------------------------------------


#: Vertices of a mesh kept for the quick test that a segment is within reach of one (blocked).
_PROBE_VERTICES = 128


class _Prepared:
    """What the tests need of one mesh, built on first use.

    Before coal, two exact numpy tests settle most segments: farther than
    the clearance from the mesh's bounding ball (free), or within it of one
    of a spread sample of its vertices (blocked: a vertex is on the mesh).
    """

    def __init__(self, mesh: Mesh):
        self.bvh = coal.BVHModelOBBRSS()
        self.bvh.beginModel(len(mesh.faces), len(mesh.vertices))
        self.bvh.addVertices(np.ascontiguousarray(mesh.vertices, dtype=np.float64))
        self.bvh.addTriangles(np.ascontiguousarray(mesh.faces, dtype=np.int64))
        self.bvh.endModel()
        self.low, self.high = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
        self.centre = 0.5 * (self.low + self.high)
        self.radius = float(np.max(np.linalg.norm(mesh.vertices - self.centre, axis=1)))
        step = max(1, len(mesh.vertices) // _PROBE_VERTICES)
        self.probes = np.ascontiguousarray(mesh.vertices[::step][:_PROBE_VERTICES])
        self.triangles = mesh.triangles
        self.identity = coal.Transform3s()


_PREPARED: "weakref.WeakKeyDictionary[Mesh, _Prepared]" = weakref.WeakKeyDictionary()


def _prepared(mesh: Mesh) -> _Prepared:
    found = _PREPARED.get(mesh)
    if found is None:
        found = _PREPARED[mesh] = _Prepared(mesh)
    return found


def segment_frames(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Lengths ``(m,)``, rotations ``(m, 3, 3)`` (z along the segment) and centres ``(m, 3)``:
    where coal's capsule (along its z axis, centred) is each segment."""
    d = b - a
    length = np.linalg.norm(d, axis=1)
    z = np.divide(d, length[:, None], out=np.tile([0.0, 0.0, 1.0], (len(d), 1)), where=length[:, None] > 0)
    helper = np.where(np.abs(z[:, :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x, axis=1)[:, None]
    y = np.cross(z, x)
    return length, np.stack([x, y, z], axis=2), 0.5 * (a + b)


def _near(prep: _Prepared, a: np.ndarray, b: np.ndarray, reach: np.ndarray) -> np.ndarray:
    """Rows whose segment's box meets the mesh's box grown by ``reach``."""
    low, high = np.minimum(a, b), np.maximum(a, b)
    r = reach[:, None]
    return np.flatnonzero(np.all((low <= prep.high + r) & (high >= prep.low - r), axis=1))


def mesh_clearance_status(mesh: Mesh, a: np.ndarray, b: np.ndarray, clearances) -> np.ndarray:
    """BLOCKED where segment ``k`` comes within ``clearances[k]`` mm of the mesh (or lies inside it).

    Parameters
    ----------
    mesh : Mesh
    a, b : (m, 3) float
        Segment ends, mm.
    clearances : (m,) float or float
        Each segment's clearance, mm (>= 0).

    Returns
    -------
    (m,) int8
        FREE 0, BLOCKED 1.

    Examples
    --------
    >>> square = Mesh(np.array([[0.0, 0, 0], [100, 0, 0], [100, 100, 0], [0, 100, 0]]),
    ...               np.array([[0, 1, 2], [0, 2, 3]]), watertight=False)
    >>> a, b = np.array([[50.0, 50, 10], [50, 50, 10]]), np.array([[150.0, 50, 10], [150, 50, 10]])
    >>> mesh_clearance_status(square, a, b, np.array([10.0, 9.99])).tolist()
    [1, 0]
    """
    a = np.asarray(a, dtype=float).reshape(-1, 3)
    b = np.asarray(b, dtype=float).reshape(-1, 3)
    reach = np.broadcast_to(np.asarray(clearances, dtype=float), (len(a),))
    codes = np.zeros(len(a), dtype=np.int8)
    prep = _prepared(mesh)
    rows = _near(prep, a, b, reach)
    if len(rows):
        ball = _point_segment_sq(prep.centre[None], a[rows], b[rows])[:, 0]
        rows = rows[ball <= (prep.radius + reach[rows]) ** 2]
    if len(rows):
        probe = _point_segment_sq(prep.probes, a[rows], b[rows]).min(axis=1)
        touch = probe <= reach[rows] ** 2
        codes[rows[touch]] = BLOCKED
        rows = rows[~touch]
    if not len(rows):
        return codes
    length, rotation, centre = segment_frames(a[rows], b[rows])
    request = coal.CollisionRequest()
    result = coal.CollisionResult()
    capsule = coal.Capsule(0.0, 0.0)
    bvh, identity = prep.bvh, prep.identity
    hit = np.zeros(len(rows), dtype=bool)
    for k in range(len(rows)):
        capsule.halfLength = 0.5 * length[k]
        request.security_margin = reach[rows[k]]
        result.clear()
        hit[k] = coal.collide(capsule, coal.Transform3s(rotation[k], centre[k]), bvh, identity, request, result)
    codes[rows[hit]] = BLOCKED
    if mesh.watertight:
        # clear of the surface: wholly inside or wholly outside, as its start point
        clear = rows[~hit]
        starts = a[clear]
        boxed = np.all((starts >= prep.low) & (starts <= prep.high), axis=1)
        clear, starts = clear[boxed], starts[boxed]
        if len(clear):
            unique, back = np.unique(starts, axis=0, return_inverse=True)
            inside = np.abs(winding_numbers(prep.triangles, unique)) > 0.5
            codes[clear[inside[back.ravel()]]] = BLOCKED
    return codes


def _point_segment_sq(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``(m, p)`` squared distances of points ``(p, 3)`` to segments ``(m, 3)``."""
    d = b - a
    dd = np.einsum("mi,mi->m", d, d)
    rel = points[None, :, :] - a[:, None, :]
    t = np.einsum("mpi,mi->mp", rel, d) / np.where(dd > 0, dd, 1.0)[:, None]
    t = np.clip(t, 0.0, 1.0)
    gap = rel - t[..., None] * d[:, None, :]
    return np.einsum("mpi,mpi->mp", gap, gap)


def mesh_status(mesh: Mesh, a: np.ndarray, b: np.ndarray, clearance: float) -> np.ndarray:
    """BLOCKED where a segment comes within ``clearance`` of the mesh: the kind's zone test."""
    return mesh_clearance_status(mesh, a, b, np.full(len(a), float(clearance)))


def mesh_sq_distance(mesh: Mesh, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``(m,)`` squared distances, mm^2, of segments to the mesh (0 touching, and inside a watertight one)."""
    a = np.asarray(a, dtype=float).reshape(-1, 3)
    b = np.asarray(b, dtype=float).reshape(-1, 3)
    prep = _prepared(mesh)
    length, rotation, centre = segment_frames(a, b)
    request = coal.DistanceRequest()
    result = coal.DistanceResult()
    capsule = coal.Capsule(0.0, 0.0)
    out = np.empty(len(a))
    for k in range(len(a)):
        capsule.halfLength = 0.5 * length[k]
        result.clear()
        out[k] = coal.distance(capsule, coal.Transform3s(rotation[k], centre[k]), prep.bvh, prep.identity,
                               request, result)
    out = np.maximum(out, 0.0)
    if mesh.watertight:
        clear = np.flatnonzero(out > 0)
        if len(clear):
            inside = np.abs(winding_numbers(prep.triangles, a[clear])) > 0.5
            out[clear[inside]] = 0.0
    return out * out


def mesh_point_distance(mesh: Mesh, points: np.ndarray) -> np.ndarray:
    """``(n,)`` distances, mm, of points to the mesh (0 inside a watertight one)."""
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    return np.sqrt(mesh_sq_distance(mesh, p, p))


#: Point-triangle pairs per block of the winding numbers (bounds the temporaries to some MB).
_WINDING_BLOCK = 1 << 18


def winding_numbers(triangles: np.ndarray, points: np.ndarray) -> np.ndarray:
    """The generalized winding number of each point: ``+-1`` inside a closed mesh, 0 outside.

    The sum over the triangles of the solid angle each spans seen from the
    point, over 4 pi (Van Oosterom and Strackee's formula; Jacobson, Kavan and
    Sorkine-Hornung 2013). Exact for points off the surface of a closed mesh
    with a consistent winding, whatever its orientation (the sign).

    Parameters
    ----------
    triangles : (f, 3, 3) float
    points : (n, 3) float

    Returns
    -------
    (n,) float

    Examples
    --------
    >>> import trimesh
    >>> box = trimesh.creation.box(extents=[2, 2, 2])
    >>> np.round(winding_numbers(box.triangles, np.array([[0.0, 0, 0], [3.0, 0, 0]])), 9).tolist()
    [1.0, 0.0]
    """
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    out = np.zeros(len(points))
    step = max(1, _WINDING_BLOCK // max(len(triangles), 1))
    for start in range(0, len(points), step):
        p = points[start:start + step, None, None, :]
        corners = triangles[None] - p  # (k, f, 3, 3)
        lengths = np.linalg.norm(corners, axis=-1)
        u, v, w = corners[..., 0, :], corners[..., 1, :], corners[..., 2, :]
        lu, lv, lw = lengths[..., 0], lengths[..., 1], lengths[..., 2]
        numerator = np.einsum("kfi,kfi->kf", u, np.cross(v, w))
        denominator = (lu * lv * lw + np.einsum("kfi,kfi->kf", u, v) * lw
                       + np.einsum("kfi,kfi->kf", u, w) * lv + np.einsum("kfi,kfi->kf", v, w) * lu)
        out[start:start + step] = np.arctan2(numerator, denominator).sum(axis=1) / (2 * np.pi)
    return out
