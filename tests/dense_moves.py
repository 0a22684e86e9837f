"""Dense sampling of a MoveL with an independent IK (py-ikgeo-kinematics), for the tests.

The reference the proof is checked against: poses by scipy's Slerp, IK-Geo
solutions (another algorithm than py-opw-kinematics), the branch followed by
continuity (the nearest solution to the previous sample, not by slot), and
every condition measured from the joints and the flange pose directly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from py_ikgeo_kinematics import KinematicModel as GeoModel
from py_ikgeo_kinematics import Robot as GeoRobot
from scipy.spatial.transform import RigidTransform, Rotation, Slerp


@dataclass
class Dense:
    joints: np.ndarray  # (n, 6) the followed path, unwrapped, deg
    limit: float  # least slack to the limits (with the margin), deg
    shoulder: float  # least wrist-centre distance to axis 1 minus the margin, mm
    elbow: float  # least elbow bend from stretched/folded minus the margin, deg
    wrist: float  # least |q5| from 0/180 minus the margin, deg
    rate: float  # largest joint rate over its limit (finite differences)
    jump: float  # largest joint step between samples, deg
    lost: bool  # the branch could not be followed (no solution near the last one)


def ikgeo_robot(arm):
    p = arm.opw
    model = GeoModel.from_opw(a1=p.a1, a2=p.a2, b=p.b, c1=p.c1, c2=p.c2, c3=p.c3, c4=p.c4,
                              offsets=tuple(arm.offsets_deg),
                              flip_axes=tuple(bool(s < 0) for s in arm.sign_corrections))
    return GeoRobot(model, degrees=True)


def follow(kin, start_tcp, end_tcp, q_start, margins, v_tcp, v_ori, n=3000, robot=None):
    """Follow the move from joints ``q_start`` densely; every measure along it."""
    arm = kin.arm
    robot = robot or ikgeo_robot(arm)
    base_inv = np.linalg.inv(kin.base)
    a, b = base_inv @ start_tcp, base_inv @ end_tcp
    t = np.linspace(0.0, 1.0, n)
    rot = Slerp([0, 1], Rotation.from_matrix(np.stack([a[:3, :3], b[:3, :3]])))(t)
    tcp = np.zeros((n, 4, 4))
    tcp[:, :3, :3] = rot.as_matrix()
    tcp[:, :3, 3] = a[:3, 3] + t[:, None] * (b[:3, 3] - a[:3, 3])
    tcp[:, 3, 3] = 1
    flange = tcp @ np.linalg.inv(kin.tool)
    sols = np.asarray(robot.reach(RigidTransform.from_matrix(flange)).joints)  # (n, 16, 6)
    path = np.zeros((n, 6))
    prev = np.asarray(q_start, dtype=float)
    lost = False
    jump = 0.0
    for i in range(n):
        cand = sols[i][~np.isnan(sols[i, :, 0])]
        if len(cand) == 0:
            lost = True
            path[i:] = np.nan
            break
        cand = prev + (cand - prev + 180.0) % 360.0 - 180.0  # each joint's winding nearest prev
        d = np.max(np.abs(cand - prev), axis=1)
        k = int(np.argmin(d))
        if i > 0:
            jump = max(jump, float(d[k]))
        prev = cand[k]
        path[i] = prev
    if lost:
        return Dense(path, -np.inf, -np.inf, -np.inf, -np.inf, np.inf, np.inf, True)
    p = arm.opw
    raw = np.radians(arm.sign_corrections * path - arm.offsets_deg)
    bend = np.abs(np.degrees((raw[:, 2] + np.arctan2(p.a2, p.c3) + np.pi) % (2 * np.pi) - np.pi))
    elbow = np.minimum(bend, 180 - bend) - margins.elbow_deg
    q5 = np.abs(np.degrees((raw[:, 4] + np.pi) % (2 * np.pi) - np.pi))
    wrist = np.minimum(q5, 180 - q5) - margins.wrist_deg
    centre = flange[:, :3, 3] - p.c4 * flange[:, :3, 2]
    shoulder = np.hypot(centre[:, 0], centre[:, 1]) - margins.shoulder_mm
    slack = np.minimum(path - (arm.lower_deg + margins.joint_deg), (arm.upper_deg - margins.joint_deg) - path)
    length = np.linalg.norm(b[:3, 3] - a[:3, 3])
    angle = np.degrees((Rotation.from_matrix(a[:3, :3]).inv() * Rotation.from_matrix(b[:3, :3])).magnitude())
    duration = max(length / v_tcp, angle / v_ori)
    rates = np.abs(np.diff(path, axis=0)) / (duration / (n - 1)) if duration > 0 else np.zeros((n - 1, 6))
    return Dense(path, float(slack.min()), float(shoulder.min()), float(elbow.min()), float(wrist.min()),
                 float((rates / arm.max_speed_dps).max()), jump, False)
