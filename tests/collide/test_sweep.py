"""The link sweep's guarantee, against dense sampling of an independent IK and FK.

Reference: each followed move is sampled densely with IK-Geo (another
solver than py-opw-kinematics, the branch tracked by continuity:
``dense_moves.follow``) and the link segments placed by an FK written in the
tests from the OPW parameters (``link_oracle``). An accepted move must never
have a sampled pose in collision; a witness must be a pose in collision; a
move blocked undecided must come within the resolution (plus the sampling's
own step) of touching; a move farther than that from touching must be
accepted.
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from dense_moves import follow, ikgeo_robot
from link_oracle import link_points
from robtest.arm.catalog import arm_by_name
from robtest.arm.kinematics import ArmKinematics, pose_matrices
from robtest.arm.model import ArmSetup, Frame, Margins
from robtest.arm.moves import decide_moves
from robtest.arm.rates import BranchPaths
from robtest.bench.kinematics import random_cell
from robtest.collide.links import LinkSpec, link_model
from robtest.collide.meshes import decode_mesh
from robtest.collide.sweep import sweep_moves
from robtest.geometry.segments import segment_sq_distance, segment_segment_sq_distance
from robtest.geometry.status import BLOCKED, FREE, UNDECIDED
from robtest.shapes import Box, Capsule, Sphere

DOWN = [0, 1, 0, 0]
CLEARANCE = 5.0


def _irb2400(tool_mm=150.0, spec=None):
    setup = ArmSetup(arm_by_name("abb_irb2400"), tool=Frame(at=np.array([0.0, 0, tool_mm])))
    return setup, ArmKinematics.of(setup), link_model(setup, spec)


def _straight():
    """The TCP 600 mm across in front of the arm at 600 mm up, tool down."""
    return pose_matrices([[900, -300, 600]], [DOWN]), pose_matrices([[900, 300, 600]], [DOWN])


def _sweep(model, kin, a, b, zones, clearance=CLEARANCE):
    result = decide_moves(kin, a, b, speed_mm_s=200)
    move, slot = np.nonzero(result.followed)
    paths = BranchPaths(kin, a, b)
    return sweep_moves(model, paths, move, slot, zones, clearance), result, move, slot


def _gaps(model, kin, joints, zones, clearance=CLEARANCE):
    """``(n,)`` the least gap (mm) of any capsule to a zone's clearance or to a paired capsule,
    at joints ``(n, 6)``, by the independent FK."""
    pts = link_points(kin.arm, joints, kin.tool[:3, 3], kin.base)
    a, b = pts[:, model.segments], pts[:, model.segments + 1]
    gaps = [np.full(len(joints), np.inf)]
    for _, zone in zones:
        for k in range(len(model)):
            gaps.append(np.sqrt(segment_sq_distance(zone, a[:, k], b[:, k])) - model.radius[k] - clearance)
    for i, j in model.self_pairs:
        gaps.append(np.sqrt(segment_segment_sq_distance(a[:, i], b[:, i], a[:, j], b[:, j]))
                    - model.radius[i] - model.radius[j])
    return np.min(np.stack(gaps), axis=0), pts


# -- hand-made cells --------------------------------------------------------------------------


@pytest.mark.parametrize("height, expected", [
    (1236.0, "forearm hits lamp"),
    (1248.0, "forearm hits lamp (undecided at 1 mm)"),
    (1254.0, "ok"),
])
def test_only_the_forearm_hits_the_lamp_the_tcp_path_is_free(height, expected):
    setup, kin, model = _irb2400()
    a, b = _straight()
    lamp = Sphere(np.array([700.0, 0, height]), 40.0)
    assert np.sqrt(segment_sq_distance(lamp, a[:, :3, 3], b[:, :3, 3]))[0] > 500  # the TCP is far from it
    out, result, move, slot = _sweep(model, kin, a, b, [("lamp", lamp)])
    assert len(move) == 2  # the two branches the arm follows
    assert [out.reason(r, model, ["lamp"]) for r in range(len(move))] == [expected] * 2
    for r in range(len(move)):
        dense = follow(kin, a[0], b[0], result.start[0, slot[r]], Margins(), 200, 500, n=3000)
        gap, _ = _gaps(model, kin, dense.joints, [("lamp", lamp)])
        if expected == "ok":
            assert gap.min() > 0
        elif out.status[r] == BLOCKED:
            witness = paths_joints(kin, a, b, slot[r], out.t[r])
            assert _gaps(model, kin, witness, [("lamp", lamp)])[0][0] <= 1e-9
            assert 0 < out.t[r] < 1  # the ends are clear: it is the way between them
        else:
            assert out.status[r] == UNDECIDED and gap.min() <= model.resolution_mm + 0.5


def paths_joints(kin, a, b, slot, t):
    """The joints of a branch at parameter t (py-opw-kinematics)."""
    paths = BranchPaths(kin, a, b)
    return paths.points(np.array([0]), np.array([slot]), np.array([t])).joints


def test_a_finer_resolution_decides_what_a_coarser_one_leaves_undecided():
    setup, kin, model = _irb2400(spec=LinkSpec(resolution_mm=0.25))
    a, b = _straight()
    out, *_ = _sweep(model, kin, a, b, [("lamp", Sphere(np.array([700.0, 0, 1248]), 40.0))])
    assert out.status.tolist() == [FREE, FREE]  # its least gap is 0.5 mm


def test_a_beam_across_the_cell_over_the_tcp_path_blocks_the_forearm_from_the_start():
    setup, kin, model = _irb2400()
    a, b = _straight()
    beam = Box(np.array([650.0, 0, 1200]), np.array([20.0, 2000, 20]), np.eye(3))
    out, *_ = _sweep(model, kin, a, b, [("beam", beam)])
    assert {out.reason(r, model, ["beam"]) for r in range(len(out.status))} == {"forearm hits beam"}
    assert np.all(out.t == 0.0)  # the forearm is under it from the start


def test_a_zone_around_the_base_blocks_every_move_unless_the_base_is_left_out():
    setup, kin, model = _irb2400()
    a, b = _straight()
    pedestal = Capsule(np.array([0.0, 0, -100]), np.array([0.0, 0, 300]), 150.0)
    out, *_ = _sweep(model, kin, a, b, [("pedestal", pedestal)])
    assert {out.reason(r, model, ["pedestal"]) for r in range(len(out.status))} == {"base hits pedestal"}
    _, _, without = _irb2400(spec=LinkSpec(disabled=("base",)))
    assert _sweep(without, kin, a, b, [("pedestal", pedestal)])[0].status.tolist() == [FREE, FREE]


def test_the_tool_folding_into_the_base_is_found_on_the_way():
    setup, kin, model = _irb2400(tool_mm=300.0)
    a = pose_matrices([[-121.53426791, 240.8584415, 144.58902429]], [[0.65923175, -0.02252629, -0.35723315, 0.66127948]])
    b = pose_matrices([[857.89513499, 40.72982827, 947.26008149]], [[0.32587522, 0.83967973, -0.30536863, 0.30901989]])
    out, result, move, slot = _sweep(model, kin, a, b, [])
    r = int(np.flatnonzero(slot == 0)[0])
    assert out.reason(r, model, []) == "tool hits base" and 0 < out.t[r] < 1
    witness = paths_joints(kin, a, b, 0, out.t[r])
    assert _gaps(model, kin, witness, [])[0][0] <= 1e-9
    no_self = link_model(setup, LinkSpec(self_collision=False))
    assert _sweep(no_self, kin, a, b, [])[0].status[r] == FREE


def test_a_mesh_zone_decides_as_the_primitive_it_was_made_from():
    setup, kin, model = _irb2400()
    a, b = _straight()
    for height in (1236.0, 1246.0, 1251.0, 1254.0):
        lamp = Sphere(np.array([700.0, 0, height]), 40.0)
        ball = trimesh.creation.icosphere(subdivisions=5, radius=40.0)
        mesh = decode_mesh(ball.export(file_type="stl"), "lamp.stl", 1.0, np.eye(3), lamp.center)
        prim = _sweep(model, kin, a, b, [("lamp", lamp)])[0]
        meshed = _sweep(model, kin, a, b, [("lamp", mesh)])[0]
        # the mesh is inside the sphere by at most 0.012 mm: the same verdicts away from 5 mm
        assert meshed.status.tolist() == prim.status.tolist(), height


# -- the guarantee, as a property ---------------------------------------------------------------


def _random_zones(rng, model, kin, paths, move, slot):
    """A few zones placed near the links somewhere along the moves (gaps from -10 to 60 mm), none
    touching the fixed base (which would block every move)."""
    zones = []
    base = link_points(kin.arm, np.zeros((1, 6)), base=kin.base)[0, :2]
    while len(zones) < 3:
        z = len(zones)
        r = rng.integers(len(move))
        t = rng.uniform()
        q = paths.points(move[r:r + 1], slot[r:r + 1], np.array([t])).joints
        pts = link_points(kin.arm, q, kin.tool[:3, 3], kin.base)[0]
        k = int(rng.integers(1, len(model)))
        seg = model.segments[k]
        p = pts[seg] + rng.uniform() * (pts[seg + 1] - pts[seg])
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        gap = rng.uniform(-10, 60)
        size = rng.uniform(15, 120)
        centre = p + d * (model.radius[k] + CLEARANCE + size + gap)
        kind = z % 3
        if kind == 0:
            zones.append((f"s{z}", Sphere(centre, size)))
        elif kind == 1:
            half = rng.uniform(10, size, 3)
            zones.append((f"b{z}", Box(centre + d * (half.max() - size), half, np.eye(3))))
        else:
            axis = np.cross(d, rng.normal(size=3))
            axis *= rng.uniform(50, 300) / np.linalg.norm(axis)
            zones.append((f"c{z}", Capsule(centre - axis, centre + axis, size)))
        reach = np.sqrt(segment_sq_distance(zones[-1][1], base[:1], base[1:]))[0]
        if reach <= model.radius[0] + CLEARANCE + 1:
            zones.pop()
    return zones


def _check_property(seed: int, moves: int, samples: int = 2500):
    rng = np.random.default_rng(seed)
    arm_name = ("abb_irb2400", "kuka_kr6_r900_2", "abb_irb1600_6_12", "fanuc_lrmate200id")[seed % 4]
    arm = arm_by_name(arm_name)
    scale = arm.opw.c2 / 705.0  # the bench's cell is laid out for the IRB 2400
    setup = ArmSetup(arm, tool=Frame(at=np.array([0.0, 0, rng.uniform(50, 250) * scale])))
    kin = ArmKinematics.of(setup)
    model = link_model(setup, LinkSpec(radii={"tool": 15.0}))
    cell = random_cell(2 * moves, seed)
    cell[:, :3, 3] *= scale
    a, b = cell[:moves], cell[moves:]
    result = decide_moves(kin, a, b, speed_mm_s=500)
    move, slot = np.nonzero(result.followed)
    if not len(move):
        return {}
    paths = BranchPaths(kin, a, b)
    zones = _random_zones(rng, model, kin, paths, move, slot)
    out = sweep_moves(model, paths, move, slot, zones, CLEARANCE)
    robot = ikgeo_robot(arm)
    seen = {}
    for r in range(len(move)):
        m, s = move[r], slot[r]
        dense = follow(kin, a[m], b[m], result.start[m, s], Margins(), 500, 500, n=samples, robot=robot)
        assert not dense.lost
        gap, pts = _gaps(model, kin, dense.joints, zones)
        # how far a link point moves between two samples: the sampling's own blind spot
        step = float(np.max(np.linalg.norm(np.diff(pts, axis=0), axis=2))) / 2
        status = int(out.status[r])
        seen[status] = seen.get(status, 0) + 1
        if status == FREE:
            assert gap.min() > 0, (seed, r, gap.min())
        elif status == BLOCKED:
            witness = paths.points(move[r:r + 1], slot[r:r + 1], out.t[r:r + 1]).joints
            assert _gaps(model, kin, witness, zones)[0][0] <= 1e-9
        else:
            assert gap.min() <= model.resolution_mm + step, (seed, r, gap.min(), step)
        if gap.min() > model.resolution_mm + step:
            assert status == FREE, (seed, r, gap.min())
    return seen


def test_accepted_moves_have_no_sampled_pose_in_collision():
    seen = {}
    for seed in (2, 8):
        for status, count in _check_property(seed, 6, samples=1500).items():
            seen[status] = seen.get(status, 0) + count
    assert seen.get(FREE, 0) >= 6 and seen.get(BLOCKED, 0) >= 6


@pytest.mark.slow
@settings(max_examples=25, deadline=None)
@given(seed=st.integers(3, 2**20))
def test_the_guarantee_on_random_arms_moves_and_zones(seed):
    _check_property(seed, 10)
