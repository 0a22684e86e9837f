"""An independent forward kinematics of the link segments, for the tests.

Written here from the OPW parameters as Brandstoetter, Angerer and Hofbaur
(2014) give them: the wrist centre from the planar two-link solution, the
wrist's orientation ``Rz(t1) Ry(t2 + t3) Rz(t4) Ry(t5) Rz(t6)``, with no
code of robtest or py-opw-kinematics.
"""

from __future__ import annotations

import numpy as np


def _rz(t):
    c, s = np.cos(t), np.sin(t)
    z, o = np.zeros_like(t), np.ones_like(t)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2)


def _ry(t):
    c, s = np.cos(t), np.sin(t)
    z, o = np.zeros_like(t), np.ones_like(t)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2)


def link_points(arm, joints, tool_at=np.zeros(3), base=np.eye(4)):
    """``(n, 8, 3)``: floor, shoulder top, O2, O3, E, C, F, TCP for joints ``(n, 6)`` deg (b = 0)."""
    p = arm.opw
    q = np.atleast_2d(np.asarray(joints, dtype=float))
    t = np.radians(arm.sign_corrections * q - arm.offsets_deg)
    r1 = _rz(t[:, 0])
    x1, z = r1[:, :, 0], np.array([0.0, 0.0, 1.0])
    top = np.broadcast_to(np.array([0.0, 0.0, p.c1]), (len(q), 3))
    o2 = top + p.a1 * x1
    o3 = o2 + p.c2 * (np.sin(t[:, 1])[:, None] * x1 + np.cos(t[:, 1])[:, None] * z)
    psi = np.arctan2(p.a2, p.c3)
    k = np.hypot(p.a2, p.c3)
    t23 = t[:, 1] + t[:, 2]
    c = o3 + k * (np.sin(t23 + psi)[:, None] * x1 + np.cos(t23 + psi)[:, None] * z)
    r0c = r1 @ _ry(t23)
    e = c - p.c3 * r0c[:, :, 2]
    r = r0c @ _rz(t[:, 3]) @ _ry(t[:, 4]) @ _rz(t[:, 5])
    f = c + p.c4 * r[:, :, 2]
    tcp = f + r @ tool_at
    pts = np.stack([np.zeros((len(q), 3)), top, o2, o3, e, c, f, tcp], axis=1)
    return pts @ base[:3, :3].T + base[:3, 3]


def joint_axes(arm, joints):
    """Each joint's axis for joints ``(n, 6)`` deg: a list of 6 ``(point (n, 3), unit direction (n, 3))``."""
    q = np.atleast_2d(np.asarray(joints, dtype=float))
    t = np.radians(arm.sign_corrections * q - arm.offsets_deg)
    pts = link_points(arm, q)
    r1 = _rz(t[:, 0])
    r0c = r1 @ _ry(t[:, 1] + t[:, 2])
    r04 = r0c @ _rz(t[:, 3])
    r05 = r04 @ _ry(t[:, 4])
    z = np.broadcast_to(np.array([0.0, 0.0, 1.0]), (len(q), 3))
    return [(pts[:, 0], z), (pts[:, 2], r1[:, :, 1]), (pts[:, 3], r1[:, :, 1]), (pts[:, 5], r0c[:, :, 2]),
            (pts[:, 5], r04[:, :, 1]), (pts[:, 5], r05[:, :, 2])]
