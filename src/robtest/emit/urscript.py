"""Universal Robots URScript: a plan as one program the controller runs as sent to its script port.

Contract: :func:`emit_urscript` writes ``def <program.module>():`` on the
first line (a program sent to the controller's primary or secondary port
must start with it: nothing, not even a comment, before), then comments
(generator, scene, result, units), ``set_tcp(p[...])`` (the TCP in the
flange frame: the arm's ``tool:`` or ``program.tool``'s frame, zero for
``tool0``), ``set_payload(m, [cx, cy, cz])`` when ``program.payload`` is
given, a ``movej`` to the start (to its planned joints in radians when the
plan has joints, else to its pose, which the controller's own inverse
kinematics turns into joints: said so in a comment), one ``movel(p[x, y, z,
rx, ry, rz], a=..., v=..., r=...)`` per move, and ``end``; no ``speedl`` or
other velocity command. URScript is SI: positions in metres (6 decimals, a
micrometre), orientations as axis-angle rotation vectors in radians
(converted here from the quaternions, angle in [0, pi], 7 decimals), ``v``
each move's TCP speed in m/s (``program.speed`` and ``program.moves``;
``vmax`` has no value and is refused), ``a`` the TCP acceleration in m/s^2
from ``program.acceleration``, and ``r`` the blend radius in metres from
the move's zone, clamped so that neighbouring blends never overlap (at most
half of the shorter neighbouring move, :func:`~.common.blend_radii`) and 0
at the start and the last point, where the program stops. Poses are in the
robot's base frame (the controller's world frame; a work object only
changes how RAPID writes the same poses).
"""

from __future__ import annotations

import json
import math
import re

import numpy as np

from ..arm.kinematics import poses_from_matrices
from ..arm.model import ArmSetup
from ..errors import EmitError
from ..plan import Plan
from ..scene.model import ProgramSpec
from ..scene.program import setting_paths, speed_mm_s, zone_radius_mm
from .common import (blend_radii, check_arm, check_tool, first_problem, header_lines, plan_arm_setup, program_setup,
                     setting_problems)
from .numbers import METRE_DECIMALS, MM_DECIMALS, RADIAN_DECIMALS, fixed

__all__ = ["emit_urscript", "check_program", "rotation_vector_from_quaternion", "START_JOINT_SPEED"]

_MM_PER_M = 1000.0
_IDENTIFIER = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z")
#: Words URScript's parser keeps for itself: a program may not be called so.
_KEYWORDS = frozenset(
    "and break continue def elif else end False for global halt if local not or pass "
    "return run sec thread True while xor".split()
)
#: What the program calls: a program of that name would call itself.
_CALLED = frozenset(("movel", "movej", "p", "set_tcp", "set_payload"))

#: ``movej`` to the start: joint acceleration (rad/s^2) and speed (rad/s), URScript's own defaults.
START_JOINT_ACCELERATION, START_JOINT_SPEED = 1.4, 1.05

_INDENT = "  "


def rotation_vector_from_quaternion(quaternion) -> np.ndarray:
    """Axis-angle rotation vector of a unit quaternion.

    Parameters
    ----------
    quaternion : (4,) float
        ``(w, x, y, z)``, scalar first; normalised here.

    Returns
    -------
    (3,) float
        ``axis * angle`` in radians with ``angle`` in [0, pi] (``q`` and
        ``-q`` give the same vector, except at exactly pi where either axis
        direction is the same rotation).

    Raises
    ------
    EmitError
        The quaternion has zero or non-finite norm.

    Examples
    --------
    >>> [fixed(c, 6) for c in rotation_vector_from_quaternion([0, 1, 0, 0])]
    ['3.141593', '0', '0']
    """
    q = np.asarray(quaternion, dtype=float)
    norm = float(np.linalg.norm(q))
    if q.shape != (4,) or not math.isfinite(norm) or norm == 0.0:
        raise EmitError(f"orientation {list(np.ravel(q))}: not a unit quaternion (w, x, y, z)")
    q = q / norm
    if q[0] < 0:
        q = -q  # same rotation; keeps the angle in [0, pi]
    w, v = q[0], q[1:]
    sin_half = float(np.linalg.norm(v))
    if sin_half == 0.0:
        return np.zeros(3)
    angle = 2.0 * math.atan2(sin_half, w)
    return v / sin_half * angle


def check_program(program: ProgramSpec, arm: ArmSetup | None = None) -> list[tuple[tuple, str]]:
    """What of ``program`` (and the scene's ``arm``) URScript cannot write, as ``(path, message)`` pairs.

    Examples
    --------
    >>> check_program(ProgramSpec(module="def", speed="vmax"))  # doctest: +NORMALIZE_WHITESPACE
    [(('program', 'module'), "'def' is not a URScript name (a letter, then letters, digits or _,
      not a keyword)"), (('program', 'speed'), 'vmax depends on the robot and has no value in mm/s;
      give the speed as a number of mm/s or a speeddata name v5 ... v7000')]
    """
    problems = []
    name = program.module
    if not (isinstance(name, str) and _IDENTIFIER.match(name) and name not in _KEYWORDS):
        problems.append((("program", "module"),
                         f"{name!r} is not a URScript name (a letter, then letters, digits or _, not a keyword)"))
    elif name in _CALLED:
        problems.append((("program", "module"), f"{name!r} is a name the program calls; choose another"))
    speeds, zones = setting_paths(program)
    problems += setting_problems(speeds, speed_mm_s) + setting_problems(zones, zone_radius_mm)
    acceleration = program.acceleration_mm_s2
    if not (isinstance(acceleration, (int, float)) and math.isfinite(acceleration) and acceleration > 0):
        problems.append((("program", "acceleration"), f"must be > 0 mm/s^2, got {acceleration!r}"))
    problems += check_tool(program, arm)
    problems += check_arm("urscript", arm)
    return problems


def emit_urscript(plan: Plan) -> str:
    """The URScript program of ``plan``.

    Parameters
    ----------
    plan : Plan
        A plan with a non-empty path.

    Returns
    -------
    str
        The program's text, lines ending in ``\\n``, ``def`` on the first.

    Raises
    ------
    EmitError
        No trajectory, or a setting :func:`check_program` refuses.
    """
    setup = program_setup(plan)
    program = plan.program
    first_problem(check_program(program, plan_arm_setup(plan)))
    acceleration = float(program.acceleration_mm_s2)
    a = fixed(acceleration / _MM_PER_M, METRE_DECIMALS)
    zones = [0.0] + [zone_radius_mm(zone, EmitError) for _, zone in setup.moves]
    radii = blend_radii(setup.positions, zones)

    lines = [f"def {program.module}():"]
    lines += [_INDENT + "# " + text for text in header_lines(plan)]
    lines.append(_INDENT + f"# speed {_speed_text(program.speed)}, zone {program.zone}, acceleration "
                           f"{fixed(acceleration, MM_DECIMALS)} mm/s^2; poses in the base frame, metres and radians")
    lines.append(_INDENT + f"set_tcp({_pose(setup.tcp)})")
    if program.payload is not None:
        cog = ", ".join(fixed(c / _MM_PER_M, METRE_DECIMALS) for c in program.payload.cog_mm)
        lines.append(_INDENT + f"set_payload({fixed(program.payload.mass_kg, 6)}, [{cog}])")
    start = json.dumps(plan.path[0])
    joint_move = f"a={fixed(START_JOINT_ACCELERATION, 3)}, v={fixed(START_JOINT_SPEED, 3)}"
    if setup.joints is not None:
        q = ", ".join(fixed(math.radians(v), RADIAN_DECIMALS) for v in setup.joints[0])
        lines.append(_INDENT + f"# to the start {start}: a joint move to its planned joints")
        lines.append(_INDENT + f"movej([{q}], {joint_move})")
    else:
        lines.append(_INDENT + f"# to the start {start}: a joint move to its pose (the controller chooses the joints: "
                               "none were planned)")
        lines.append(_INDENT + f"movej({_pose(setup.poses[0])}, {joint_move})")
    poses = _poses(setup.poses)
    for k, (name, (speed, _zone)) in enumerate(zip(plan.path[1:], setup.moves), start=1):
        v = fixed(speed_mm_s(speed, EmitError) / _MM_PER_M, METRE_DECIMALS)
        r = fixed(radii[k] / _MM_PER_M, METRE_DECIMALS)
        lines.append(_INDENT + f"movel({poses[k]}, a={a}, v={v}, r={r})  # {k}: {json.dumps(name)}")
    lines.append("end")
    return "\n".join(lines) + "\n"


def _pose(matrix: np.ndarray) -> str:
    """``p[x, y, z, rx, ry, rz]`` (m, rad) of a ``(4, 4)`` frame in mm."""
    return _poses(matrix[None])[0]


def _poses(matrices: np.ndarray) -> list[str]:
    """``p[x, y, z, rx, ry, rz]`` (m, rad) of ``(n, 4, 4)`` frames in mm."""
    at, q = poses_from_matrices(matrices)
    return ["p[" + ", ".join([fixed(c / _MM_PER_M, METRE_DECIMALS) for c in position]
                             + [fixed(c, RADIAN_DECIMALS) for c in rotation_vector_from_quaternion(quaternion)]) + "]"
            for position, quaternion in zip(at, q)]


def _speed_text(speed) -> str:
    mm_s = fixed(speed_mm_s(speed, EmitError), MM_DECIMALS)
    return f"{mm_s} mm/s ({speed})" if isinstance(speed, str) else f"{mm_s} mm/s"
