"""FANUC TP: a plan as an ASCII teach-pendant program (``.ls``).

Contract: :func:`emit_fanuc` writes ``/PROG <MODULE>``, ``/ATTR`` (fixed
dates: the same text on every run), ``/MN`` and ``/POS``, ``/END``. ``/MN``
selects ``UFRAME_NUM=0`` (the world frame) and ``UTOOL_NUM=1``, reaches the
start by ``J P[1] 20% FINE`` (a joint move to its planned joints, the
approach), then one ``L P[i] <speed>mm/sec FINE`` per move. ``/POS`` holds
``P[1]`` in joint form (``J1 = ... deg``) and every other point in
Cartesian form, ``UF : 0, UT : 1, CONFIG : 'F/N U/D T/B, t1, t4, t6'``,
``X/Y/Z`` in mm (3 decimals) and ``W/P/R`` in degrees (6 decimals; ``R =
Rz(r) Ry(p) Rx(w)``, rotations about the fixed x, y and z axes).

Frames: FANUC's world frame is the catalog's (330 mm above ``base_link``
for the LR Mate 200iD), and positions are written in it whatever the work
object (a straight move is the same line in any user frame). ``UTOOL 1``
must hold the TCP: the program selects it and cannot set it (frames are
the controller's set-up); the TCP is the arm's ``tool:`` in the flange frame
(the kinematics' ``tool0``, FANUC's faceplate frame).

Joints: the controller's J3 is measured against the horizontal, so it is the
kinematics' J3 minus J2 for the arms whose catalog entry notes the J2/J3
coupling (``ros j3 = controller J3 + J2``); the other joints are the same.

Configuration: the flags are the planned branch (the arm's branch slot,
:mod:`robtest.arm.kinematics`): ``F`` (flip) for the slot's negative OPW
axis-5 angle, which for FANUC's sign convention is a positive J5, else
``N``; ``U``/``D`` for the elbow on the zero pose's side or not (``up`` /
``down``); ``T``/``B`` for the wrist centre in front of axis 1 or behind
it (``front``/``back``). The turn numbers are those of J1, J4 and J6:
``floor((J + 180) / 360)``, 0 for -180 <= J < 180. FANUC's manuals name the
turn axes by system variable; J1, J4, J6 is the order of the
configuration string as the controller shows it for six-axis arms.

What FANUC cannot write here is refused before the search: corner zones
(``CNTn`` is a percentage of a speed-dependent rounding, not the radius the
simulator and the other languages use: only ``fine``), speeds that are not
a whole number of mm/s in 1 ... 2000, an arm of another vendor, and a plan
without an arm (the configuration and the start's joints need one).
"""

from __future__ import annotations

import re
import warnings

import numpy as np
from scipy.spatial.transform import Rotation

from ..arm.kinematics import ArmKinematics, branch_bits
from ..arm.model import ArmSetup
from ..errors import EmitError
from ..plan import Plan
from ..scene.model import ProgramSpec
from ..scene.program import setting_paths, speed_mm_s
from .common import check_arm, check_tool, first_problem, plan_arm_setup, program_setup
from .numbers import DEGREE_DECIMALS, MM_DECIMALS, fixed

__all__ = ["emit_fanuc", "check_program", "fanuc_configuration", "controller_joints", "MAX_NAME_LENGTH",
           "MAX_SPEED_MM_S"]

#: TP program names: at most 36 characters, a letter first.
MAX_NAME_LENGTH = 36
#: The fastest linear speed a TP motion instruction takes, mm/sec.
MAX_SPEED_MM_S = 2000
#: The approach to the start, percent of the joints' speed.
APPROACH_PERCENT = 20

_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z")


def controller_joints(arm, joints) -> np.ndarray:
    """The controller's joint values ``(n, 6)`` deg of the kinematics' joints (the J2/J3 coupling).

    Examples
    --------
    >>> from robtest.arm.catalog import arm_by_name
    >>> controller_joints(arm_by_name("fanuc_lrmate200id"), [[0, 30, 10, 0, -90, 0]]).tolist()
    [[0.0, 30.0, -20.0, 0.0, -90.0, 0.0]]
    """
    q = np.array(np.atleast_2d(joints), dtype=float)
    if arm is not None and "j2_j3_coupling" in arm.notes:
        q[:, 2] = q[:, 2] - q[:, 1]
    return q


def fanuc_configuration(arm, joints) -> list[str]:
    """The ``CONFIG`` strings ``'F/N U/D T/B, t1, t4, t6'`` of kinematics joints ``(n, 6)`` deg.

    Examples
    --------
    >>> from robtest.arm.catalog import arm_by_name
    >>> fanuc_configuration(arm_by_name("fanuc_lrmate200id"), [[0, 0, 0, 0, -90, 200]])
    ['N U T, 0, 0, 1']
    """
    q = np.atleast_2d(np.asarray(joints, dtype=float))
    wrist, shoulder, elbow = branch_bits(ArmKinematics(arm).slots(q))
    controller = controller_joints(arm, q)
    turns = np.floor((controller[:, [0, 3, 5]] + 180.0) / 360.0).astype(int)
    return [
        f"{'NF'[int(w)]} {'UD'[int(e)]} {'TB'[int(s)]}, {t[0]}, {t[1]}, {t[2]}"
        for w, s, e, t in zip(wrist, shoulder, elbow, turns)
    ]


def check_program(program: ProgramSpec, arm: ArmSetup | None = None) -> list[tuple[tuple, str]]:
    """What of ``program`` (and the scene's ``arm``) FANUC TP cannot write, as ``(path, message)`` pairs.

    Examples
    --------
    >>> check_program(ProgramSpec(zone="z10", speed=12.5))  # doctest: +NORMALIZE_WHITESPACE
    [(('program', 'speed'), 'FANUC takes a whole number of mm/sec from 1 to 2000, got 12.5'),
     (('program', 'zone'), "FANUC's CNTn is not a corner radius: robtest writes FINE only, got 'z10'"),
     (('arm',), "target fanuc needs the scene's arm: the configuration strings and the start's joints come
      from the planned joints")]
    """
    problems = []
    name = program.module
    if not (_NAME.match(name) and len(name) <= MAX_NAME_LENGTH):
        problems.append((("program", "module"), f"{name!r} is not a TP program name (a letter, then letters, "
                                                f"digits or _, at most {MAX_NAME_LENGTH} characters)"))
    speeds, zones = setting_paths(program)
    for path, speed in speeds:
        try:
            value = speed_mm_s(speed, EmitError)
        except EmitError as exc:
            problems.append((path, str(exc).split(": ", 1)[-1]))
            continue
        if not (value.is_integer() and 1 <= value <= MAX_SPEED_MM_S):
            problems.append((path, f"FANUC takes a whole number of mm/sec from 1 to {MAX_SPEED_MM_S}, "
                                   f"got {speed!r}"))
    for path, zone in zones:
        if zone != "fine":
            problems.append((path, f"FANUC's CNTn is not a corner radius: robtest writes FINE only, got {zone!r}"))
    problems += check_tool(program, arm)
    problems += check_arm("fanuc", arm, needs_joints="the configuration strings and the start's joints come "
                                                    "from the planned joints")
    return problems


def emit_fanuc(plan: Plan) -> str:
    """The ``.ls`` text of ``plan``.

    Raises
    ------
    EmitError
        No trajectory, no joints or no catalog arm, or a setting :func:`check_program` refuses.
    """
    setup = program_setup(plan)
    program = plan.program
    first_problem(check_program(program, plan_arm_setup(plan)))
    if setup.joints is None or setup.arm is None:
        raise EmitError("arm: target fanuc needs the planned joints and the arm (a plan of a scene with a "
                        "catalog arm)")
    configs = fanuc_configuration(setup.arm, setup.joints)
    start = controller_joints(setup.arm, setup.joints[:1])[0]

    index: dict[str, int] = {}
    for k, name in enumerate(plan.path):
        if k > 0 and name not in index:
            index[name] = len(index) + 2  # P[1] is the start's joints
    body = [f"! robtest: {len(plan.path) - 1} moves", "UFRAME_NUM=0", "UTOOL_NUM=1",
            f"J P[1] {APPROACH_PERCENT}% FINE"]
    for name, (speed, _zone) in zip(plan.path[1:], setup.moves):
        body.append(f"L P[{index[name]}] {int(speed_mm_s(speed, EmitError))}mm/sec FINE")
    lines = [f"/PROG  {program.module.upper()}", "/ATTR"]
    lines += _attributes(len(body))
    lines.append("/MN")
    lines += [f"{n:4d}:  {instruction} ;" for n, instruction in enumerate(body, start=1)]
    lines.append("/POS")
    joint_text = [f"J{i + 1}= {_real(v, DEGREE_DECIMALS)} deg" for i, v in enumerate(start)]
    lines += ["P[1]{", "   GP1:", "\tUF : 0, UT : 1,",
              "\t" + ",\t".join(joint_text[:3]) + ",", "\t" + ",\t".join(joint_text[3:]), "};"]
    written = set()
    for k, name in enumerate(plan.path):
        if k == 0 or name in written:
            continue
        written.add(name)
        x, y, z = (_real(v, MM_DECIMALS) for v in setup.poses[k][:3, 3])
        w, p, r = (_real(v, DEGREE_DECIMALS) for v in _wpr(setup.poses[k]))
        lines += [f"P[{index[name]}]{{", "   GP1:", f"\tUF : 0, UT : 1,\t\tCONFIG : '{configs[k]}',",
                  f"\tX = {x} mm,\tY = {y} mm,\tZ = {z} mm,", f"\tW = {w} deg,\tP = {p} deg,\tR = {r} deg", "};"]
    lines.append("/END")
    return "\n".join(lines) + "\n"


def _attributes(line_count: int) -> list[str]:
    return [
        "OWNER\t\t= MNEDITOR;",
        'COMMENT\t\t= "robtest";',
        "PROG_SIZE\t= 0;",
        "CREATE\t\t= DATE 00-01-01  TIME 00:00:00;",
        "MODIFIED\t= DATE 00-01-01  TIME 00:00:00;",
        "FILE_NAME\t= ;",
        "VERSION\t\t= 0;",
        f"LINE_COUNT\t= {line_count};",
        "MEMORY_SIZE\t= 0;",
        "PROTECT\t\t= READ_WRITE;",
        "TCD:  STACK_SIZE\t= 0,",
        "      TASK_PRIORITY\t= 50,",
        "      TIME_SLICE\t= 0,",
        "      BUSY_LAMP_OFF\t= 0,",
        "      ABORT_REQUEST\t= 0,",
        "      PAUSE_REQUEST\t= 0;",
        "DEFAULT_GROUP\t= 1,*,*,*,*;",
        "CONTROL_CODE\t= 00000000 00000000;",
    ]


def _real(value: float, decimals: int) -> str:
    """A real as TP position data writes it: every decimal kept (``0.000``), never ``-0``."""
    text = fixed(value, decimals)  # rounds, refuses non-finite values, turns -0 into 0
    return f"{float(text):.{decimals}f}"


def _wpr(matrix: np.ndarray) -> tuple[float, float, float]:
    """``(w, p, r)`` degrees of a frame: ``R = Rz(r) Ry(p) Rx(w)``."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # gimbal lock at p = +-90: any split of w and r is exact
        r, p, w = Rotation.from_matrix(matrix[:3, :3]).as_euler("ZYX", degrees=True)
    return float(w), float(p), float(r)

