"""Every emitter round-trips: random plans and frames, written and read back.

RAPID is read back by robtest's own importer (scene/rapid.py), the other
languages by the readers of tests/program_readers.py. Positions must come
back within 0.01 mm, orientations within 1e-6 rad, and configurations (ABB
confdata, the start's joints, FANUC's CONFIG) unchanged. The frames are
random: the arm's base in the scene, the TCP in the flange, the work object.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from robtest.arm.catalog import arm_by_name
from robtest.arm.model import Frame
from robtest.emit.fanuc import emit_fanuc
from robtest.emit.krl import emit_krl
from robtest.emit.rapid import emit_rapid, rapid_point_names
from robtest.emit.urscript import emit_urscript
from robtest.scene.model import FrameSpec, ProgramSpec
from robtest.scene.program import PREDEFINED_SPEEDS_MM_S, ZONE_RADII_MM
from robtest.scene.rapid import read_rapid_module

from emit_plans import arm_plan, make_plan
from program_readers import (krl_structure, matrix_from_quaternion, rapid_structure, read_fanuc, read_krl,
                             read_urscript, rotation_angle, urscript_structure)

POSITION_MM = 0.01
ORIENTATION_RAD = 1e-6

coordinate = st.floats(-2000, 2000, allow_nan=False, allow_infinity=False)
position = st.tuples(coordinate, coordinate, coordinate)


@st.composite
def unit_quaternion(draw):
    q = np.array(draw(st.tuples(*[st.floats(-1, 1, allow_nan=False)] * 4)))
    if np.linalg.norm(q) < 0.1:
        q = np.array([1.0, 0.0, 0.0, 0.0])
    q = q / np.linalg.norm(q)
    return tuple(float(v) for v in q)


frame_spec = st.builds(FrameSpec, position, unit_quaternion())


def arm_frame(draw_frame: FrameSpec, scale: float = 1.0) -> Frame:
    return Frame(np.array(draw_frame.at) * scale, draw_frame.orientation)


def close(matrix, at, orientation) -> bool:
    return (np.max(np.abs(matrix[:3, 3] - np.array(at))) < POSITION_MM
            and rotation_angle(matrix, matrix_from_quaternion(orientation)) < ORIENTATION_RAD)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(position, unit_quaternion()), min_size=2, max_size=8), st.none() | frame_spec,
       st.none() | frame_spec, st.sampled_from(sorted(PREDEFINED_SPEEDS_MM_S)), st.sampled_from(sorted(ZONE_RADII_MM)))
def test_rapid_and_urscript_without_an_arm(points, wobj, tool, speed, zone):
    program = ProgramSpec(module="prop", speed=speed, zone=zone,
                          tool="tool0" if tool is None else "tTool", tool_frame=tool,
                          wobj=None if wobj is None else "wObj", wobj_frame=wobj)
    plan = make_plan([(f"p{k}", at, q) for k, (at, q) in enumerate(points)], program)
    text = emit_rapid(plan)
    assert rapid_structure(text) == []
    module = read_rapid_module(text)
    names = rapid_point_names(plan)
    by_ident = {t.name: t for t in module.targets}
    for w in plan.waypoints:
        target = by_ident[names[w.name]]
        assert np.max(np.abs(target.at - np.array(w.at))) < POSITION_MM
        assert rotation_angle(matrix_from_quaternion(target.orientation), matrix_from_quaternion(w.orientation)) \
            < ORIENTATION_RAD
    if tool is not None:
        assert close(module.tools["ttool"].frame, tool.at, tool.orientation)
    script = emit_urscript(plan)
    assert urscript_structure(script) == []
    ur = read_urscript(script)
    poses = [ur.start_pose] + [m[0] for m in ur.moves]
    for w, pose in zip(plan.waypoints, poses):
        assert close(pose, w.at, w.orientation)


def random_joints(data, arm_name, n):
    arm = arm_by_name(arm_name)
    lower, upper = np.maximum(arm.lower_deg, -350) + 2, np.minimum(arm.upper_deg, 350) - 2
    rows = data.draw(st.lists(st.tuples(*[st.floats(float(lo), float(hi), allow_nan=False)
                                          for lo, hi in zip(lower, upper)]), min_size=n, max_size=n))
    return np.array(rows)


def small_frame(data):
    """A base or tool frame of robotic size (within 500 mm)."""
    spec = data.draw(frame_spec)
    return Frame(np.array(spec.at) / 4.0, spec.orientation)


@settings(max_examples=40, deadline=None)
@given(st.data(), st.integers(2, 6))
def test_rapid_with_an_arm_keeps_the_confdata_and_the_start_joints(data, n):
    joints = random_joints(data, "abb_irb2400", n)
    wobj = data.draw(st.none() | frame_spec)
    program = ProgramSpec(module="prop", tool="tTool", wobj=None if wobj is None else "wObj", wobj_frame=wobj)
    plan = arm_plan("abb_irb2400", program, joints=joints, base=small_frame(data), tool=small_frame(data))
    text = emit_rapid(plan)
    assert rapid_structure(text) == []
    module = read_rapid_module(text)
    by_name = {t.name: t for t in module.targets}
    base = plan.arm_setup.base.matrix
    for w in plan.waypoints[1:]:
        t = by_name[w.name]
        world = np.eye(4)
        world[:3, :3] = matrix_from_quaternion(t.orientation)
        world[:3, 3] = t.at
        assert close(base @ world, w.at, w.orientation)
        assert t.config == w.config
    start = [float(v) for v in text.split("robtest_start := [[")[1].split("]")[0].split(",")]
    np.testing.assert_allclose(start, plan.waypoints[0].joints, atol=1e-6)


@settings(max_examples=40, deadline=None)
@given(st.data(), st.integers(2, 6))
def test_krl_with_random_frames(data, n):
    joints = random_joints(data, "kuka_kr6_r900_2", n)
    wobj = data.draw(st.none() | frame_spec)
    program = ProgramSpec(module="prop", tool="tTool", wobj=None if wobj is None else "wObj", wobj_frame=wobj,
                          zone=data.draw(st.sampled_from(sorted(ZONE_RADII_MM))))
    plan = arm_plan("kuka_kr6_r900_2", program, joints=joints, base=small_frame(data), tool=small_frame(data))
    src, dat = emit_krl(plan)
    assert krl_structure(src, dat) == []
    program_read = read_krl(src, dat)
    np.testing.assert_allclose(program_read.start_joints, joints[0], atol=1e-6)
    base = plan.arm_setup.base.matrix
    user = np.eye(4) if program_read.base is None else program_read.base
    by_point = {}
    for name, frame, _, _ in program_read.moves:
        by_point[name] = base @ user @ frame
    lin = [m[0] for m in program_read.moves]
    for w, name in zip(plan.waypoints[1:], lin):
        assert close(by_point[name], w.at, w.orientation)


@settings(max_examples=40, deadline=None)
@given(st.data(), st.integers(2, 6))
def test_fanuc_with_random_frames(data, n):
    from robtest.emit.fanuc import controller_joints, fanuc_configuration

    arm = arm_by_name("fanuc_lrmate200id")
    joints = random_joints(data, "fanuc_lrmate200id", n)
    plan = arm_plan("fanuc_lrmate200id", ProgramSpec(module="prop", tool="tTool"), joints=joints,
                    base=small_frame(data), tool=small_frame(data))
    program = read_fanuc(emit_fanuc(plan))
    np.testing.assert_allclose(program.positions[1]["joints"], controller_joints(arm, joints[:1])[0], atol=1e-6)
    world = np.eye(4)
    world[2, 3] = 330.0
    base = plan.arm_setup.base.matrix
    targets = [int(i.split("[")[1].split("]")[0]) for _, i in program.instructions[4:]]
    configs = fanuc_configuration(arm, joints)
    for k, (w, index) in enumerate(zip(plan.waypoints[1:], targets), start=1):
        entry = program.positions[index]
        assert close(base @ world @ entry["matrix"], w.at, w.orientation)
        assert entry["config"] == configs[k]


@settings(max_examples=30, deadline=None)
@given(st.data(), st.integers(2, 6))
def test_urscript_with_an_arm_and_random_frames(data, n):
    joints = random_joints(data, "ur5e", n)
    plan = arm_plan("ur5e", ProgramSpec(module="prop", tool="tTool"), joints=joints, base=small_frame(data),
                    tool=small_frame(data))
    script = emit_urscript(plan)
    assert urscript_structure(script) == []
    ur = read_urscript(script)
    np.testing.assert_allclose(ur.start_joints, joints[0], atol=1e-5)
    assert close(ur.tcp, plan.arm_setup.tool.at, plan.arm_setup.tool.orientation)
    base = plan.arm_setup.base.matrix
    for w, (pose, _, _, _) in zip(plan.waypoints[1:], ur.moves):
        assert close(base @ pose, w.at, w.orientation)
