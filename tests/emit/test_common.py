"""What every emitter is built from: blend radii, frames, per-move settings, refusals."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robtest.arm.catalog import arm_by_name
from robtest.arm.model import ArmSetup, Frame
from robtest.emit.common import blend_radii, check_arm, check_tool, program_setup
from robtest.errors import EmitError
from robtest.scene.model import FrameSpec, ProgramSpec

from emit_plans import arm_plan, fig3_plan, make_plan

coordinate = st.floats(-1000, 1000, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(coordinate, coordinate, coordinate), min_size=1, max_size=12),
       st.lists(st.floats(0, 300, allow_nan=False), min_size=12, max_size=12))
def test_blend_radii_never_overlap_never_exceed_the_zone_and_vanish_at_the_ends(points, zones):
    p = np.array(points)
    radii = blend_radii(p, zones[:len(p)])
    assert radii[0] == 0 and radii[-1] == 0 and np.all(radii >= 0)
    assert np.all(radii <= np.array(zones[:len(p)]) + 1e-12)
    lengths = np.linalg.norm(np.diff(p, axis=0), axis=1)
    assert np.all(radii[:-1] + radii[1:] <= lengths + 1e-9)


def test_fanucs_world_frame_is_330_mm_above_base_link():
    plan = arm_plan("fanuc_lrmate200id", base=Frame(np.array([10.0, 20.0, 30.0]), (1.0, 0.0, 0.0, 0.0)))
    setup = program_setup(plan)
    np.testing.assert_allclose(setup.world[:3, 3], [10, 20, 360])
    np.testing.assert_allclose(setup.positions[0], np.array(plan.waypoints[0].at) - [10, 20, 360], atol=1e-9)


def test_a_work_object_by_name_alone_is_the_scene_frame_and_wobj0_the_world():
    plan = arm_plan("abb_irb2400", ProgramSpec(wobj="table"), base=Frame(np.array([0.0, 0.0, 500.0]),
                                                                           (1.0, 0.0, 0.0, 0.0)))
    np.testing.assert_allclose(program_setup(plan).wobj[:3, 3], [0, 0, -500])
    plan = arm_plan("abb_irb2400", ProgramSpec(wobj="wobj0"), base=Frame(np.array([0.0, 0.0, 500.0]),
                                                                           (1.0, 0.0, 0.0, 0.0)))
    np.testing.assert_allclose(program_setup(plan).wobj, np.eye(4))


def test_the_last_move_stops_whatever_its_zone():
    plan = make_plan([("a", (0, 0, 0), None), ("b", (100, 0, 0), None), ("c", (100, 100, 0), None)],
                     ProgramSpec(zone="z50"))
    assert program_setup(plan).moves == [("v1000", "z50"), ("v1000", "fine")]


def test_a_tool_known_by_name_alone_cannot_be_written():
    with pytest.raises(EmitError, match="program.tool: the TCP of 'gripper' is unknown"):
        program_setup(make_plan([("a", (0, 0, 0), None)], ProgramSpec(tool="gripper")))


@pytest.mark.parametrize("program, arm, message", [
    (ProgramSpec(tool="t", tool_frame=FrameSpec()), ArmSetup(arm_by_name("ur5e")), "already gives the TCP"),
    (ProgramSpec(), ArmSetup(arm_by_name("ur5e"), tool=Frame(np.array([0, 0, 100.0]))), "name the tool"),
    (ProgramSpec(tool="t"), None, "the TCP of 't' is unknown"),
])
def test_the_tcp_must_be_known_and_given_once(program, arm, message):
    assert message in check_tool(program, arm)[0][1]


def test_a_target_of_another_vendor_is_refused():
    assert check_arm("urscript", ArmSetup(arm_by_name("ur5e"))) == []
    assert "made by ABB" in check_arm("urscript", ArmSetup(arm_by_name("abb_irb2400")))[0][1]
    assert check_arm("rapid", None) == [] and check_arm("krl", None, needs_joints="why")[0][0] == ("arm",)


def test_a_plan_without_trajectory_is_refused():
    plan = fig3_plan()
    with pytest.raises(EmitError, match="no trajectory"):
        program_setup(type(plan)(**{**plan.__dict__, "path": (), "waypoints": ()}))
