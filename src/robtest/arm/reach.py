"""Which targets an arm can reach, and why not.

Contract: :func:`branch_reasons` gives, for TCP poses in the scene frame and
each branch slot, the first reason that slot's solution is unusable (None
when usable): ``"out of reach"`` (the slot has no solution), ``"beyond joint
N limit"`` (no winding of joint N within its limits by the joint margin),
``"within the shoulder/elbow/wrist singularity margin"``. A target is
reachable when one slot is usable; :func:`unreachable_message` words why
not, as a scene loader reports it.

Singularity measures: OPW arms as in :mod:`.moves` (wrist centre to the
axis-1 line; elbow bend from stretched and folded; OPW axis 5 from 0 and
180). DH arms (UR5e): the wrist point's reach in the arm plane (UR's
shoulder singularity is where it is zero), axis 3 from 0 and 180, axis 5
from 0 and 180.
"""

from __future__ import annotations

from collections import Counter

import numpy as np

from .kinematics import BRANCHES, ArmKinematics, branch_bits
from .model import Margins
from .moves import canonical_start

__all__ = ["branch_reasons", "unreachable_message", "singularity_measures"]

OUT_OF_REACH = "out of reach"


def singularity_measures(kin: ArmKinematics, flange: np.ndarray, joints: np.ndarray):
    """``(shoulder_mm, elbow_deg, wrist_deg)`` ``(n, 8)`` of flange poses ``(n, 4, 4)`` and their IK ``(n, 8, 6)``."""
    arm = kin.arm
    if arm.opw is not None:
        p = arm.opw
        centre = kin.wrist_centres(flange)
        r = np.hypot(centre[:, 0], centre[:, 1]) - abs(p.b)
        back = branch_bits(np.arange(BRANCHES))[1].astype(bool)
        x = np.where(back, np.sqrt(np.maximum(r**2 + 2 * abs(p.b) * r, 0))[:, None] + p.a1,
                     np.sqrt(np.maximum(r**2 + 2 * abs(p.b) * r, 0))[:, None] - p.a1)
        s = np.hypot(x, (centre[:, 2] - p.c1)[:, None])
        k = np.hypot(p.a2, p.c3)
        with np.errstate(invalid="ignore"):
            bend = np.degrees(np.arccos(np.clip((s**2 - p.c2**2 - k**2) / (2 * p.c2 * k), -1, 1)))
        elbow = np.minimum(bend, 180 - bend)
        shoulder = np.broadcast_to(r[:, None], elbow.shape)
        raw5 = arm.sign_corrections[4] * joints[..., 4] - arm.offsets_deg[4]
    else:
        wrist_point = flange[:, :3, 3] - arm.dh.d[5] * flange[:, :3, 2]
        t1 = np.radians(joints[..., 0])
        shoulder = np.abs(wrist_point[:, None, 0] * np.cos(t1) + wrist_point[:, None, 1] * np.sin(t1))
        q3 = np.abs((joints[..., 2] + 180) % 360 - 180)
        elbow = np.minimum(q3, 180 - q3)
        raw5 = joints[..., 4]
    a5 = np.abs((raw5 + 180) % 360 - 180)
    wrist = np.minimum(a5, 180 - a5)
    return shoulder, elbow, wrist


def branch_reasons(kin: ArmKinematics, tcp, margins: Margins) -> list[list[str | None]]:
    """Per pose and slot, why that solution is unusable (None when it is usable).

    Parameters
    ----------
    kin : ArmKinematics
    tcp : (n, 4, 4) float
        TCP poses in the scene frame.
    margins : Margins

    Returns
    -------
    list of n lists of 8

    Examples
    --------
    >>> from robtest.arm.catalog import arm_by_name
    >>> from robtest.arm.kinematics import pose_matrices
    >>> kin = ArmKinematics(arm_by_name("abb_irb2400"))
    >>> reasons = branch_reasons(kin, pose_matrices([[900, 0, 600], [3000, 0, 600]], [[0, 1, 0, 0]] * 2), Margins())
    >>> reasons[0][0], reasons[1][0]
    (None, 'out of reach')
    """
    tcp = np.asarray(tcp, dtype=float).reshape(-1, 4, 4)
    flange = kin.flange_from_tcp(tcp)
    joints = kin.solve_flange(flange)
    arm = kin.arm
    shoulder, elbow, wrist = singularity_measures(kin, flange, joints)
    inside = ~np.isnan(canonical_start(joints, arm.lower_deg, arm.upper_deg, margins.joint_deg))
    exists = ~np.isnan(joints[..., 0])
    out = []
    for i in range(len(tcp)):
        row = []
        for s in range(BRANCHES):
            if not exists[i, s]:
                row.append(OUT_OF_REACH)
            elif not inside[i, s].all():
                row.append(f"beyond joint {int(np.argmin(inside[i, s])) + 1} limit")
            elif shoulder[i, s] < margins.shoulder_mm:
                row.append("within the shoulder singularity margin")
            elif elbow[i, s] < margins.elbow_deg:
                row.append("within the elbow singularity margin")
            elif wrist[i, s] < margins.wrist_deg:
                row.append("within the wrist singularity margin")
            else:
                row.append(None)
        out.append(row)
    return out


def unreachable_message(reasons: list[str | None]) -> str | None:
    """Why no slot of one target is usable (None when one is).

    Examples
    --------
    >>> unreachable_message(["out of reach"] * 4 + ["beyond joint 5 limit"] * 4)
    'all 4 solutions beyond joint 5 limit'
    >>> unreachable_message(["out of reach"] * 8)
    'out of reach'
    >>> unreachable_message(["out of reach"] * 2 + ["beyond joint 3 limit"] * 4
    ...                     + ["within the wrist singularity margin"] * 2)
    '4 solutions beyond joint 3 limit, 2 solutions within the wrist singularity margin'
    """
    if any(r is None for r in reasons):
        return None
    found = [r for r in reasons if r != OUT_OF_REACH]
    if not found:
        return OUT_OF_REACH
    counts = Counter(found)
    if len(counts) == 1:
        return f"all {len(found)} solutions {found[0]}"
    return ", ".join(f"{n} solution{'s' if n > 1 else ''} {why}" for why, n in counts.most_common())
