"""KUKA KRL emitter: golden .src/.dat, structure, krllint, frames and Euler angles, round trip.

No KRL grammar is published on PyPI; krllint (PyPI, a KRL code checker by
other authors: layout, keyword case, whitespace) checks every program as an
independent style checker, and the structure checker and reader in
tests/program_readers.py are written apart from the emitter.
"""

from __future__ import annotations

import dataclasses
import subprocess
import sys

import numpy as np
import pytest

from robtest.arm.catalog import arm_by_name
from robtest.arm.model import ArmSetup, Frame
from robtest.emit.krl import check_program, emit_krl, frame_text
from robtest.errors import EmitError
from robtest.scene.model import FrameSpec, MoveSetting, Payload, ProgramSpec

from emit_plans import GOLDEN, REGENERATE, arm_plan, fig3_plan
from program_readers import krl_frame, krl_structure, matrix_from_quaternion, read_krl, rot_y, rotation_angle


def kuka_plan():
    program = ProgramSpec(module="kuka_cell", speed="v500", zone="z10", tool="gripper", wobj="table",
                          wobj_frame=FrameSpec((600.0, -200.0, 100.0), (0.9238795325112867, 0.0, 0.0, 0.3826834323650898)),
                          payload=Payload(3.0, (0.0, 0.0, 60.0)),
                          moves=(MoveSetting("p30", speed=250.0), MoveSetting("p40", zone="z50")))
    return arm_plan("kuka_kr6_r900_2", program, tool=Frame(np.array([0.0, 0.0, 120.0]), (1.0, 0.0, 0.0, 0.0)),
                    base=Frame(np.array([100.0, 0.0, 50.0]), (1.0, 0.0, 0.0, 0.0)))


def kuka_plain_plan():
    return arm_plan("kuka_kr6_r900_2", ProgramSpec(module="kuka_plain"))


PLANS = {"arm_kr6": kuka_plan, "arm_kr6_plain": kuka_plain_plan}


@pytest.mark.parametrize("name", sorted(PLANS))
def test_krl_matches_golden(name):
    src, dat = emit_krl(PLANS[name]())
    for suffix, text in ((".src", src), (".dat", dat)):
        golden = GOLDEN / f"{name}{suffix}"
        if REGENERATE:
            golden.write_text(text, encoding="utf-8")
        assert text == golden.read_text(encoding="utf-8")


@pytest.mark.parametrize("name", sorted(PLANS))
def test_structure_and_an_independent_linter(name, tmp_path):
    src, dat = emit_krl(PLANS[name]())
    assert krl_structure(src, dat) == []
    module = PLANS[name]().program.module
    (tmp_path / f"{module}.src").write_text(src)
    (tmp_path / f"{module}.dat").write_text(dat)
    out = subprocess.run([sys.executable, "-m", "krllint", str(tmp_path)], capture_output=True, text=True)
    assert out.returncode == 0 and "[" not in out.stdout, out.stdout


def test_the_linter_does_flag_a_broken_program(tmp_path):
    src, _ = emit_krl(kuka_plan())
    (tmp_path / "bad.src").write_text(src.replace("LIN P1", "lin  P1"))
    out = subprocess.run([sys.executable, "-m", "krllint", str(tmp_path)], capture_output=True, text=True)
    assert "wrong-case-keyword" in out.stdout and "superfluous-whitespace" in out.stdout


def test_euler_angles_are_z_y_x():
    rng = np.random.default_rng(3)
    for _ in range(200):
        q = rng.normal(size=4)
        m = np.eye(4)
        m[:3, :3] = matrix_from_quaternion(q)
        m[:3, 3] = rng.uniform(-1000, 1000, 3)
        back = krl_frame(frame_text(m))
        assert np.max(np.abs(back[:3, 3] - m[:3, 3])) < 5e-4
        assert rotation_angle(back, m) < 1e-7
    assert frame_text(np.diag([1.0, -1.0, -1.0, 1.0])) == "{X 0,Y 0,Z 0,A 0,B 0,C 180}"


def test_round_trip_start_axes_tool_base_and_targets():
    plan = kuka_plan()
    src, dat = emit_krl(plan)
    program = read_krl(src, dat)
    np.testing.assert_allclose(program.start_joints, plan.waypoints[0].joints, atol=1e-6)
    # $TOOL is in KUKA's flange frame: the catalog's tool0 (z out of the flange) is B = 90 there
    tool = np.eye(4)
    tool[:3, :3] = rot_y(90)
    expected_tool = tool @ plan.arm_setup.tool.matrix
    assert np.max(np.abs(program.tool - expected_tool)) < 1e-6
    base = plan.arm_setup.base.matrix
    for k, (name, frame, vel, cdis) in enumerate(program.moves, start=1):
        w = plan.waypoints[k]
        scene = base @ program.base @ frame
        assert np.max(np.abs(scene[:3, 3] - np.array(w.at))) < 0.01
        assert rotation_angle(scene, matrix_from_quaternion(w.orientation)) < 1e-6
        assert program.comments[name] == f'"{w.name}"'
    assert [vel for _, _, vel, _ in program.moves] == [0.5, 0.25, 0.5]
    assert [cdis for _, _, _, cdis in program.moves] == [10.0, 10.0, None]  # p40's z50: the last stops
    assert program.acceleration == 2.0
    mass, cog = program.load
    assert mass == 3.0
    np.testing.assert_allclose(cog, (tool @ np.array([0, 0, 60.0, 1]))[:3], atol=1e-9)


def test_approximation_distances_are_clamped_to_half_the_shorter_move():
    joints = [[0, -90, 90, 0, 30, 0], [0.5, -90, 90, 0, 30, 0], [1, -90, 90, 0, 30, 0], [20, -80, 80, 0, 30, 0]]
    plan = arm_plan("kuka_kr6_r900_2", ProgramSpec(zone="z100"), joints=joints)
    src, dat = emit_krl(plan)
    program = read_krl(src, dat)
    at = np.array([w.at for w in plan.waypoints])
    lengths = np.linalg.norm(np.diff(at, axis=0), axis=1)
    cdis = [c for _, _, _, c in program.moves]
    assert cdis[-1] is None
    for k, c in enumerate(cdis[:-1], start=1):
        assert c <= min(lengths[k - 1], lengths[k]) / 2 + 1e-9


def test_a_return_to_the_start_is_a_lin_to_its_frame():
    joints = [[0, -90, 90, 0, 30, 0], [20, -80, 80, 30, 40, -20], [0, -90, 90, 0, 30, 0]]
    plan = arm_plan("kuka_kr6_r900_2", joints=joints, names=["a", "b", "a"])
    src, dat = emit_krl(plan)
    program = read_krl(src, dat)
    assert [name for name, _, _, _ in program.moves] == ["P1", "P2"]
    assert program.comments["P2"] == '"a"'


@pytest.mark.parametrize(
    "settings, arm, path, message",
    [
        ({}, None, ("arm",), "target krl needs the scene's arm"),
        ({"module": "a" * 25}, "kuka_kr6_r900_2", ("program", "module"), "not a KRL name"),
        ({"module": "DEFDAT"}, "kuka_kr6_r900_2", ("program", "module"), "not a KRL name"),
        ({"module": "P12"}, "kuka_kr6_r900_2", ("program", "module"), "a name the program declares"),
        ({"speed": "vmax"}, "kuka_kr6_r900_2", ("program", "speed"), "vmax depends on the robot"),
        ({"moves": (MoveSetting("a", zone="z3"),)}, "kuka_kr6_r900_2", ("program", "moves", 0, "zone"), "unknown"),
        ({}, "abb_irb2400", ("arm",), "target krl writes KUKA programs; abb_irb2400 is made by ABB"),
    ],
)
def test_unwritable_settings_are_refused_where_they_are(settings, arm, path, message):
    setup = None if arm is None else ArmSetup(arm_by_name(arm))
    problems = check_program(ProgramSpec(**settings), setup)
    assert any(p == path and message in m for p, m in problems), problems


def test_a_plan_without_joints_is_refused():
    with pytest.raises(EmitError, match="target krl needs"):
        emit_krl(fig3_plan())


@pytest.mark.parametrize(
    "mutate, expected",
    [
        (lambda s, d: (s.replace("DEF kuka_cell( )", "DEF kuka_cell()"), d), "does not start with 'DEF"),
        (lambda s, d: (s.replace("\nEND\n", "\n"), d), "does not end with END"),
        (lambda s, d: (s, d.replace("DEFDAT kuka_cell", "DEFDAT other")), "names differ"),
        (lambda s, d: (s, d.replace("ENDDAT", "END")), "DEFDAT name ... ENDDAT"),
        (lambda s, d: (s.replace("PTP XSTART", "LIN P1\nPTP XSTART"), d), "a LIN before the PTP"),
        (lambda s, d: (s.replace("$TOOL = ROBTEST_TOOL\n", ""), d), "$TOOL not set"),
        (lambda s, d: (s.replace("LIN P3\n", "LIN P3 C_DIS\n"), d), "the last LIN approximates"),
        (lambda s, d: (s.replace("PTP XSTART\n", ""), d), "not exactly one PTP"),
        (lambda s, d: (s, d.replace("DECL FRAME P2=", "DECL FRAME Q2=")), "unreadable"),
        (lambda s, d: (s.replace("$VEL.CP = 0.5 ; m/s\n", "", 1), d), "a LIN before $VEL.CP is set"),
    ],
)
def test_structure_check_rejects(mutate, expected):
    src, dat = emit_krl(kuka_plan())
    bad_src, bad_dat = mutate(src, dat)
    assert (bad_src, bad_dat) != (src, dat)
    assert any(expected in p for p in krl_structure(bad_src, bad_dat)), krl_structure(bad_src, bad_dat)


def test_the_same_plan_gives_the_same_files():
    assert emit_krl(kuka_plan()) == emit_krl(dataclasses.replace(kuka_plan()))
