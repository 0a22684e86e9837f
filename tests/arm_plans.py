"""Plans made with an arm, for the tests: waypoints with the arm's joints and confdata.

Until the planner fills them, a plan with an arm is built here as the planner
does: every move decided by the arm package's certified MoveL check on one
branch, the joints at each point the start's plus the moves' changes (the
continuous joint path, windings included), the confdata of those joints.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from robtest.arm.catalog import arm_by_name
from robtest.arm.kinematics import ArmKinematics, pose_matrices
from robtest.arm.model import ArmSetup, Margins
from robtest.arm.moves import decide_moves
from robtest.plan import Plan, Waypoint
from robtest.scene.model import ProgramSpec, SearchSpec

#: The tool pointing down (the program's default orientation).
DOWN = (0.0, 1.0, 0.0, 0.0)


class NotFollowable(Exception):
    """The moves asked for are blocked on the branch asked for."""


def arm_plan(arm: str, points, orientations=None, speed="v1000", zone="fine", slot=None,
             acceleration=2000.0, setup: ArmSetup | None = None, name="arm cell") -> Plan:
    """A plan through ``points`` ``(m, 3)`` mm with ``arm`` on one branch.

    ``orientations`` ``(m, 4)`` (default: tool down); ``slot`` the branch
    (default: the first on which every move is followed: reachable, away
    from singularities and within the joint limits; a move that needs a joint
    faster than its limit at the programmed speed is kept, the arm slows it
    down). Raises NotFollowable when no branch (or not the one asked for)
    follows every move.
    """
    setup = setup or ArmSetup(arm_by_name(arm))
    kin = ArmKinematics.of(setup)
    points = np.asarray(points, dtype=float)
    if orientations is None:
        orientations = np.tile(DOWN, (len(points), 1))
    orientations = np.asarray(orientations, dtype=float)
    tcp = pose_matrices(points, orientations)
    # Decided at a crawl: a move too fast for a joint at the programmed speed is one the arm
    # slows down, kept; the path (and so each joint's change) does not depend on the speed.
    results = decide_moves(kin, tcp[:-1], tcp[1:], Margins(), 1.0, 1.0)
    accepted = np.all(results.ok & results.followed, axis=0)
    slots = [slot] if slot is not None else list(range(accepted.size))
    for s in slots:
        if not accepted[s]:
            continue
        joints = [results.start[0, s]]
        for k in range(len(points) - 1):
            joints.append(joints[-1] + results.change[k, s])
        joints = np.array(joints)
        if np.any(joints < setup.arm.lower_deg) or np.any(joints > setup.arm.upper_deg):
            continue
        config = kin.confdata(joints)
        waypoints = tuple(
            Waypoint(f"p{i}", tuple(float(c) for c in p), tuple(float(c) for c in o),
                     tuple(float(c) for c in q), tuple(int(c) for c in cf))
            for i, (p, o, q, cf) in enumerate(zip(points, orientations, joints, config)))
        return Plan(name, "feasible", None, None, tuple(w.name for w in waypoints), waypoints,
                    ProgramSpec(speed=speed,
                                zone=zone, acceleration_mm_s2=acceleration),
                    SearchSpec(), arm=setup.arm.name)
    raise NotFollowable(f"no branch of {arm} follows every move")


def tilted(count: int, degrees: float, seed: int) -> np.ndarray:
    """``(count, 4)`` tool-down orientations tilted by up to ``degrees`` about random axes."""
    rng = np.random.default_rng(seed)
    axes = rng.normal(size=(count, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    turns = Rotation.from_rotvec(axes * np.radians(rng.uniform(0, degrees, (count, 1))))
    down = Rotation.from_quat(DOWN, scalar_first=True)
    return (turns * down).as_quat(scalar_first=True)


#: A small IRB 2400 cell (tool down) whose moves are all on one branch.
SMALL_CELL = np.array([[900, -400, 600], [900, 400, 600], [1100, 0, 900], [800, -300, 500]],
                      dtype=float)


def arm_plan_file(folder, points=SMALL_CELL, arm="abb_irb2400", **options) -> str:
    """:func:`arm_plan` written as a result file ``plan.json`` in ``folder``; its path."""
    from robtest.io import json_text

    plan = arm_plan(arm, points, **options)
    path = folder / "plan.json"
    path.write_text(json_text(plan.to_dict(deterministic=True)), encoding="utf-8")
    return str(path)
