"""KUKA KRL: a plan as a ``.src`` program and its ``.dat`` data list.

Contract: :func:`emit_krl` returns ``(src, dat)``. The ``.src`` holds ``DEF
<module>( )`` ... ``END``: ``BAS (#INITMOV, 0)`` (KUKA's standard
initialisation of velocities, accelerations and approximation), ``BAS
(#VEL_PTP, 20)`` for the approach, ``$TOOL`` and ``$BASE`` assigned from
frames of the data list, as ``BAS (#TOOL, n)``/``BAS (#BASE, n)`` assign them
from the controller's tables (``$BASE = $NULLFRAME`` without a work object),
``$LOAD`` from ``program.payload``, ``$ACC.CP`` (m/s^2) from
``program.acceleration``, a ``PTP`` to the start's planned axis values (an
``AXIS`` aggregate: every robot axis given, external axes left as they are),
then one ``LIN`` per move (the body of ``DEF`` unindented, as KUKA's own
files are), with ``$VEL.CP`` (m/s) set before each move whose
speed changes and ``$APO.CDIS`` (mm) before each ``LIN ... C_DIS`` whose
approximation distance changes; the last move is exact, and the program
ends there.

Positions are ``FRAME`` aggregates ``{X, Y, Z, A, B, C}`` in the data list:
mm with 3 decimals in the base (work object) frame, and Z-Y-X Euler angles
in degrees with 6 decimals (``R = Rz(A) Ry(B) Rx(C)``, A about z, then B
about the new y, then C about the new x). ``$TOOL`` is the TCP in KUKA's
flange frame: the catalog's ``tool0_in_flange`` (the ROS-Industrial
``tool0`` the kinematics use, z out of the flange, is KUKA's flange frame,
x out of the flange, turned by B = 90 deg) composed with the scene's TCP;
the payload's centre of gravity is turned into that frame too. ``$BASE`` is
the work object in the world frame (``$WORLD`` = ``$ROBROOT``: the
controller's default).

Status and Turn. ``LIN`` ignores Status and Turn (the arm keeps its
configuration along a straight move), so only the start needs a
configuration. KUKA's manuals define Turn bit i as the sign of axis i+1, and
Status bit 0 as the wrist root point behind axis 1 (robtest's ``back``
shoulder), but Status bit 1 against an A3 angle that depends on the robot
type and bit 2 with a convention that differs between published manuals;
so the start is written in axis form, which needs neither: a plan without
joints (no arm) cannot be written, and is refused before the search.
Approximation distances are clamped as the simulator models them (half the
shorter neighbouring move, :func:`~.common.blend_radii`). Identifiers are at
most 24 characters (KRL's limit); point names become ``P1`` ... ``Pk`` in
order of first visit, each declaration followed by a comment with its name.
"""

from __future__ import annotations

import json
import re
import warnings

import numpy as np
from scipy.spatial.transform import Rotation

from ..arm.model import ArmSetup
from ..errors import EmitError
from ..plan import Plan
from ..scene.model import ProgramSpec
from ..scene.program import setting_paths, speed_mm_s, zone_radius_mm
from .common import (blend_radii, check_arm, check_tool, first_problem, header_lines, plan_arm_setup, program_setup,
                     setting_problems)
from .numbers import DEGREE_DECIMALS, METRE_DECIMALS, MM_DECIMALS, fixed

__all__ = ["emit_krl", "check_program", "frame_text", "KRL_KEYWORDS", "MAX_NAME_LENGTH", "TOOL_NAME",
           "BASE_NAME", "START_NAME"]

#: KRL names: at most 24 characters (KUKA System Software, "Names").
MAX_NAME_LENGTH = 24

#: KRL's keywords (KSS 8 programming manual), upper case: no module may take these names.
KRL_KEYWORDS = frozenset(
    """AND ANIN ANOUT B_AND B_NOT B_OR B_EXOR BOOL BRAKE C_DIS C_ORI C_PTP C_VEL CASE CAST_FROM
    CAST_TO CHAR CIRC CIRC_REL CONST CONTINUE DECL DEF DEFAULT DEFDAT DEFFCT DELAY DIGIN DO ELSE
    END ENDDAT ENDFCT ENDFOR ENDIF ENDLOOP ENDSWITCH ENDWHILE ENUM EXIT EXT EXTFCT FALSE FOR GLOBAL
    GOTO HALT IF IMPORT INT INTERRUPT IS LIN LIN_REL LOOP MAXIMUM MINIMUM NOT OR PRIO PTP PTP_REL
    PUBLIC PULSE REAL REPEAT RESUME RETURN SEC SIGNAL STRUC SWITCH THEN TO TRIGGER TRUE UNTIL WAIT
    WHEN WHILE EXOR AXIS E6AXIS FRAME POS E6POS BAS""".split()
)

TOOL_NAME = "ROBTEST_TOOL"
BASE_NAME = "ROBTEST_BASE"
START_NAME = "XSTART"

#: PTP velocity of the approach to the start, percent of the axes' maximum.
APPROACH_PTP_PERCENT = 20

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_POINT_NAME = re.compile(r"P\d+\Z", re.IGNORECASE)
_MM_PER_M = 1000.0
_AXES = ("A1", "A2", "A3", "A4", "A5", "A6")


def frame_text(matrix: np.ndarray) -> str:
    """``{X x,Y y,Z z,A a,B b,C c}`` of a ``(4, 4)`` frame in mm (Z-Y-X Euler angles in degrees).

    Examples
    --------
    >>> frame_text(np.diag([1.0, -1.0, -1.0, 1.0]))
    '{X 0,Y 0,Z 0,A 0,B 0,C 180}'
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # gimbal lock at B = +-90: any split of A and C is exact
        a, b, c = Rotation.from_matrix(matrix[:3, :3]).as_euler("ZYX", degrees=True)
    values = [("X", matrix[0, 3], MM_DECIMALS), ("Y", matrix[1, 3], MM_DECIMALS), ("Z", matrix[2, 3], MM_DECIMALS),
              ("A", a, DEGREE_DECIMALS), ("B", b, DEGREE_DECIMALS), ("C", c, DEGREE_DECIMALS)]
    return "{" + ",".join(f"{key} {fixed(v, decimals)}" for key, v, decimals in values) + "}"


def check_program(program: ProgramSpec, arm: ArmSetup | None = None) -> list[tuple[tuple, str]]:
    """What of ``program`` (and the scene's ``arm``) KRL cannot write, as ``(path, message)`` pairs.

    The module must be a KRL name of at most 24 characters that is no
    keyword nor a name the program declares; speeds must have a value in
    mm/s (not ``vmax``), zones be known; the TCP known; the arm a KUKA arm,
    and there must be one (the start is written in axis form).

    Examples
    --------
    >>> [(path, message[:30]) for path, message in check_program(ProgramSpec(module="DEFDAT"))]
    [(('program', 'module'), "'DEFDAT' is not a KRL name (a "), (('arm',), "target krl needs the scene's a")]
    """
    problems = []
    name = program.module
    if not (_NAME.match(name) and len(name) <= MAX_NAME_LENGTH and name.upper() not in KRL_KEYWORDS):
        problems.append((("program", "module"),
                         f"{name!r} is not a KRL name (a letter or _, then letters, digits or _, at most "
                         f"{MAX_NAME_LENGTH} characters, not a keyword)"))
    elif name.upper() in (TOOL_NAME, BASE_NAME, START_NAME) or _POINT_NAME.match(name):
        problems.append((("program", "module"), f"{name!r} is a name the program declares; choose another"))
    speeds, zones = setting_paths(program)
    problems += setting_problems(speeds, speed_mm_s) + setting_problems(zones, zone_radius_mm)
    problems += check_tool(program, arm)
    problems += check_arm("krl", arm, needs_joints="the start is written as axis values (PTP), which only "
                                                  "a plan with joints has")
    return problems


def emit_krl(plan: Plan) -> tuple[str, str]:
    """The ``.src`` and ``.dat`` texts of ``plan``.

    Raises
    ------
    EmitError
        No trajectory, no joints at the start, or a setting :func:`check_program` refuses.
    """
    setup = program_setup(plan)
    program = plan.program
    first_problem(check_program(program, plan_arm_setup(plan)))
    if setup.joints is None:
        raise EmitError("arm: target krl needs the planned joints of the start (a plan of a scene with an arm)")
    module = program.module
    flange_tool = _tool0_in_flange(setup.arm) @ setup.tcp
    zones = [0.0] + [zone_radius_mm(zone, EmitError) for _, zone in setup.moves]
    radii = blend_radii(setup.positions, zones)
    targets = setup.in_wobj()

    point_of: dict[str, str] = {}
    dat = [f"DEFDAT {module}"]
    dat.append(f"; robtest: the data of {module}.src")
    start = ",".join(f"{axis} {fixed(v, DEGREE_DECIMALS)}" for axis, v in zip(_AXES, setup.joints[0]))
    dat.append(f"DECL AXIS {START_NAME}={{{start}}} ; the start {json.dumps(plan.path[0])}")
    dat.append(f"DECL FRAME {TOOL_NAME}={frame_text(flange_tool)}")
    if setup.wobj is not None:
        dat.append(f"DECL FRAME {BASE_NAME}={frame_text(setup.wobj)}")
    for k, name in enumerate(plan.path):
        if k == 0 or name in point_of:
            continue  # the start is reached by its axis values; a return to it needs its frame
        point_of[name] = f"P{len(point_of) + 1}"
        dat.append(f"DECL FRAME {point_of[name]}={frame_text(targets[k])} ; {json.dumps(name)}")
    dat.append("ENDDAT")

    src = [f"DEF {module}( )"]
    src += ["; " + text for text in header_lines(plan)]
    src.append("BAS (#INITMOV, 0)")
    src.append(f"BAS (#VEL_PTP, {APPROACH_PTP_PERCENT})")
    src.append(f"$TOOL = {TOOL_NAME}")
    src.append(f"$BASE = {BASE_NAME if setup.wobj is not None else '$NULLFRAME'}")
    if program.payload is not None:
        # the centre of gravity is given in the flange frame robtest uses (tool0): turn it into KUKA's
        cog = (_tool0_in_flange(setup.arm) @ np.append(np.asarray(program.payload.cog_mm, dtype=float), 1.0))[:3]
        cm = ",".join(f"{key} {fixed(v, MM_DECIMALS)}" for key, v in zip("XYZ", cog))
        src.append(f"$LOAD = {{M {fixed(program.payload.mass_kg, 6)},CM {{{cm},A 0,B 0,C 0}},"
                             "J {X 0,Y 0,Z 0}}")
    src.append(f"$ACC.CP = {fixed(program.acceleration_mm_s2 / _MM_PER_M, METRE_DECIMALS)} ; m/s^2")
    src.append(f"; to the start {json.dumps(plan.path[0])}: PTP to its planned axis values")
    src.append(f"PTP {START_NAME}")
    src.append(f"; the trajectory: {len(plan.path) - 1} moves")
    speed = radius = None
    for k, (name, (move_speed, _zone)) in enumerate(zip(plan.path[1:], setup.moves), start=1):
        v = fixed(speed_mm_s(move_speed, EmitError) / _MM_PER_M, METRE_DECIMALS)
        if v != speed:
            src.append(f"$VEL.CP = {v} ; m/s")
            speed = v
        r = fixed(radii[k], MM_DECIMALS)
        if radii[k] > 0 and r != radius:
            src.append(f"$APO.CDIS = {r} ; mm")
            radius = r
        src.append(f"LIN {point_of[name]}{' C_DIS' if radii[k] > 0 else ''}")
    src.append("END")
    return "\n".join(src) + "\n", "\n".join(dat) + "\n"


def _tool0_in_flange(arm) -> np.ndarray:
    """The kinematics' flange (ROS-Industrial ``tool0``) in the controller's flange frame."""
    out = np.eye(4)
    rpy = None if arm is None else arm.fixed_frames.get("tool0_in_flange_rpy_deg")
    if rpy is not None:
        # URDF rpy: fixed-axis roll, pitch, yaw = Rz(yaw) Ry(pitch) Rx(roll)
        out[:3, :3] = Rotation.from_euler("xyz", rpy, degrees=True).as_matrix()
    return out
