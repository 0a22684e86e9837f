"""abb_motion_program_exec: a plan as a Python script that builds, runs and logs its motion program.

Contract: :func:`emit_abb_mpe` writes a Python file (``<module>_abb_mpe.py``)
for the ABB robot-control library abb_motion_program_exec (PyPI
``abb-motion-program-exec``, Rensselaer Polytechnic Institute): a
``motion_program()`` function that builds the same motion program as the
RAPID module with the library's ``MotionProgram`` API (its ``tooldata``,
``wobjdata``, ``MoveAbsJ`` to the start's planned joints or ``MoveJ`` to
its target without joints, then one ``MoveL`` per move with
``robtarget``, ``speeddata`` and ``zonedata``; the same frames, confdata,
speeds and zones as :mod:`.rapid`), and a command line: without
``--url`` it prints the library's own RAPID rendering of the program (no
controller needed), with ``--url http://ROBOT`` it runs the program on a
controller or a RobotStudio virtual controller and writes the library's
joint log as CSV (``--log``, default ``<module>_log.csv``): the header
``timestamp,cmd_num,J1,...,J6`` (seconds from the logger's start, the
command number, joints in degrees), read back by ``robtest check`` as the
``abb_mpe`` log format. The text holds no date: the same plan gives the same
file. What the library's interpreter cannot do is what RAPID cannot:
:func:`check_program` is RAPID's, refused before the search.
"""

from __future__ import annotations

import json

import numpy as np

from ..arm.kinematics import poses_from_matrices
from ..arm.model import ArmSetup
from ..errors import EmitError
from ..plan import Plan
from ..scene.model import ProgramSpec
from ..scene.program import PREDEFINED_SPEEDS_MM_S, VMAX, speed_mm_s
from . import rapid
from .common import check_arm, first_problem, header_lines, plan_arm_setup, program_setup
from .numbers import DEGREE_DECIMALS, MM_DECIMALS, QUATERNION_DECIMALS, fixed

__all__ = ["emit_abb_mpe", "check_program", "LOG_HEADER"]

#: The columns of the library's joint log, as the exported script writes them.
LOG_HEADER = ("timestamp", "cmd_num", "J1", "J2", "J3", "J4", "J5", "J6")

#: tool0's load (the library's ``load0``): a declared tool without a payload.
_NO_LOAD = "abb.loaddata(0.001, [0, 0, 0.001], [1, 0, 0, 0], 0, 0, 0)"


def check_program(program: ProgramSpec, arm: ArmSetup | None = None) -> list[tuple[tuple, str]]:
    """What of ``program`` (and the scene's ``arm``) the export cannot write: RAPID's refusals.

    Examples
    --------
    >>> check_program(ProgramSpec(acceleration_mm_s2=50.0))  # doctest: +NORMALIZE_WHITESPACE
    [(('program', 'acceleration'), 'PathAccLim takes at least 0.1 m/s^2 (100 mm/s^2), got 50.0')]
    """
    problems = [p for p in rapid.check_program(program, arm) if p[0] != ("arm",)]
    return problems + check_arm("abb_mpe", arm)


def emit_abb_mpe(plan: Plan) -> str:
    """The Python script of ``plan`` for abb_motion_program_exec.

    Raises
    ------
    EmitError
        No trajectory, or a setting :func:`check_program` refuses.
    """
    setup = program_setup(plan)
    program = plan.program
    first_problem(check_program(program, plan_arm_setup(plan)))
    at, quaternions = poses_from_matrices(setup.in_wobj())
    tool = "abb.tool0" if program.tool == "tool0" else f"abb.tooldata(True, {_pose(setup.tcp)}, {_load(program)})"
    wobj = "abb.wobj0" if setup.wobj is None or program.wobj.lower() == "wobj0" else (
        f'abb.wobjdata(False, True, "", {_pose(setup.wobj)}, abb.pose([0, 0, 0], [1, 0, 0, 0]))')
    header = header_lines(plan)
    lines = [
        f'"""A robtest plan as a motion program for abb_motion_program_exec ({program.module})."""',
        "",
        *("# " + text for text in header),
        f"# python {program.module}_abb_mpe.py                     prints the program as RAPID (no controller)",
        f"# python {program.module}_abb_mpe.py --url http://ROBOT  runs it and writes the joint log as CSV",
        "# (the library's interpreter keeps the controller's own acceleration: no PathAccLim)",
        "",
        "import argparse",
        "import csv",
        "",
        "import abb_motion_program_exec as abb",
        "",
        f"TOOL = {tool}",
        f"WOBJ = {wobj}",
        f"LOG_HEADER = {list(LOG_HEADER)!r}",
        "",
        "",
        "def motion_program():",
        f'    """The motion program: the start, then {len(plan.path) - 1} moves."""',
        "    mp = abb.MotionProgram(tool=TOOL, wobj=WOBJ)",
    ]
    start = json.dumps(plan.path[0])
    if setup.joints is not None:
        joints = ", ".join(fixed(v, DEGREE_DECIMALS) for v in setup.joints[0])
        lines.append(f"    # to the start {start}: a joint move to its planned joints")
        lines.append(f"    mp.MoveAbsJ(abb.jointtarget([{joints}], [0] * 6), {_speed(program.speed)}, abb.fine)")
    else:
        lines.append(f"    # to the start {start}: a joint move (MoveJ), not a planned move: no joints were planned")
        lines.append(f"    mp.MoveJ({_robtarget(at[0], quaternions[0], None)}, {_speed(program.speed)}, abb.fine)")
    for k, (name, (speed, zone)) in enumerate(zip(plan.path[1:], setup.moves), start=1):
        config = None if setup.configs is None else setup.configs[k]
        lines.append(f"    mp.MoveL({_robtarget(at[k], quaternions[k], config)}, {_speed(speed)}, abb.{zone})"
                     f"  # {k}: {json.dumps(name)}")
    lines += [
        "    return mp",
        "",
        "",
        "def main():",
        "    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])",
        '    parser.add_argument("--url", help="the controller (http://ROBOT:80); without it, print the RAPID")',
        f'    parser.add_argument("--log", default="{program.module}_log.csv", help="where the joint log goes")',
        "    args = parser.parse_args()",
        "    mp = motion_program()",
        "    if args.url is None:",
        "        print(mp.get_program_rapid())",
        "        return",
        "    log = abb.MotionProgramExecClient(base_url=args.url).execute_motion_program(mp)",
        "    columns = list(log.column_headers)",
        "    if columns[:len(LOG_HEADER)] != LOG_HEADER:",
        '        raise SystemExit(f"unexpected log columns {columns}")',
        '    with open(args.log, "w", newline="") as f:',
        "        out = csv.writer(f)",
        "        out.writerow(LOG_HEADER)",
        "        for row in log.data:",
        '            out.writerow([f"{float(v):.6f}" for v in row[:len(LOG_HEADER)]])',
        '    print(f"{len(log.data)} samples written to {args.log}")',
        "",
        "",
        'if __name__ == "__main__":',
        "    main()",
    ]
    return "\n".join(lines) + "\n"


def _numbers(values, decimals: int) -> str:
    return "[" + ", ".join(fixed(v, decimals) for v in values) + "]"


def _pose(matrix: np.ndarray) -> str:
    at, q = poses_from_matrices(matrix[None])
    return f"abb.pose({_numbers(at[0], MM_DECIMALS)}, {_numbers(q[0], QUATERNION_DECIMALS)})"


def _load(program: ProgramSpec) -> str:
    if program.payload is None:
        return _NO_LOAD
    return (f"abb.loaddata({fixed(program.payload.mass_kg, 6)}, {_numbers(program.payload.cog_mm, MM_DECIMALS)}, "
            "[1, 0, 0, 0], 0, 0, 0)")


def _robtarget(at, quaternion, config) -> str:
    cf = "0, 0, 0, 0" if config is None else ", ".join(str(int(c)) for c in config)
    return (f"abb.robtarget({_numbers(at, MM_DECIMALS)}, {_numbers(quaternion, QUATERNION_DECIMALS)}, "
            f"abb.confdata({cf}), [0] * 6)")


def _speed(speed) -> str:
    if isinstance(speed, str) and (speed in PREDEFINED_SPEEDS_MM_S or speed == VMAX):
        return f"abb.{speed}"
    return f"abb.speeddata({fixed(speed_mm_s(speed, EmitError), MM_DECIMALS)}, 500, 5000, 1000)"
