"""URScript emitter: golden programs, the script port's layout, blends, units, round trip.

No URScript grammar is published on PyPI (searched: the package lists name
only ur-py-ctl, a wrapper that sends scripts); the structure checker and the
reader in tests/program_readers.py are written apart from the emitter.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from robtest.arm.model import Frame
from robtest.emit.urscript import check_program, emit_urscript, rotation_vector_from_quaternion
from robtest.errors import EmitError
from robtest.scene.model import MoveSetting, Payload, ProgramSpec

from emit_plans import GOLDEN, REGENERATE, arm_plan, awkward_plan, fig3_plan, make_plan
from program_readers import (matrix_from_quaternion, matrix_from_rotation_vector, read_urscript, rotation_angle,
                             urscript_structure)


def arm_ur_plan():
    program = ProgramSpec(module="ur_cell", speed="v500", zone="z50", payload=Payload(1.2, (0.0, 10.0, 40.0)),
                          tool="gripper", moves=(MoveSetting("p30", speed=150.0, zone="z10"),))
    return arm_plan("ur5e", program, tool=Frame(np.array([0.0, 0.0, 120.0]), (1.0, 0.0, 0.0, 0.0)))


def short_moves_plan():
    """Moves of 4 mm and 1 mm between long ones, with z50: the blends must shrink."""
    points = [("a", (0, 0, 500), None), ("b", (300, 0, 500), None), ("c", (304, 0, 500), None),
              ("d", (304, 1, 500), None), ("e", (304, 300, 500), None)]
    return make_plan(points, ProgramSpec(module="short_moves", zone="z50"))


PLANS = {"fig3_traj2.script": fig3_plan, "awkward_names.script": awkward_plan, "arm_ur5e.script": arm_ur_plan,
         "short_moves.script": short_moves_plan}


@pytest.mark.parametrize("name", sorted(PLANS))
def test_urscript_matches_golden(name):
    text = emit_urscript(PLANS[name]())
    golden = GOLDEN / name
    if REGENERATE:
        golden.write_text(text, encoding="utf-8")
    assert text == golden.read_text(encoding="utf-8")


@pytest.mark.parametrize("name", sorted(PLANS))
def test_every_program_has_the_script_ports_layout(name):
    text = emit_urscript(PLANS[name]())
    assert text.startswith(f"def {PLANS[name]().program.module}():\n")  # nothing before def, not a comment
    assert urscript_structure(text) == []


def test_blends_never_overlap_and_are_zero_at_both_ends():
    program = read_urscript(emit_urscript(short_moves_plan()))
    radii_mm = [r * 1000 for _, _, _, r in program.moves]
    # b: neighbours 300 and 4 mm -> 2 mm; c: 4 and 1 mm -> 0.5 mm; d: 1 and 299 -> 0.5; e: the end
    assert radii_mm == [2.0, 0.5, 0.5, 0.0]
    points = [np.array(p) for p in [(0, 0, 500), (300, 0, 500), (304, 0, 500), (304, 1, 500), (304, 300, 500)]]
    radii = [0.0] + radii_mm
    for k in range(1, len(points)):
        length = np.linalg.norm(points[k] - points[k - 1])
        assert radii[k - 1] + radii[k] <= length + 1e-9


def test_an_arm_plan_starts_by_its_joints_and_sets_tcp_and_payload():
    plan = arm_ur_plan()
    program = read_urscript(emit_urscript(plan))
    np.testing.assert_allclose(program.start_joints, plan.waypoints[0].joints, atol=1e-5)
    np.testing.assert_allclose(program.tcp[:3, 3], [0, 0, 120], atol=1e-9)
    assert program.payload == (1.2, [0.0, 10.0, 40.0])
    speeds = [v for _, _, v, _ in program.moves]
    assert speeds == [0.5, 0.15, 0.5]


def test_without_joints_the_start_is_a_joint_move_to_its_pose():
    text = emit_urscript(fig3_plan())
    program = read_urscript(text)
    assert program.start_joints is None and program.start_pose is not None
    assert "none were planned" in text
    assert "movel" not in text.split("movej")[0]


@pytest.mark.parametrize("name", sorted(PLANS))
def test_round_trip(name):
    plan = PLANS[name]()
    program = read_urscript(emit_urscript(plan))
    setup = getattr(plan, "arm_setup", None)
    base = np.eye(4) if setup is None else setup.base.matrix
    poses = ([program.start_pose] if program.start_pose is not None else [None]) + [m[0] for m in program.moves]
    for k, (w, pose) in enumerate(zip(plan.waypoints, poses)):
        if pose is None:
            continue
        scene = base @ pose
        assert np.max(np.abs(scene[:3, 3] - np.array(w.at))) < 0.01
        q = w.orientation or plan.program.orientation
        assert rotation_angle(scene, matrix_from_quaternion(q)) < 1e-6


def test_rotation_vector_matches_an_independent_formula():
    rng = np.random.default_rng(11)
    q = rng.normal(size=(500, 4))
    q[:20, 1:] *= 1e-9  # near identity
    q[20:40, 0] = 0.0  # exactly half turns
    for quaternion in q:
        r = rotation_vector_from_quaternion(quaternion)
        assert np.linalg.norm(r) <= np.pi + 1e-12
        np.testing.assert_allclose(matrix_from_rotation_vector(r), matrix_from_quaternion(quaternion), atol=1e-9)


def test_rotation_vector_known_values_and_a_zero_quaternion():
    np.testing.assert_allclose(rotation_vector_from_quaternion([0, 1, 0, 0]), [np.pi, 0, 0])
    s = math.sqrt(0.5)
    np.testing.assert_allclose(rotation_vector_from_quaternion([-s, 0, 0, -s]), [0, 0, np.pi / 2])
    with pytest.raises(EmitError, match="not a unit quaternion"):
        rotation_vector_from_quaternion([0, 0, 0, 0])


@pytest.mark.parametrize(
    "settings, path, message",
    [
        ({"speed": "vmax"}, ("program", "speed"), "vmax depends on the robot"),
        ({"speed": "fast"}, ("program", "speed"), "unknown speeddata"),
        ({"zone": "z3"}, ("program", "zone"), "unknown zonedata"),
        ({"moves": (MoveSetting("a", speed="vmax"),)}, ("program", "moves", 0, "speed"), "vmax"),
        ({"module": "1st"}, ("program", "module"), "not a URScript name"),
        ({"module": "def"}, ("program", "module"), "not a URScript name"),
        ({"module": "movej"}, ("program", "module"), "a name the program calls"),
        ({"acceleration_mm_s2": 0.0}, ("program", "acceleration"), "must be > 0"),
        ({"tool": "gripper"}, ("program", "tool"), "the TCP of 'gripper' is unknown"),
    ],
)
def test_unwritable_settings_are_refused_where_they_are(settings, path, message):
    problems = check_program(ProgramSpec(**settings))
    assert any(p == path and message in m for p, m in problems), problems
    with pytest.raises(EmitError, match=message):
        emit_urscript(dataclasses.replace(fig3_plan(), program=ProgramSpec(**settings)))


def test_empty_plan_raises():
    with pytest.raises(EmitError, match="no trajectory"):
        emit_urscript(make_plan([], status="unknown"))


def test_names_are_only_in_comments():
    for line in emit_urscript(awkward_plan()).splitlines():
        code = line.split("#")[0]
        assert "pick" not in code and "station" not in code


@pytest.mark.parametrize(
    "mutate, expected",
    [
        (lambda t: "# robtest\n" + t, "the first line is not 'def name():'"),
        (lambda t: t.replace("\nend\n", "\n"), "the last line is not 'end'"),
        (lambda t: t.replace("r=0)  # 4", "r=0.01)  # 4"), "the last move blends"),
        (lambda t: t.replace("r=0.002)", "r=0.003)"), "beyond half a neighbouring move"),
        (lambda t: t.replace("  movel(", "  speedl(", 1), "unexpected statement"),
        (lambda t: t.replace("  movel(", "movel(", 1), "not indented"),
        (lambda t: t.replace("a=2, v=1, r=0.002)", "a=2, v=1, r=0.002"), "unbalanced"),
    ],
)
def test_structure_check_rejects(mutate, expected):
    good = emit_urscript(short_moves_plan())
    broken = mutate(good)
    assert broken != good
    assert any(expected in p for p in urscript_structure(broken)), urscript_structure(broken)
