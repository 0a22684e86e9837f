"""The joint path of a trajectory, checked again with the arm alone.

Contract: :func:`check_joint_path` takes an arm set-up, the TCP poses of a
trajectory's waypoints and the joints the plan gives each of them, and
decides every move again with the proof (:func:`~robtest.arm.moves.decide_moves`),
knowing nothing of the graph the plan came from: each waypoint's joints must
place the TCP at its pose (FK), each move must be followed on the branch
slot of its first joints (computed from the joints' geometry) within the
limits by the margin from exactly those joints (their winding included), and
end exactly at the next waypoint's joints. A move and its reverse follow the
same joint path, so a move is accepted when the proof accepts that path
decided from either end (a proof from one end holds for both; only a case
within the proof's resolution can be decided from one end and not from the
other). The first move that fails is reported with why
(:class:`~robtest.errors.PathError`).
"""

from __future__ import annotations

import numpy as np

from ..errors import PathError
from .configurations import SAME_NODE_DEG
from .kinematics import ArmKinematics
from .model import ArmSetup
from .moves import OK, decide_moves, reason_text, winding_limits

__all__ = ["check_joint_path", "POSE_TOLERANCE_MM"]

#: How far (mm, and mm at 1 m for the orientation) a waypoint's joints may place the TCP from its pose.
POSE_TOLERANCE_MM = 1e-4


def check_joint_path(setup: ArmSetup, tcp, joints, speed_mm_s: float, speed_deg_s: float,
                     names=None) -> None:
    """Raise PathError at the first waypoint or move the arm does not follow as the plan says.

    Parameters
    ----------
    setup : ArmSetup
    tcp : (p, 4, 4) float
        The waypoints' TCP poses in the scene frame, mm.
    joints : (p, 6) float
        The plan's joints at each waypoint, deg (winding included).
    speed_mm_s, speed_deg_s : float
        The programmed TCP and orientation speeds.
    names : sequence of str, optional
        The waypoints' names, for messages.

    Raises
    ------
    PathError

    Examples
    --------
    >>> from robtest.arm.catalog import arm_by_name
    >>> from robtest.arm.kinematics import pose_matrices
    >>> setup = ArmSetup(arm_by_name("abb_irb2400"))
    >>> kin = ArmKinematics.of(setup)
    >>> tcp = pose_matrices([[900, -300, 600], [900, 300, 600]], [[0, 1, 0, 0]] * 2)
    >>> q = kin.solve(tcp)[:, 0]  # wrapped into (-180, 180]
    >>> q[:, 5].round(2).tolist()
    [161.57, -161.57]
    >>> check_joint_path(setup, tcp, q, 200, 500)  # axis 6 turns +36.87 degrees, not -323.13
    Traceback (most recent call last):
    ...
    robtest.errors.PathError: move 0 (waypoint 0 -> waypoint 1): ends at joint 6 = 198.43 deg, not at the next waypoint's -161.57
    >>> check_joint_path(setup, tcp, q + [[0] * 6, [0, 0, 0, 0, 0, 360]], 200, 500)
    """
    kin = ArmKinematics.of(setup)
    arm, margins = setup.arm, setup.margins
    tcp = np.asarray(tcp, dtype=float).reshape(-1, 4, 4)
    joints = np.asarray(joints, dtype=float).reshape(-1, 6)
    names = list(names) if names is not None else [f"waypoint {k}" for k in range(len(tcp))]
    if len(joints) != len(tcp):
        raise PathError(f"{len(joints)} joint vectors for {len(tcp)} waypoints")
    reached = kin.tcp(joints)
    off = np.max(np.abs(reached[:, :3, 3] - tcp[:, :3, 3]), axis=1)
    off = np.maximum(off, 1000.0 * np.max(np.abs(reached[:, :3, :3] - tcp[:, :3, :3]), axis=(1, 2)))
    for k in np.flatnonzero(off > POSE_TOLERANCE_MM):
        raise PathError(f"waypoint {names[k]!r}: its joints place the TCP {off[k]:.3g} mm from its pose")
    lo, hi = arm.lower_deg + margins.joint_deg, arm.upper_deg - margins.joint_deg
    for k in np.flatnonzero(np.any((joints < lo) | (joints > hi), axis=1)):
        j = int(np.argmax((joints[k] < lo) | (joints[k] > hi)))
        raise PathError(f"waypoint {names[k]!r}: joint {j + 1} = {joints[k, j]:.2f} deg is not within its "
                        f"limits by the margin [{lo[j]:g}, {hi[j]:g}]")
    if len(tcp) < 2:
        return
    slots = kin.slots(joints)
    moves = np.arange(len(tcp) - 1)
    ahead = decide_moves(kin, tcp[:-1], tcp[1:], margins, speed_mm_s, speed_deg_s, slow_down=setup.slow_down)
    failures = [_failure(ahead, moves, slots, joints, arm, margins, False)]
    if any(f is not None for f in failures[0]):
        back = decide_moves(kin, tcp[1:], tcp[:-1], margins, speed_mm_s, speed_deg_s, slow_down=setup.slow_down)
        failures.append(_failure(back, moves, slots, joints, arm, margins, True))
    for k in moves:
        if all(f[k] is not None for f in failures):
            raise PathError(f"move {k} ({names[k]} -> {names[k + 1]}): {failures[0][k]}")


def _failure(results, moves, slots, joints, arm, margins, reverse: bool) -> list[str | None]:
    """Why each move ``k`` (waypoint k to k + 1) is not followed as the joints say (None: it is).

    ``results`` decided the moves from waypoint k (``reverse`` False) or from
    waypoint k + 1 (True: the same path, followed from its end).
    """
    s = slots[:-1]
    inside, end = winding_limits(results, moves, s, joints[:-1], arm.lower_deg, arm.upper_deg,
                                 margins.joint_deg, reverse=np.full(len(moves), reverse))
    out = []
    for k in moves:
        if slots[k + 1] != s[k]:
            out.append(f"changes the branch (slot {s[k]} to {slots[k + 1]}): no MoveL does")
        elif not results.followed[k, s[k]]:
            status = results.status[k, s[k]]
            why = reason_text(status, results.joint[k, s[k]]) if status != OK else "not followed"
            out.append(f"blocked on its branch: {why}")
        elif not inside[k].all():
            out.append(f"from its joints, joint {int(np.argmin(inside[k])) + 1} leaves its limits by the margin")
        elif np.abs(end[k] - joints[k + 1]).max() >= SAME_NODE_DEG:
            j = int(np.argmax(np.abs(end[k] - joints[k + 1])))
            out.append(f"ends at joint {j + 1} = {end[k, j]:.2f} deg, not at the next waypoint's "
                       f"{joints[k + 1, j]:.2f}")
        else:
            out.append(None)
    return out
