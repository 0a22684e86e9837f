"""What every robot program of a plan is built from: frames, joints and per-move settings.

Contract: :func:`program_setup` turns a :class:`~robtest.plan.Plan` into the
numbers an emitter writes, all in millimetres and degrees:

- **Frames.** The plan's positions are in the scene frame. A controller
  writes them in its *world* frame: the arm's base frame (the scene's
  ``base:``, identity without an arm) moved by the catalog's
  ``base_in_base_link_xyz`` (FANUC's world is 330 mm above ``base_link``;
  ABB, KUKA and UR arms: zero). Every emitter assumes the controller's world
  frame is that one (the controllers' default: no base frame configured on
  them). ``poses`` are the waypoints' TCP poses in it (the point's own
  orientation, else ``program.orientation``), ``wobj`` the work object in
  it (``program.wobj``'s frame; a work object given by name alone is the
  scene frame), ``tcp`` the TCP in the flange frame: the arm's ``tool:``
  (the result file's ``arm_setup``), else ``program.tool``'s frame, else the
  flange for ``tool0`` (a tool known by name alone cannot be written).
- **Joints.** ``joints`` ``(n, 6)`` and ``configs`` ``(n, 4)`` when every
  waypoint has them (a plan of a scene with an arm), else None.
- **Moves.** ``moves[k - 1]`` is the ``(speed, zone)`` of move k (arriving
  at waypoint k), from :func:`robtest.scene.program.move_settings`; the
  last move's zone is ``fine``: every program ends at rest.

:func:`blend_radii` clamps corner radii so that neighbouring corners never
overlap; :data:`TARGET_VENDORS` says which arms each target writes programs
for, and :func:`check_arm` refuses the others before any search.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from .. import __version__
from ..arm.catalog import arm_by_name, arm_names
from ..arm.kinematics import pose_matrices
from ..arm.model import Arm, ArmSetup
from ..errors import EmitError
from ..plan import Plan
from ..scene.model import ProgramSpec
from ..scene.program import move_settings
from .numbers import MM_DECIMALS, fixed

__all__ = [
    "ProgramSetup",
    "program_setup",
    "plan_arm_setup",
    "blend_radii",
    "check_arm",
    "check_tool",
    "header_lines",
    "first_problem",
    "TARGET_VENDORS",
    "BLEND_RESOLUTION_MM",
]

#: target name -> the vendor (``Arm.vendor``) whose controllers run its programs.
TARGET_VENDORS = {
    "rapid": "ABB",
    "abb_mpe": "ABB",
    "urscript": "Universal Robots",
    "krl": "KUKA",
    "fanuc": "FANUC",
}

#: Blend radii are rounded down to this, so that two written radii never add up beyond a move.
BLEND_RESOLUTION_MM = 1e-3

_M_TO_MM = 1000.0


@dataclass(frozen=True, eq=False)
class ProgramSetup:
    """The numbers of one program (see the module docstring); arrays in mm, degrees."""

    arm: Arm | None
    world: np.ndarray
    tcp: np.ndarray
    wobj: np.ndarray | None
    poses: np.ndarray
    joints: np.ndarray | None
    configs: np.ndarray | None
    moves: list

    @property
    def positions(self) -> np.ndarray:
        """``(n, 3) float`` TCP positions in the world frame, mm."""
        return self.poses[:, :3, 3]

    def in_wobj(self) -> np.ndarray:
        """``(n, 4, 4)`` TCP poses in the work object's frame (the world frame without one)."""
        if self.wobj is None:
            return self.poses
        return _inverse(self.wobj) @ self.poses


def plan_arm_setup(plan: Plan) -> ArmSetup | None:
    """The arm set-up (base and tool frames) the plan carries, None without one.

    The result file's ``arm_setup`` block holds it (written by plans of
    scenes with an arm); plans without it place the arm at the scene frame
    with the flange as TCP.
    """
    return getattr(plan, "arm_setup", None)


def _plan_arm(plan: Plan) -> Arm | None:
    setup = plan_arm_setup(plan)
    if setup is not None:
        return setup.arm
    if plan.arm is not None and plan.arm in arm_names():
        return arm_by_name(plan.arm)
    return None


def program_setup(plan: Plan) -> ProgramSetup:
    """The frames, joints and move settings of ``plan`` (see the module docstring).

    Raises
    ------
    EmitError
        The plan has no trajectory, or the TCP of its tool is unknown.

    Examples
    --------
    >>> from robtest.plan import Plan, Waypoint
    >>> from robtest.scene.model import FrameSpec, ProgramSpec, SearchSpec
    >>> program = ProgramSpec(wobj="table", wobj_frame=FrameSpec((100.0, 0.0, 0.0)))
    >>> plan = Plan("s", "optimal", 1.0, 1.0, ("a", "b"),
    ...             (Waypoint("a", (0.0, 0.0, 0.0)), Waypoint("b", (100.0, 0.0, 0.0))), program, SearchSpec())
    >>> setup = program_setup(plan)
    >>> setup.in_wobj()[:, :3, 3].tolist(), setup.moves
    ([[-100.0, 0.0, 0.0], [0.0, 0.0, 0.0]], [('v1000', 'fine')])
    """
    if not plan.path:
        raise EmitError(f"plan of {plan.scene!r} has no trajectory (status {plan.status}): no program to write")
    program = plan.program
    setup = plan_arm_setup(plan)
    arm = _plan_arm(plan)
    base = np.eye(4) if setup is None else setup.base.matrix
    world = base @ _world_in_base_link(arm)
    if setup is not None:
        tcp = setup.tool.matrix
    elif program.tool_frame is not None:
        tcp = _frame_matrix(program.tool_frame)
    elif program.tool == "tool0":
        tcp = np.eye(4)
    else:
        raise EmitError(f"program.tool: the TCP of {program.tool!r} is unknown: the plan carries no arm set-up "
                        "and program.tool gives no frame")
    wobj = None
    if program.wobj is not None and program.wobj_frame is None and program.wobj.lower() == "wobj0":
        wobj = np.eye(4)  # ABB's predefined work object: the world frame itself
    elif program.wobj is not None:
        scene_wobj = np.eye(4) if program.wobj_frame is None else _frame_matrix(program.wobj_frame)
        wobj = _inverse(world) @ scene_wobj
    at = np.array([w.at for w in plan.waypoints], dtype=float)
    orientation = np.array([w.orientation or program.orientation for w in plan.waypoints], dtype=float)
    if not np.all(np.isfinite(at)) or not np.all(np.isfinite(orientation)):
        raise EmitError(f"plan of {plan.scene!r}: a waypoint has a non-finite coordinate")
    poses = _inverse(world) @ pose_matrices(at, orientation)
    joints = configs = None
    if all(w.joints is not None for w in plan.waypoints):
        joints = np.array([w.joints for w in plan.waypoints], dtype=float)
    if all(w.config is not None for w in plan.waypoints):
        configs = np.array([w.config for w in plan.waypoints], dtype=int)
    moves = move_settings(program, plan.path)
    if moves:
        moves[-1] = (moves[-1][0], "fine")
    return ProgramSetup(arm=arm, world=world, tcp=tcp, wobj=wobj, poses=poses, joints=joints,
                        configs=configs, moves=moves)


def blend_radii(positions, zones_mm) -> np.ndarray:
    """Corner radii that never overlap: ``(n,) float`` mm for ``(n, 3)`` points.

    Parameters
    ----------
    positions : (n, 3) float
        The points of the path, mm.
    zones_mm : (n,) float
        The radius asked for at each point.

    Returns
    -------
    (n,) float
        0 at the first and the last point; elsewhere the asked radius, at
        most half of each neighbouring move, rounded down to
        :data:`BLEND_RESOLUTION_MM`, so that the radii at both ends of a move
        add up to at most its length.

    Examples
    --------
    >>> blend_radii([[0, 0, 0], [10, 0, 0], [13, 0, 0], [100, 0, 0]], [5, 5, 5, 5]).tolist()
    [0.0, 1.5, 1.5, 0.0]
    """
    p = np.asarray(positions, dtype=float).reshape(-1, 3)
    asked = np.asarray(zones_mm, dtype=float).reshape(-1)
    out = np.zeros(len(p))
    if len(p) < 3:
        return out
    lengths = np.linalg.norm(np.diff(p, axis=0), axis=1)
    half = np.minimum(lengths[:-1], lengths[1:]) / 2.0
    inner = np.minimum(asked[1:-1], half)
    out[1:-1] = np.floor(inner / BLEND_RESOLUTION_MM + 1e-9) * BLEND_RESOLUTION_MM
    # the floor of a rounded quotient may still land a hair above half a move
    out[1:-1] = np.where(out[1:-1] > half, np.floor(half / BLEND_RESOLUTION_MM) * BLEND_RESOLUTION_MM, out[1:-1])
    return np.maximum(out, 0.0)


def check_arm(target: str, arm: ArmSetup | None, needs_joints: str | None = None) -> list[tuple[tuple, str]]:
    """Problems of writing ``target`` for the scene's arm: another vendor's arm, or no arm when needed.

    ``needs_joints`` says why the target cannot do without an arm (None: it can).
    """
    vendor = TARGET_VENDORS[target]
    if arm is None:
        if needs_joints is None:
            return []
        return [(("arm",), f"target {target} needs the scene's arm: {needs_joints}")]
    if arm.arm.vendor and arm.arm.vendor != vendor:
        return [(("arm",), f"target {target} writes {vendor} programs; {arm.arm.name} is made by "
                           f"{arm.arm.vendor}")]
    return []


def check_tool(program: ProgramSpec, arm: ArmSetup | None) -> list[tuple[tuple, str]]:
    """Problems of declaring the program's tool: its TCP must be known, and given once."""
    if arm is not None and program.tool_frame is not None:
        return [(("program", "tool"), "the scene's tool: section already gives the TCP; give only the "
                                      "tool's name here")]
    if arm is not None and program.tool == "tool0" and not _is_identity(arm.tool.matrix):
        return [(("program", "tool"), "tool0 is the flange, but the scene's tool: moves the TCP; name the "
                                      "tool (program.tool: NAME)")]
    if arm is None and program.tool_frame is None and program.tool != "tool0":
        return [(("program", "tool"), f"the TCP of {program.tool!r} is unknown: give its frame "
                                      "(program.tool: {name, at, orientation}, in the flange frame), or "
                                      "use an arm's tool: section")]
    return []


def header_lines(plan: Plan) -> list[str]:
    """Comment lines every program starts with: generator, scene, result (no date)."""
    cost = "none" if plan.cost is None else fixed(plan.cost, MM_DECIMALS)
    bound = "none" if plan.bound is None else fixed(plan.bound, MM_DECIMALS)
    arm = f", arm {plan.arm}" if plan.arm is not None else ""
    return [
        f"Generated by robtest {__version__} from scene {json.dumps(plan.scene)}{arm}",
        f"status {plan.status}, cost {cost}, bound {bound}, {len(plan.path) - 1} moves over "
        f"{len(set(plan.path))} points",
    ]


def setting_problems(settings, convert) -> list[tuple[tuple, str]]:
    """The settings ``(path, value)`` that ``convert(value, EmitError)`` refuses, with its reason."""
    problems = []
    for path, value in settings:
        try:
            convert(value, EmitError)
        except EmitError as exc:
            problems.append((path, str(exc).split(": ", 1)[-1]))
    return problems


def first_problem(problems: list[tuple[tuple, str]]) -> None:
    """Raise the first of ``problems`` as an :class:`EmitError` (``path: message``)."""
    if problems:
        path, message = problems[0]
        raise EmitError(f"{'.'.join(str(p) for p in path)}: {message}")


def _world_in_base_link(arm: Arm | None) -> np.ndarray:
    out = np.eye(4)
    if arm is not None:
        offset = arm.fixed_frames.get("base_in_base_link_xyz")
        if offset is not None:
            out[:3, 3] = np.asarray(offset, dtype=float) * _M_TO_MM
    return out


def _frame_matrix(frame) -> np.ndarray:
    return pose_matrices([frame.at], [frame.orientation])[0]


def _is_identity(matrix: np.ndarray) -> bool:
    return bool(np.allclose(matrix, np.eye(4), atol=1e-12, rtol=0))


def _inverse(t: np.ndarray) -> np.ndarray:
    t = np.asarray(t, dtype=float)
    out = np.zeros_like(t)
    rt = np.swapaxes(t[..., :3, :3], -1, -2)
    out[..., :3, :3] = rt
    out[..., :3, 3] = -(rt @ t[..., :3, 3:4])[..., 0]
    out[..., 3, 3] = 1.0
    return out

