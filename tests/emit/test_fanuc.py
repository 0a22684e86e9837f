"""FANUC TP emitter: golden .ls, structure, the J2/J3 coupling, configuration strings, round trip.

No TP grammar is published on PyPI; the structure checker and reader in
tests/program_readers.py are written apart from the emitter. The
configuration flags are checked against their definitions computed here
(the sign of J5, the wrist centre against axis 1, turn numbers) and against
the arm's own IK: of all solutions of a written pose, the CONFIG string
picks exactly the planned joints.
"""

from __future__ import annotations

import numpy as np
import pytest

from robtest.arm.catalog import arm_by_name
from robtest.arm.kinematics import ArmKinematics, wrap_deg
from robtest.arm.model import ArmSetup, Frame
from robtest.emit.fanuc import check_program, controller_joints, emit_fanuc, fanuc_configuration
from robtest.errors import EmitError
from robtest.scene.model import FrameSpec, MoveSetting, ProgramSpec

from emit_plans import GOLDEN, REGENERATE, arm_plan, fig3_plan
from program_readers import fanuc_structure, matrix_from_quaternion, read_fanuc, rotation_angle

ARM = "fanuc_lrmate200id"


def fanuc_plan():
    program = ProgramSpec(module="fanuc_cell", speed="v500", tool="gripper", wobj="table",
                          wobj_frame=FrameSpec((400.0, 0.0, 0.0)), moves=(MoveSetting("p30", speed=250.0),))
    return arm_plan(ARM, program, tool=Frame(np.array([0.0, 0.0, 100.0]), (1.0, 0.0, 0.0, 0.0)))


def test_fanuc_matches_golden():
    text = emit_fanuc(fanuc_plan())
    golden = GOLDEN / "arm_lrmate200id.ls"
    if REGENERATE:
        golden.write_text(text, encoding="utf-8")
    assert text == golden.read_text(encoding="utf-8")


def test_structure():
    assert fanuc_structure(emit_fanuc(fanuc_plan())) == []


def test_the_start_is_written_in_controller_joints():
    plan = fanuc_plan()
    program = read_fanuc(emit_fanuc(plan))
    q = np.array(plan.waypoints[0].joints)
    expected = q.copy()
    expected[2] = q[2] - q[1]  # the catalog's note: ros j3 = controller J3 + J2
    np.testing.assert_allclose(program.positions[1]["joints"], expected, atol=1e-6)
    assert program.instructions[3] == (4, "J P[1] 20% FINE")


def test_round_trip_positions_in_the_world_frame():
    plan = fanuc_plan()
    program = read_fanuc(emit_fanuc(plan))
    world = np.eye(4)
    world[2, 3] = 330.0  # FANUC's world frame sits 330 mm above base_link
    index = {}
    for _, instruction in program.instructions[4:]:
        index.setdefault(len(index) + 1, int(instruction.split("[")[1].split("]")[0]))
    for k, w in enumerate(plan.waypoints[1:], start=1):
        entry = program.positions[index[k]]
        assert (entry["uf"], entry["ut"]) == (0, 1)
        scene = plan.arm_setup.base.matrix @ world @ entry["matrix"]
        assert np.max(np.abs(scene[:3, 3] - np.array(w.at))) < 0.01
        assert rotation_angle(scene, matrix_from_quaternion(w.orientation)) < 1e-6
    speeds = [instruction.split()[2] for _, instruction in program.instructions[4:]]
    assert speeds == ["500mm/sec", "250mm/sec", "500mm/sec"]


def flags_by_definition(arm, joints):
    """F/N from the sign of controller J5, T/B from the wrist centre against axis 1, turns of J1, J4, J6."""
    kin = ArmKinematics(arm)
    q = np.atleast_2d(joints)
    flange = kin.flange(q)
    centre = flange[:, :3, 3] - arm.opw.c4 * flange[:, :3, 2]
    out = []
    for qi, c in zip(controller_joints(arm, q), centre):
        along = c[0] * np.cos(np.radians(qi[0])) + c[1] * np.sin(np.radians(qi[0]))
        turns = [int(np.floor((qi[i] + 180) / 360)) for i in (0, 3, 5)]
        out.append(("F" if qi[4] > 0 else "N", "B" if along < 0 else "T", turns))
    return out


def test_configuration_flags_follow_their_definitions_and_pick_the_planned_joints():
    arm = arm_by_name(ARM)
    kin = ArmKinematics(arm)
    rng = np.random.default_rng(4)
    lower, upper = arm.lower_deg + 5, arm.upper_deg - 5
    q = rng.uniform(lower, upper, size=(300, 6))
    q = q[np.abs(wrap_deg(q[:, 4])) > 5]  # away from the wrist singularity
    configs = fanuc_configuration(arm, q)
    for qi, config, (flip, side, turns) in zip(q, configs, flags_by_definition(arm, q)):
        assert config.split(",")[0].split()[0] == flip
        assert config.split(",")[0].split()[2] == side
        assert [int(t) for t in config.split(", ")[1:]] == turns
        # the string picks the planned branch among every IK solution of the pose
        solutions = kin.solve(kin.tcp(qi[None]))[0]
        solutions = solutions[~np.isnan(solutions[:, 0])]
        same = [s for s in solutions if fanuc_configuration(arm, s[None])[0].split(",")[0] == config.split(",")[0]]
        assert len(same) == 1
        np.testing.assert_allclose(wrap_deg(same[0] - qi), 0, atol=1e-6)


@pytest.mark.parametrize(
    "settings, arm, path, message",
    [
        ({}, None, ("arm",), "target fanuc needs the scene's arm"),
        ({"zone": "z10"}, ARM, ("program", "zone"), "FANUC's CNTn is not a corner radius"),
        ({"speed": 12.5}, ARM, ("program", "speed"), "a whole number of mm/sec"),
        ({"speed": "v2500"}, ARM, ("program", "speed"), "a whole number of mm/sec from 1 to 2000"),
        ({"moves": (MoveSetting("a", zone="z5"),)}, ARM, ("program", "moves", 0, "zone"), "FINE only"),
        ({"module": "1cell"}, ARM, ("program", "module"), "not a TP program name"),
        ({}, "ur5e", ("arm",), "target fanuc writes FANUC programs; ur5e is made by Universal Robots"),
    ],
)
def test_unwritable_settings_are_refused_where_they_are(settings, arm, path, message):
    setup = None if arm is None else ArmSetup(arm_by_name(arm))
    problems = check_program(ProgramSpec(**settings), setup)
    assert any(p == path and message in m for p, m in problems), problems


def test_a_plan_without_joints_is_refused():
    with pytest.raises(EmitError, match="target fanuc needs"):
        emit_fanuc(fig3_plan())


@pytest.mark.parametrize(
    "mutate, expected",
    [
        (lambda t: t.replace("/POS\n", ""), "not /PROG /ATTR /MN /POS /END"),
        (lambda t: t.replace("LINE_COUNT\t= 7;", "LINE_COUNT\t= 6;"), "LINE_COUNT 6 but 7 lines"),
        (lambda t: t.replace("   6:  L", "   7:  L"), "line numbers"),
        (lambda t: t.replace("L P[3] 250mm/sec", "L P[3] 250%"), "L with %"),
        (lambda t: t.replace("L P[3]", "L P[9]"), "positions used"),
        (lambda t: t.replace("CONFIG : 'N", "CONFIG : 'X", 1), "CONFIG"),
        (lambda t: t.replace("FINE ;", "FAST ;", 1), "unknown instruction"),
    ],
)
def test_structure_check_rejects(mutate, expected):
    good = emit_fanuc(fanuc_plan())
    broken = mutate(good)
    assert broken != good
    assert any(expected in p for p in fanuc_structure(broken)), fanuc_structure(broken)
