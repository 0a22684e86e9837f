"""FK and all-branch IK of every catalog arm, against an independent solver and hand cases."""

from __future__ import annotations

import numpy as np
import pytest
from py_ikgeo_kinematics import KinematicModel as GeoModel
from py_ikgeo_kinematics import Robot as GeoRobot
from scipy.spatial.transform import RigidTransform

from robtest.arm.catalog import arm_by_name, arm_names
from robtest.arm.kinematics import (
    BRANCH_LABELS,
    ArmKinematics,
    branch_bits,
    pose_matrices,
    poses_from_matrices,
    wrap_deg,
)
from robtest.arm.model import Frame

OPW_ARMS = [n for n in arm_names() if arm_by_name(n).kind == "opw"]
BASE = Frame(np.array([250.0, -100.0, 30.0]), (0.9238795, 0.0, 0.0, 0.3826834))  # 45 deg about z
TOOL = Frame(np.array([10.0, 20.0, 150.0]), (0.9659258, 0.2588190, 0.0, 0.0))  # 30 deg about x


def random_joints(arm, n, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(arm.lower_deg, arm.upper_deg, size=(n, 6))


def position_error(a, b):
    return np.max(np.abs(a[..., :3, 3] - b[..., :3, 3]))


def rotation_error(a, b):
    return np.max(np.abs(a[..., :3, :3] - b[..., :3, :3]))


@pytest.mark.parametrize("name", arm_names())
def test_fk_of_ik_is_the_pose_to_a_micrometre_thousandth(name):
    arm = arm_by_name(name)
    kin = ArmKinematics(arm, BASE, TOOL)
    q = random_joints(arm, 2000, seed=1)
    target = kin.tcp(q)
    solutions = kin.solve(target)
    exists = ~np.isnan(solutions[..., 0])
    assert exists.sum(axis=1).min() >= 1
    back = kin.tcp(solutions[exists])
    expected = np.repeat(target[:, None], 8, axis=1)[exists]
    assert position_error(back, expected) < 1e-6
    assert rotation_error(back, expected) < 1e-9


@pytest.mark.parametrize("name", arm_names())
def test_every_solution_within_the_limits_is_found_in_its_slot(name):
    arm = arm_by_name(name)
    kin = ArmKinematics(arm)
    q = random_joints(arm, 3000, seed=2)
    solutions = kin.solve(kin.tcp(q))
    distance = np.max(np.abs(wrap_deg(solutions - q[:, None, :])), axis=2)
    slot = kin.slots(q)
    # the sampled joints are the solution in the slot their own pose's geometry names
    assert np.all(distance[np.arange(len(q)), slot] < 1e-6)


@pytest.mark.parametrize("name", OPW_ARMS)
def test_the_limits_that_spare_the_conditioning_change_no_joint(name):
    # robtest gives the solver limits no branch is inside (it then skips an SVD per branch)
    kin = ArmKinematics(arm_by_name(name), BASE, TOOL)
    flange = kin.flange_from_tcp(kin.tcp(random_joints(kin.arm, 500, seed=4)))
    plain = kin._robot.reach(RigidTransform.from_matrix(flange)).joints
    assert np.array_equal(kin.solve_flange(flange), plain, equal_nan=True)


@pytest.mark.parametrize("name", OPW_ARMS)
def test_ik_agrees_with_ik_geo(name):
    """py-ikgeo-kinematics solves the same OPW arm by IK-Geo subproblems (another algorithm)."""
    arm = arm_by_name(name)
    p = arm.opw
    geo = GeoRobot(GeoModel.from_opw(
        a1=p.a1, a2=p.a2, b=p.b, c1=p.c1, c2=p.c2, c3=p.c3, c4=p.c4,
        offsets=tuple(arm.offsets_deg), flip_axes=tuple(bool(s < 0) for s in arm.sign_corrections),
    ), degrees=True)
    kin = ArmKinematics(arm)
    q = random_joints(arm, 500, seed=3)
    flange = kin.flange(q)
    # independent FK
    geo_flange = geo.batch_forward(q).as_matrix()
    assert position_error(flange, geo_flange) < 1e-6
    ours = kin.solve_flange(flange)
    theirs = np.asarray(geo.reach(RigidTransform.from_matrix(flange)).joints)
    for k in range(len(q)):
        mine = ours[k][~np.isnan(ours[k, :, 0])]
        other = theirs[k][~np.isnan(theirs[k, :, 0])]
        assert len(other) > 0
        # every IK-Geo root is one of ours, and we have no root IK-Geo lacks
        d = np.max(np.abs(wrap_deg(other[:, None, :] - mine[None, :, :])), axis=2)
        assert np.all(d.min(axis=1) < 1e-5), (k, other, mine)
        assert np.all(d.min(axis=0) < 1e-5), (k, other, mine)


def dh_forward(q_deg):
    """UR5e flange by the DH table written out here (independent of the module)."""
    a = [0.0, -425.0, -392.2, 0.0, 0.0, 0.0]
    d = [162.5, 0.0, 0.0, 133.3, 99.7, 99.6]
    alpha = np.radians([90, 0, 0, 90, -90, 0])
    out = []
    for q in np.radians(q_deg):
        t = np.eye(4)
        for i in range(6):
            ct, st, ca, sa = np.cos(q[i]), np.sin(q[i]), np.cos(alpha[i]), np.sin(alpha[i])
            t = t @ np.array([[ct, -st * ca, st * sa, a[i] * ct], [st, ct * ca, -ct * sa, a[i] * st],
                              [0, sa, ca, d[i]], [0, 0, 0, 1]])
        out.append(t)
    return np.array(out)


def test_ur5e_flange_is_the_dh_frame_6():
    arm = arm_by_name("ur5e")
    q = random_joints(arm, 200, seed=4)
    kin = ArmKinematics(arm)
    assert position_error(kin.flange(q), dh_forward(q)) < 1e-6
    assert rotation_error(kin.flange(q), dh_forward(q)) < 1e-9


def test_irb2400_home_and_its_confdata():
    kin = ArmKinematics(arm_by_name("abb_irb2400"))
    home = kin.tcp(np.zeros((1, 6)))
    at, q = poses_from_matrices(home)
    assert np.allclose(at[0], [940, 0, 1455])
    assert np.allclose(q[0], [np.sqrt(0.5), 0, np.sqrt(0.5), 0])
    assert kin.confdata(np.zeros((1, 6))).tolist() == [[0, 0, 0, 0]]
    # quadrants by hand; axis 5 negative gives an odd cfx
    assert kin.confdata([[100, 0, 0, -10, -30, 370]]).tolist() == [[1, -1, 4, 1]]
    # the same pose reached with the shoulder behind axis 1 (axis 1 turned 180, arm over the top)
    solutions = kin.solve(home)[0]
    behind = solutions[2]  # slot 2: shoulder bit set
    assert abs(abs(behind[0]) - 180) < 1e-6
    assert kin.confdata(behind[None])[0, 3] in (4, 5, 6, 7)


@pytest.mark.parametrize("name", [n for n in OPW_ARMS if n.startswith("abb")])
def test_abb_cfx_is_the_slot_with_its_bits_reordered(name):
    arm = arm_by_name(name)
    kin = ArmKinematics(arm)
    q = random_joints(arm, 2000, seed=5)
    wrist, shoulder, elbow = branch_bits(kin.slots(q))
    assert np.array_equal(kin.confdata(q)[:, 3], 4 * shoulder + 2 * elbow + wrist)
    assert np.array_equal(kin.confdata(q)[:, :3], np.floor(q[:, [0, 3, 5]] / 90).astype(int))


def test_branch_labels_name_the_three_signs():
    assert BRANCH_LABELS[0] == "front up noflip"
    assert BRANCH_LABELS[7] == "back down flip"
    assert len(set(BRANCH_LABELS)) == 8


def test_base_and_tool_frames_compose():
    arm = arm_by_name("kuka_kr16_2")
    plain, placed = ArmKinematics(arm), ArmKinematics(arm, BASE, TOOL)
    q = random_joints(arm, 10, seed=6)
    assert np.allclose(placed.tcp(q), BASE.matrix @ plain.flange(q) @ TOOL.matrix)
    # the TCP 150 mm out along the flange's z (rotated tool), the base turned 45 deg
    tip = placed.tcp(np.zeros((1, 6)))[0]
    flange = BASE.matrix @ plain.flange(np.zeros((1, 6)))[0]
    assert np.linalg.norm(tip[:3, 3] - flange[:3, 3]) == pytest.approx(np.linalg.norm(TOOL.at))


def test_pose_round_trip():
    rng = np.random.default_rng(7)
    q = rng.normal(size=(50, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    q[q[:, 0] < 0] *= -1
    at = rng.uniform(-1000, 1000, size=(50, 3))
    back_at, back_q = poses_from_matrices(pose_matrices(at, q))
    assert np.allclose(back_at, at) and np.allclose(back_q, q)


def test_unreachable_target_has_no_solution():
    kin = ArmKinematics(arm_by_name("abb_irb120_3_58"))
    far = pose_matrices([[3000, 0, 500]], [[0, 1, 0, 0]])
    assert np.all(np.isnan(kin.solve(far)))
