"""Mesh zones: files read with located errors, coal's tests against independent references.

References: trimesh's own closest points (its proximity queries) on densely
sampled segments (a distance is 1-Lipschitz, so sampling every ``h`` mm
brackets it to ``h / 2``), trimesh's ray-based inside test for the winding
numbers, and the primitive zones themselves: a box and a sphere exported as
meshes give the graph of the primitives wherever a move is farther from the
clearance than the mesh's approximation error.
"""

from __future__ import annotations

import json
import struct
import subprocess
import sys

import numpy as np
import pytest
import trimesh
from trimesh.proximity import closest_point

from processes import EXAMPLES, robtest, robtest_with
from robtest.collide.meshes import (decode_mesh, mesh_clearance_status, mesh_point_distance, mesh_sq_distance,
                                    mesh_status, winding_numbers)
from robtest.emit.outlines import mesh_outline
from robtest.emit.surfaces import mesh_surface
from robtest.errors import MeshError, SceneError
from robtest.geometry.frames import matrix_from_quaternion
from robtest.geometry.segments import segment_sq_distance
from robtest.graph.build import build_graph
from robtest.scene import load_scene
from robtest.shapes import Box, Mesh, Sphere, kind_of

RNG = np.random.default_rng(18)


def _mesh(t: trimesh.Trimesh, name="part.stl") -> Mesh:
    return decode_mesh(t.export(file_type="stl"), name)


def _reference_sq(t: trimesh.Trimesh, a, b, step=1.0):
    """``(low, high)`` of the squared distance of each segment to the surface, by sampling every ``step`` mm."""
    out_lo, out_hi = [], []
    for p, q in zip(a, b):
        n = max(2, int(np.ceil(np.linalg.norm(q - p) / step)) + 1)
        samples = p + np.linspace(0, 1, n)[:, None] * (q - p)
        _, d, _ = closest_point(t, samples)
        h = np.linalg.norm(q - p) / (n - 1)
        out_hi.append(d.min() ** 2)
        out_lo.append(max(d.min() - h / 2, 0.0) ** 2)
    return np.array(out_lo), np.array(out_hi)


# -- reading files -------------------------------------------------------------------------------


@pytest.mark.parametrize("file_type, name", [("stl", "p.stl"), ("stl_ascii", "p.STL"), ("obj", "p.obj")])
def test_every_format_reads_to_the_same_watertight_mesh(file_type, name):
    source = trimesh.creation.icosphere(subdivisions=2, radius=50)
    data = source.export(file_type=file_type)
    mesh = decode_mesh(data.encode() if isinstance(data, str) else data, name)
    assert mesh.watertight and len(mesh.faces) == len(source.faces) and len(mesh.vertices) == len(source.vertices)
    assert np.allclose(np.linalg.norm(mesh.vertices, axis=1), 50, atol=1e-4)  # STL holds float32


def test_scale_then_pose_place_the_file_in_the_scene():
    source = trimesh.creation.box(extents=[0.1, 0.2, 0.3])  # metres: scale 1, 1000 mm per unit
    q = np.array([0.9238795, 0.0, 0.3826834, 0.0])
    rotation, at = matrix_from_quaternion(q), np.array([100.0, -50.0, 20.0])
    mesh = decode_mesh(source.export(file_type="obj").encode(), "box.obj", 1000.0, rotation, at)
    expected = np.sort(source.vertices * 1000.0 @ rotation.T + at, axis=0)
    assert np.allclose(np.sort(mesh.vertices, axis=0), expected, atol=1e-3)


def test_an_open_surface_is_not_watertight_and_has_no_inside():
    box = trimesh.creation.box(extents=[200, 200, 200])
    box.update_faces(np.arange(2, 12))  # one side open
    mesh = _mesh(box)
    assert not mesh.watertight
    assert "not watertight" in kind_of(mesh).describe(mesh)
    inside = np.array([[-50.0, 0, 0]]), np.array([[50.0, 0, 0]])
    assert mesh_status(mesh, *inside, 10.0).tolist() == [0]  # a surface: nothing is inside it
    closed = _mesh(trimesh.creation.box(extents=[200, 200, 200]))
    assert closed.watertight and mesh_status(closed, *inside, 10.0).tolist() == [1]
    assert mesh_point_distance(closed, inside[0]).tolist() == [0.0]


def _binary_stl(triangles) -> bytes:
    body = b"".join(struct.pack("<12fH", 0, 0, 0, *np.ravel(t), 0) for t in triangles)
    return b"\0" * 80 + struct.pack("<I", len(triangles)) + body


ASCII = ("solid part\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n"
         "  endloop\n endfacet\nendsolid part\n")

BROKEN = {
    "truncated binary": ("p.stl", _binary_stl([[[0, 0, 0], [1, 0, 0], [0, 1, 0]]] * 3)[:-9], None,
                         "header counts 3 triangles has 225 bytes, not 234: truncated or damaged"),
    "short": ("p.stl", b"\x01\x02", None, "not an STL file: 2 bytes"),
    "no endsolid": ("p.stl", ASCII.replace("endsolid part\n", "").encode(), 8, "ends before 'endsolid'"),
    "bad vertex": ("p.stl", ASCII.replace("vertex 1 0 0", "vertex 1 0 zero").encode(), 5,
                   "a vertex needs 3 finite numbers"),
    "two corners": ("p.stl", ASCII.replace("   vertex 0 1 0\n", "").encode(), 6, "needs 3 vertices, this one has 2"),
    "obj index": ("p.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n", 5, "vertex index 9 is out of range"),
    "obj vertex": ("p.obj", b"v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n", 2, "a vertex needs 3 finite numbers"),
    # found by the fuzzer: two numbers on a vertex line were reshaped by trimesh's output (a ValueError)
    "obj short vertex": ("p.obj", b"v 1 2\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 2 3 4\n", None,
                         "a triangle refers to a vertex the file does not have"),
    "obj empty": ("p.obj", b"# nothing\n", None, "holds no triangles"),
    "not text": ("p.obj", b"v 0 0 0\n\xff\xfe\n", None, "not a UTF-8 text file"),
    "nan binary": ("p.stl", _binary_stl([[[0, 0, 0], [1, 0, 0], [np.nan, 1, 0]]]), None, "vertex 3 is not 3 finite"),
    "suffix": ("p.ply", b"ply\n", None, "must be an STL or OBJ file (.stl, .obj), got '.ply'"),
    "flat": ("p.stl", _binary_stl([[[0, 0, 0], [1, 0, 0], [2, 0, 0]]]), None, "no triangle of non-zero area"),
}


@pytest.mark.parametrize("case", BROKEN)
def test_a_broken_file_says_what_and_on_which_line(case):
    name, data, line, message = BROKEN[case]
    with pytest.raises(MeshError, match=message.replace("(", r"\(").replace(")", r"\)").replace(".", r"\.")) as info:
        decode_mesh(data, name)
    assert info.value.line == line


def test_the_scene_locates_a_broken_or_missing_mesh_and_the_command_exits_2(tmp_path):
    (tmp_path / "part.stl").write_bytes(ASCII.replace("vertex 1 0 0", "vertex 1 0").encode())
    scene = tmp_path / "cell.yaml"
    scene.write_text(
        "robtest: 1\nworkspace: {sphere: {center: [0, 0, 0], radius: 1000}}\nzones:\n"
        "  - {name: part, mesh: {file: part.stl}}\n"
        "  - {name: gone, mesh: {file: gone.obj, scale: 0.001}}\n"
        "points: [{name: a, at: [300, 0, 0]}, {name: b, at: [0, 300, 0]}]\n")
    with pytest.raises(SceneError) as info:
        load_scene(scene)
    assert info.value.problems == [
        f"{scene}:4: zones[0].mesh.file: part.stl:5: a vertex needs 3 finite numbers ('vertex x y z')",
        f"{scene}:5: zones[1].mesh.file: no such file: {tmp_path / 'gone.obj'}",
    ]
    done = robtest("graph", scene, "--json", tmp_path / "g.json")
    assert done.returncode == 2 and "part.stl:5: a vertex needs 3" in done.stderr and "Traceback" not in done.stderr
    assert not (tmp_path / "g.json").exists()


def test_without_the_mesh_extra_a_mesh_scene_says_how_to_install(tmp_path):
    trimesh.creation.box(extents=[100, 100, 100]).export(tmp_path / "box.stl")
    scene = tmp_path / "cell.yaml"
    scene.write_text("robtest: 1\nworkspace: {sphere: {center: [0, 0, 0], radius: 1000}}\n"
                     "zones: [{name: box, mesh: {file: box.stl}}]\npoints: [{name: a, at: [300, 0, 0]}]\n")
    done = robtest_with("sys.modules['coal'] = None", "graph", scene)
    assert done.returncode == 2, done.stderr
    assert "zones[0].mesh: mesh zones need coal and trimesh" in done.stderr
    assert "pip install 'robtest[mesh]'" in done.stderr and "Traceback" not in done.stderr


def test_a_scene_without_meshes_never_loads_coal_or_trimesh():
    code = ("import sys; from robtest.cli import main; main(['graph', sys.argv[1], '-q']); "
            "print(sorted(m for m in sys.modules if m.split('.')[0] in ('coal', 'trimesh')))")
    done = subprocess.run([sys.executable, "-c", code, str(EXAMPLES / "cell.yaml")], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1] == "[]"


# -- the tests against independent references -------------------------------------------------


def _part() -> trimesh.Trimesh:
    """A non-convex closed part (a ring)."""
    return trimesh.creation.torus(major_radius=150, minor_radius=40)


@pytest.mark.parametrize("count", [40, pytest.param(400, marks=pytest.mark.slow)])
def test_status_and_distance_agree_with_trimesh_closest_points_on_sampled_segments(count):
    part = _part()
    mesh = _mesh(part)
    a = part.sample(count, seed=count) + RNG.normal(0, 70, (count, 3))  # about the surface
    b = a + RNG.normal(0, 30, (count, 3))
    lo, hi = _reference_sq(part, a, b, step=0.5)
    inside = part.contains(a)  # a solid: a segment starting inside is at distance 0
    lo, hi = np.where(inside, 0.0, lo), np.where(inside, 0.0, hi)
    sq = mesh_sq_distance(mesh, a, b)
    # within the bracket, up to the file's float32 coordinates (1e-4 mm)
    assert np.all(np.sqrt(sq) >= np.sqrt(lo) - 1e-3) and np.all(np.sqrt(sq) <= np.sqrt(hi) + 1e-3)
    for clearance in (0.0, 7.5, 40.0):
        codes = mesh_status(mesh, a, b, clearance)
        sure_blocked = hi <= clearance**2
        sure_free = lo > clearance**2
        assert np.all(codes[sure_blocked] == 1) and np.all(codes[sure_free] == 0)
        assert sure_blocked.sum() >= count // 10 and sure_free.sum() >= count // 10


def test_per_segment_clearances_are_each_segments_own():
    mesh = _mesh(_part())
    a = RNG.uniform(-200, 400, (200, 3))
    b = a + RNG.normal(0, 80, (200, 3))
    clearances = RNG.uniform(0, 60, 200)
    mixed = mesh_clearance_status(mesh, a, b, clearances)
    one_by_one = np.array([mesh_status(mesh, a[k:k + 1], b[k:k + 1], clearances[k])[0] for k in range(200)])
    assert np.array_equal(mixed, one_by_one) and 0 < mixed.sum() < 200


def test_winding_numbers_agree_with_trimesh_ray_tests():
    part = _part()
    points = RNG.uniform(part.bounds[0] - 20, part.bounds[1] + 20, (2000, 3))
    w = winding_numbers(part.triangles, points)
    assert np.allclose(np.abs(w)[np.abs(w) > 0.5], 1.0, atol=1e-9)
    assert np.array_equal(np.abs(w) > 0.5, part.contains(points))


# -- mesh zones made from the primitive zones ---------------------------------------------------


def _cell(tmp_path, zones: str, points: np.ndarray, clearance: float) -> str:
    rows = "\n".join(f"  - {{name: p{k}, at: [{x:.6f}, {y:.6f}, {z:.6f}]}}" for k, (x, y, z) in enumerate(points))
    scene = tmp_path / f"cell{len(list(tmp_path.iterdir()))}.yaml"
    scene.write_text(f"robtest: 1\nworkspace: {{sphere: {{center: [0, 0, 0], radius: 3000}}}}\n"
                     f"clearance: {clearance}\nzones:\n{zones}\npoints:\n{rows}\n")
    return scene


def test_a_box_and_a_sphere_as_mesh_files_give_the_primitives_graph(tmp_path):
    q = (0.9238795, 0.0, 0.0, 0.3826834)  # 45 degrees about z
    box = Box(np.array([400.0, 0, 100]), np.array([150.0, 100, 200]), matrix_from_quaternion(q))
    ball = Sphere(np.array([-300.0, 200, 150]), 180.0)
    # the sphere in metres (scale 1) and placed by its pose; the box in mm (the default), already placed
    trimesh.creation.icosphere(subdivisions=5, radius=0.18).export(tmp_path / "ball.stl")
    transform = np.eye(4)
    transform[:3, :3], transform[:3, 3] = box.rotation, box.center
    trimesh.creation.box(extents=2 * box.half_size, transform=transform).export(tmp_path / "box.obj")
    ball_mesh = decode_mesh((tmp_path / "ball.stl").read_bytes(), "ball.stl", 1000.0, np.eye(3), ball.center)
    # the mesh is inscribed in the sphere: every point of the sphere is within `error` of it
    surface = Mesh(ball_mesh.vertices, ball_mesh.faces, watertight=False)
    error = ball.radius - float(mesh_point_distance(surface, ball.center[None])[0])
    assert 0 < error < 0.06  # 20,480 triangles: 0.051 mm at 180 mm

    points = RNG.uniform([-800, -600, -400], [900, 600, 600], (400, 3))
    clearance = 12.0
    keep = np.all(np.sqrt(np.stack([segment_sq_distance(z, points, points) for z in (box, ball)])) > clearance + 1,
                  axis=0)
    points = points[keep][:120]
    primitive = _cell(tmp_path, f"  - {{name: crate, box: {{center: {box.center.tolist()}, size: "
                      f"{(2 * box.half_size).tolist()}, orientation: {list(q)}}}}}\n"
                      f"  - {{name: ball, sphere: {{center: {ball.center.tolist()}, radius: {ball.radius}}}}}",
                      points, clearance)
    meshes = _cell(tmp_path, "  - {name: crate, mesh: {file: box.obj}}\n"
                   f"  - {{name: ball, mesh: {{file: ball.stl, scale: 1, pose: {{at: {ball.center.tolist()}}}}}}}",
                   points, clearance)
    g_prim, g_mesh = build_graph(load_scene(primitive)), build_graph(load_scene(meshes))
    n = len(points)
    i, j = np.triu_indices(n, 1)
    d_box = np.sqrt(segment_sq_distance(box, points[i], points[j]))
    d_ball = np.sqrt(segment_sq_distance(ball, points[i], points[j]))
    # the box's mesh is exact (float32 in the file: 1e-4 mm); the sphere's within `error`
    near = (np.abs(d_box - clearance) <= 1e-3) | ((d_ball <= clearance + 1e-3) & (d_ball + error >= clearance - 1e-3))
    same = g_prim.blocked_by[i, j] == g_mesh.blocked_by[i, j]
    assert np.all(same[~near]), np.flatnonzero(~same & ~near)[:5]
    assert (~near).sum() > 0.99 * len(i)
    blocked = g_prim.blocked_counts()
    assert blocked["crate"] > 100 and blocked["ball"] > 100 and g_prim.n_arcs > 1000


def test_the_graph_summary_says_watertight_or_not(tmp_path):
    closed = trimesh.creation.box(extents=[200, 200, 200])
    closed.export(tmp_path / "closed.stl")
    tray = closed.copy()
    tray.update_faces(np.arange(2, 12))
    tray.export(tmp_path / "tray.stl")
    scene = _cell(tmp_path, "  - {name: crate, mesh: {file: closed.stl, pose: {at: [500, 0, 0]}}}\n"
                            "  - {name: tray, mesh: {file: tray.stl, pose: {at: [-500, 0, 0]}}}",
                  np.array([[0.0, 0, 0], [0, 500, 0], [-500, 0, 0]]), 0)
    done = robtest("graph", scene, "--json", tmp_path / "g.json")
    assert done.returncode == 0, done.stderr
    assert "mesh (coal), closed.stl: 12 triangles, watertight" in done.stdout
    assert "mesh (coal), tray.stl: 10 triangles, not watertight (its surface only)" in done.stdout
    graph = json.loads((tmp_path / "g.json").read_text())
    assert [["p0", "p2", "tray"]] == [b for b in graph["blocked"] if b[:2] == ["p0", "p2"]]


def test_a_point_inside_a_watertight_mesh_is_refused(tmp_path):
    trimesh.creation.box(extents=[200, 200, 200]).export(tmp_path / "crate.stl")
    scene = _cell(tmp_path, "  - {name: crate, mesh: {file: crate.stl}}", np.array([[0.0, 0, 50], [0, 500, 0]]), 5)
    with pytest.raises(SceneError, match=r"points\[0\]: point 'p0' is inside zone 'crate'"):
        load_scene(scene)


def test_the_drawing_is_the_mesh_itself():
    crate = _mesh(trimesh.creation.box(extents=[100, 200, 300]))
    outline = mesh_outline(crate)
    assert len(outline.lines) == 12  # the box's edges, not its faces' diagonals
    surface = mesh_surface(crate)
    assert np.isclose(abs(surface.volume), 100 * 200 * 300)
