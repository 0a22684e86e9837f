"""Certified MoveL feasibility: hand-made moves for each reason, and the proof against dense sampling."""

from __future__ import annotations

import numpy as np
import pytest
from dense_moves import follow, ikgeo_robot
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from robtest.arm.catalog import arm_by_name, arm_from_parameters, arm_names
from robtest.arm.kinematics import ArmKinematics, pose_matrices
from robtest.arm.model import Frame, Margins
from robtest.arm.moves import (
    CONFIGURATION,
    ELBOW,
    LIMIT,
    OK,
    SHOULDER,
    SPEED,
    UNREACHABLE,
    WRIST,
    canonical_start,
    decide_moves,
)
from robtest.errors import ArmError

DOWN = [0.0, 1.0, 0.0, 0.0]
IRB2400 = ArmKinematics(arm_by_name("abb_irb2400"))


def move(kin, a, b, qa=DOWN, qb=DOWN, **kw):
    return decide_moves(kin, pose_matrices([a], [qa]), pose_matrices([b], [qb]), **kw)


def test_a_plain_move_is_accepted_and_its_joints_follow():
    r = move(IRB2400, [900, -300, 600], [900, 300, 600], speed_mm_s=200)
    assert r.status[0, 0] == OK and r.proved[0, 0]
    # tool pointing down: axis 6 follows axis 1, the others return to their values
    assert r.change[0, 0, 0] == pytest.approx(2 * np.degrees(np.arctan2(300, 900)), abs=1e-6)
    assert r.change[0, 0, 5] == pytest.approx(r.change[0, 0, 0], abs=1e-6)
    assert np.allclose(r.change[0, 0, 1:5], 0, atol=1e-6)
    exc = r.excursion[0, 0]
    assert np.all(exc[:, 0] <= np.minimum(0, r.change[0, 0]) + 1e-9)
    assert np.all(exc[:, 1] >= np.maximum(0, r.change[0, 0]) - 1e-9)
    assert r.duration_s[0] == pytest.approx(3.0)
    assert 0 < r.rate_ratio[0, 0] <= 1


def test_through_the_axis_1_line_is_a_shoulder_singularity():
    r = move(IRB2400, [400, 0, 900], [-400, 30, 900], speed_mm_s=200)
    assert r.status[0, 0] == SHOULDER and r.proved[0, 0]
    assert r.reason(0, 0) == "shoulder singularity"


def test_axis_5_crossing_zero_is_a_wrist_singularity():
    q = np.array([[0, 10, 10, 0, 20, 0], [0, 10, 10, 0, -20, 0]], dtype=float)
    poses = IRB2400.tcp(q)
    r = decide_moves(IRB2400, poses[:1], poses[1:], speed_mm_s=100)
    slot = IRB2400.slots(q[:1])[0]
    assert r.status[0, slot] == WRIST and r.reason(0, slot) == "wrist singularity"


def test_the_stretched_arm_is_an_elbow_singularity():
    # the wrist centre 1471 mm from axis 2: the elbow 3.8 deg from stretched
    r = move(IRB2400, [1200, 0, 800], [1546, 0, 800], speed_mm_s=200)
    assert r.status[0, 0] == ELBOW and r.proved[0, 0]


def test_out_of_reach_and_a_target_with_no_solution():
    r = move(IRB2400, [1200, 0, 800], [2000, 0, 800], speed_mm_s=200)
    assert not r.ok.any() and np.all(r.proved[0])
    inside = ~np.isnan(r.start[0, :, 0]) & (r.status[0] != LIMIT)  # branches usable at the start
    assert inside.any() and np.all(r.status[0, inside] == UNREACHABLE)
    assert r.reason(0, 0) == "unreachable"
    nowhere = move(IRB2400, [2500, 0, 800], [1200, 0, 800])
    assert np.all(nowhere.status[0] == UNREACHABLE)


def test_axis_1_beyond_180_by_winding_is_a_limit():
    at = lambda deg: [900 * np.cos(np.radians(deg)), 900 * np.sin(np.radians(deg)), 900]
    r = move(IRB2400, at(170), at(-170), speed_mm_s=200)
    assert r.start[0, 0, 0] == pytest.approx(170, abs=1e-6)
    assert r.status[0, 0] == LIMIT and r.joint[0, 0] == 1 and r.proved[0, 0]
    assert r.reason(0, 0) == "joint 1 limit"
    # the other way round axis 1 does not cross 180 and stays within its limits
    back = move(IRB2400, at(-170), at(-100), speed_mm_s=200)
    assert back.status[0, 0] == OK


def test_a_branch_that_must_change_is_a_configuration_change():
    # no margins and no limits in the way: the wrist centre passes exactly through the axis-1
    # line and the arm must go on leaning back (another branch) or turn axis 1 half a turn at once
    p = arm_by_name("abb_irb2400").opw
    free = arm_from_parameters(opw=vars(p), offsets_deg=[0, 0, -90, 0, 0, 0], lower_deg=[-400] * 6,
                               upper_deg=[400] * 6, max_speed_dps=[1e6] * 6)
    r = move(ArmKinematics(free), [400, 0, 1200], [-400, 0, 1200], speed_mm_s=200,
             margins=Margins(joint_deg=0, wrist_deg=0, shoulder_mm=0, elbow_deg=0))
    assert r.status[0, 0] == CONFIGURATION and not r.proved[0, 0]
    assert r.reason(0, 0) == "configuration change"


def test_near_the_axis_1_line_joint_1_is_too_fast():
    # the wrist centre passes 70 mm from axis 1, crossing it sideways at 1 m/s
    r = move(IRB2400, [400, 70, 1200], [-400, 70, 1200], speed_mm_s=1000)
    assert r.status[0, 0] == SPEED and r.joint[0, 0] == 1 and r.proved[0, 0]
    assert r.reason(0, 0) == "joint 1 speed"
    slow = move(IRB2400, [400, 70, 1200], [-400, 70, 1200], speed_mm_s=5)
    assert slow.status[0, 0] == OK


def test_a_half_turn_of_the_tool_has_no_defined_path():
    # tool down to tool down turned half a turn about z: the shortest turn has no axis
    a, b = [0, 0.7071068, 0.7071068, 0], [0, 0.7071068, -0.7071068, 0]
    r = move(IRB2400, [900, -100, 600], [900, 100, 600], a, b, speed_mm_s=200)
    assert np.all(r.status[0] == CONFIGURATION) and r.proved[0].all() and not r.followed[0].any()
    near = [0, 0.7071068, -0.7071068, 0.0]  # the same less 0.1 degree: defined, decided as usual
    near = Rotation.from_rotvec([0, 0, np.radians(0.1)]) * Rotation.from_quat(near, scalar_first=True)
    r = move(IRB2400, [900, -100, 600], [900, 100, 600], a, near.as_quat(scalar_first=True), speed_mm_s=200)
    assert not np.all(r.status[0] == CONFIGURATION)


def test_canonical_start_picks_the_winding_inside_the_limits():
    arm = arm_by_name("fanuc_lrmate200id")
    q = canonical_start([[0, 0, -170, 0, 0, 0]], arm.lower_deg, arm.upper_deg, 1.0)
    assert q[0, 2] == pytest.approx(190)
    assert np.isnan(canonical_start([[0, 170, 0, 0, 0, 0]], arm.lower_deg, arm.upper_deg, 1.0)[0, 1])


def test_only_opw_arms_without_a_shoulder_offset():
    with pytest.raises(ArmError, match="OPW arm"):
        decide_moves(ArmKinematics(arm_by_name("ur5e")), np.eye(4)[None], np.eye(4)[None])


# --- the proof against dense sampling with an independent IK ---------------------------------------

OPW = [n for n in arm_names() if arm_by_name(n).kind == "opw"]
TOLERANCE = {"limit": 0.05, "shoulder": 0.5, "elbow": 0.05, "wrist": 0.05, "rate": 0.03}


def random_moves(arm_name, seed, count):
    arm = arm_by_name(arm_name)
    kin = ArmKinematics(arm, tool=Frame(np.array([0.0, 0.0, 120.0])))
    rng = np.random.default_rng(seed)
    q = rng.uniform(0.8 * arm.lower_deg, 0.8 * arm.upper_deg, size=(count, 6))
    start = kin.tcp(q)
    reach = arm.reach_mm
    shift = rng.normal(size=(count, 3)) * reach * rng.uniform(0.05, 0.5, size=(count, 1))
    turn = Rotation.from_rotvec(rng.normal(size=(count, 3)) * rng.uniform(0, 0.6, size=(count, 1)))
    end = start.copy()
    end[:, :3, 3] += shift
    end[:, :3, :3] = turn.as_matrix() @ start[:, :3, :3]
    return kin, start, end


def check_against_dense(kin, start, end, result, margins, v_tcp, v_ori):
    robot = ikgeo_robot(kin.arm)
    checked = 0
    for k in range(len(start)):
        for slot in range(8):
            status = result.status[k, slot]
            if status in (UNREACHABLE,) or np.isnan(result.start[k, slot, 0]):
                continue
            d = follow(kin, start[k], end[k], result.start[k, slot], margins, v_tcp, v_ori, n=2500, robot=robot)
            worst = {"limit": d.limit, "shoulder": d.shoulder, "elbow": d.elbow, "wrist": d.wrist,
                     "rate": 1.0 - d.rate}
            if status == OK:
                checked += 1
                assert not d.lost and min(worst.values()) >= -1e-6, (k, slot, worst)
                assert np.allclose(d.joints[-1] - d.joints[0], result.change[k, slot], atol=1e-5)
                rel = d.joints - d.joints[0]
                exc = result.excursion[k, slot]
                assert np.all(rel >= exc[:, 0] - 1e-6) and np.all(rel <= exc[:, 1] + 1e-6)
            elif status != CONFIGURATION:
                # blocked: the dense path violates a condition, or comes within the resolution of it
                name = {SHOULDER: "shoulder", ELBOW: "elbow", WRIST: "wrist", LIMIT: "limit", SPEED: "rate"}[status]
                assert d.lost or d.jump > 30 or worst[name] <= TOLERANCE[name], (k, slot, status, worst)
    return checked


@pytest.mark.parametrize("name", [pytest.param(n, marks=() if n == "abb_irb2400" else pytest.mark.slow)
                                  for n in OPW])
def test_accepted_moves_have_no_dense_sample_outside_and_blocked_ones_do(name):
    margins = Margins()
    kin, start, end = random_moves(name, seed=11, count=8)
    result = decide_moves(kin, start, end, margins, speed_mm_s=250, speed_deg_s=60)
    assert check_against_dense(kin, start, end, result, margins, 250, 60) >= 1


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(name=st.sampled_from(OPW), seed=st.integers(0, 10_000),
       v_tcp=st.sampled_from([50.0, 250.0, 1000.0]),
       margins=st.builds(Margins, joint_deg=st.sampled_from([0.5, 1.0]), wrist_deg=st.sampled_from([2.0, 5.0]),
                         shoulder_mm=st.sampled_from([20.0, 50.0]), elbow_deg=st.sampled_from([2.0, 5.0])))
@pytest.mark.slow
def test_property_random_moves_on_random_arms(name, seed, v_tcp, margins):
    kin, start, end = random_moves(name, seed, count=4)
    result = decide_moves(kin, start, end, margins, speed_mm_s=v_tcp, speed_deg_s=90)
    check_against_dense(kin, start, end, result, margins, v_tcp, 90)


def test_reversed_moves_agree():
    kin, start, end = random_moves("kuka_kr16_2", seed=5, count=30)
    fwd = decide_moves(kin, start, end, speed_mm_s=300)
    back = decide_moves(kin, end, start, speed_mm_s=300)
    # a branch that exists at both ends with the same slot is feasible both ways or neither
    # (the limits differ only through the start winding, so compare the singularity reasons)
    for k in range(30):
        for s in range(8):
            if fwd.status[k, s] in (SHOULDER, ELBOW, WRIST) and fwd.proved[k, s]:
                assert back.status[k, s] != OK
            if fwd.status[k, s] == OK and back.status[k, s] == OK:
                assert np.allclose(back.change[k, s], -fwd.change[k, s], atol=1e-6)
