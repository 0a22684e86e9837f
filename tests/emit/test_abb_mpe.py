"""The abb_motion_program_exec export: the library itself builds the program; its log reads back.

The exported script is imported with abb-motion-program-exec installed
(pip): its ``motion_program()`` builds a ``MotionProgram`` with the
library's own types, which is inspected command by command against the
plan, rendered by the library as RAPID and serialised to the binary format
its controller interpreter reads; none of it needs a controller.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("abb_motion_program_exec")
import abb_motion_program_exec as abb  # noqa: E402

from robtest.check.readers import read_log_text  # noqa: E402
from robtest.emit.abb_mpe import LOG_HEADER, check_program, emit_abb_mpe  # noqa: E402
from robtest.scene.model import ProgramSpec  # noqa: E402

from emit_plans import GOLDEN, REGENERATE, arm_rapid_plan, awkward_plan, fig3_plan  # noqa: E402
from program_readers import load_abb_mpe, matrix_from_quaternion, rotation_angle  # noqa: E402


def commands(text, tmp_path):
    module = load_abb_mpe(text, tmp_path)
    mp = module.motion_program()
    return module, mp, mp._commands


def test_abb_mpe_matches_golden():
    text = emit_abb_mpe(arm_rapid_plan())
    golden = GOLDEN / "arm_irb2400_abb_mpe.py.txt"  # not .py: pytest would import it
    if REGENERATE:
        golden.write_text(text, encoding="utf-8")
    assert text == golden.read_text(encoding="utf-8")


def test_the_library_builds_the_same_program(tmp_path):
    plan = arm_rapid_plan()
    module, mp, cmds = commands(emit_abb_mpe(plan), tmp_path)
    assert type(cmds[0]).__name__ == "MoveAbsJCommand"
    np.testing.assert_allclose(cmds[0].to_joint_pos.robax, plan.waypoints[0].joints, atol=1e-6)
    assert all(type(c).__name__ == "MoveLCommand" for c in cmds[1:]) and len(cmds) == len(plan.path)
    assert module.TOOL.tframe.trans == [0, 0, 150] and module.TOOL.tload.mass == 2.5
    wobj = np.eye(4)
    wobj[:3, :3] = matrix_from_quaternion(module.WOBJ.uframe.rot)
    wobj[:3, 3] = module.WOBJ.uframe.trans
    for k, cmd in enumerate(cmds[1:], start=1):
        w = plan.waypoints[k]
        target = np.eye(4)
        target[:3, :3] = matrix_from_quaternion(cmd.to_point.rot)
        target[:3, 3] = cmd.to_point.trans
        scene = wobj @ target
        assert np.max(np.abs(scene[:3, 3] - np.array(w.at))) < 0.01
        assert rotation_angle(scene, matrix_from_quaternion(w.orientation)) < 1e-6
        assert tuple(cmd.to_point.robconf) == w.config
    assert [c.speed.v_tcp for c in cmds] == [500, 500, 250, 200, 500]
    assert [c.zone for c in cmds[1:]] == [abb.z10, abb.z50, abb.z10, abb.fine]
    assert len(mp.get_program_bytes()) > 0  # what the controller's interpreter reads
    rapid = mp.get_program_rapid()
    assert "MoveAbsJ" in rapid and rapid.count("MoveL") == len(plan.path) - 1


def test_without_joints_the_start_is_a_movej(tmp_path):
    _, _, cmds = commands(emit_abb_mpe(fig3_plan()), tmp_path)
    assert [type(c).__name__ for c in cmds] == ["MoveJCommand", "MoveLCommand", "MoveLCommand"]
    assert cmds[0].to_point.trans == [-300, -100, 300]


def test_the_script_prints_its_rapid_without_a_controller(tmp_path):
    path = tmp_path / "awkward_names_abb_mpe.py"
    path.write_text(emit_abb_mpe(awkward_plan()), encoding="utf-8")
    out = subprocess.run([sys.executable, str(path)], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "MODULE" in out.stdout and "MoveL" in out.stdout


def test_its_log_reads_back_as_the_abb_mpe_format():
    """A log as the script writes it: the library's columns, seconds and degrees."""
    plan = arm_rapid_plan()
    joints = np.array([w.joints for w in plan.waypoints])
    rows = [",".join(LOG_HEADER)]
    for i in range(40):
        q = joints[min(i // 10, len(joints) - 1)]
        rows.append(",".join(f"{v:.6f}" for v in [1234.5 + 0.004 * i, 1 + i // 10, *q]))
    trace = read_log_text("\n".join(rows) + "\n", "log.csv", fmt="abb_mpe")
    np.testing.assert_allclose(trace.times_s[:2], [0.0, 0.004], atol=1e-9)
    np.testing.assert_allclose(trace.joints_deg[0], joints[0], atol=1e-6)
    assert trace.positions_mm is None and trace.units.angle == "deg" and trace.units.time == "s"


def test_a_log_of_another_layout_is_not_the_abb_mpe_format():
    from robtest.errors import LogFormatError

    with pytest.raises(LogFormatError, match="not an abb_motion_program_exec log"):
        read_log_text("t,x,y,z\n0,1,2,3\n1,1,2,3\n", "log.csv", fmt="abb_mpe")


def test_its_checks_are_rapids():
    assert check_program(ProgramSpec(module="main"))[0][0] == ("program", "module")
