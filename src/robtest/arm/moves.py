"""Certified MoveL feasibility: can a straight move be followed on one IK branch?

Contract: :func:`decide_moves` takes moves (TCP start and end poses in the
scene frame) of an OPW arm with ``b = 0`` and decides, for each move and
each of the 8 branch slots, WITH A PROOF (not by checking samples) whether
the controller's interpolation (TCP position linear in the move parameter
``t``, orientation by slerp) can be followed by one continuous joint path
that starts at the slot's solution of the start pose and keeps

- the wrist centre at least ``shoulder_mm`` from the axis-1 line,
- the elbow at least ``elbow_deg`` from stretched and from folded (this also
  keeps the target reachable),
- the OPW axis-5 angle at least ``wrist_deg`` from 0 and from 180,
- every joint rate below its limit for the programmed duration
  ``T = max(length / v_tcp, rotation / v_ori)``,
- and, from the slot's start joints, every joint within its limits by
  ``joint_deg`` (the canonical start: the winding of the IK solution inside
  the limits closest to zero).

A move that turns the tool by half a turn (within :data:`HALF_TURN_DEG`) is
blocked (``configuration change``): the shortest turn has no axis there, so
the orientation's path is not defined (a controller may turn either way).

A move is OK only when all of this is proved on the whole of ``[0, 1]``. It
is blocked with a reason either by a witness (a parameter ``t`` where the
exact IK solution violates a condition: ``proved`` is True) or because the
proof stayed inconclusive down to the resolution (``proved`` is False): then
a violation lies within the resolution (see :class:`Resolution`).

The proof (docs/arms.md has it with the derivations). On an interval
``[t0, t1]`` of width ``h`` with exact values and exact derivatives at both
ends, every quantity ``g`` below gets a bound ``M1 >= |g'|`` valid on the
whole interval, from which ``g`` lies in ``[(g0 + g1 - M1 h) / 2, (g0 + g1 +
M1 h) / 2]``, and ``M2 >= |g''|``, which tightens ``M1`` to ``(|g'0| + |g'1|
+ M2 h) / 2``. The chain of bounds:

1. Wrist centre ``C(t) = p(t) - R(t) w`` (``w`` the TCP-to-wrist-centre
   vector in the TCP frame): ``|C'| <= |b - a| + theta |u x w|``,
   ``|C''| <= theta^2 |u x w|`` (slerp turns at the constant rate theta about u).
2. ``r`` (distance of C to the axis-1 line) and ``s`` (distance of C to the
   axis-2 point in the arm's plane) are 1-Lipschitz in C; ``|r''| <=
   |C'|^2 / r + |C''|``, ``|s''| <= |C'|^2 / s + |C'|^2 / r + |C''|``. With
   their interval bounds the margins of shoulder and elbow are proved, and
   ``sin e >= sin_lo`` for the elbow bend e.
3. Joints 1-3 (the planar two-link solution): ``|q1'| <= |C'| / r``, ``|q3'|
   = s |s'| / (c2 k sin e)``, ``|q2'| <= |C'| / s + g |s'|`` with ``g = |s^2 +
   k^2 - c2^2| / (2 c2 k s sin e)``; their second derivatives follow by
   differentiating these closed forms once more (bounded by the same
   interval bounds).
4. Wrist: the forearm turns at ``|w3| <= |q1'| + |q2' + q3'|``, the flange at
   theta; the relative rate ``Omega <= theta + |w3|`` gives ``|q5'| <= Omega``,
   ``|q4'|, |q6'| <= Omega / sin q5`` and ``sin q5`` is bounded from the q5
   interval; their derivatives again by differentiating.
5. While every margin holds on the interval, the joint path is analytic and
   stays in its slot (each slot bit only changes through its singularity),
   so the wrapped joint differences at the ends, with ``M1 h < 180`` deg,
   give the unwrapped path.

Intervals are bisected where inconclusive (vectorized over moves: each round
solves the IK of every new midpoint at once); the joint-limit pass then
refines only where a bound straddles a limit of the start's windings.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from ..errors import ArmError
from .kinematics import BRANCHES, ArmKinematics, branch_bits, wrap_deg
from .model import JOINTS, Margins

__all__ = [
    "OK",
    "UNREACHABLE",
    "SHOULDER",
    "ELBOW",
    "WRIST",
    "CONFIGURATION",
    "LIMIT",
    "SPEED",
    "REASONS",
    "Resolution",
    "MoveResults",
    "decide_moves",
    "canonical_start",
    "winding_ok",
    "winding_limits",
    "reason_text",
    "arm_blockers",
    "joined_results",
]

OK, UNREACHABLE, SHOULDER, ELBOW, WRIST, CONFIGURATION, LIMIT, SPEED = range(8)

#: A move turning the tool by a half turn within this (deg) has no defined orientation path (the
#: shortest turn has no axis: a controller may turn either way): it is blocked as a configuration change.
HALF_TURN_DEG = 0.01

#: Batches of at least twice this many moves are split over the cores.
PARALLEL_MOVES = 2000

#: Status code -> reason (``N`` is the joint, 1-based).
REASONS = {
    OK: "ok",
    UNREACHABLE: "unreachable",
    SHOULDER: "shoulder singularity",
    ELBOW: "elbow singularity",
    WRIST: "wrist singularity",
    CONFIGURATION: "configuration change",
    LIMIT: "joint N limit",
    SPEED: "joint N speed",
}

# a status with no failure yet; larger than every code so that minimum picks the first failure
_PENDING = 99


def arm_blockers() -> tuple[str, ...]:
    """Every reason a move can be blocked for, as the graph names it (joints 1-6 spelled out).

    Examples
    --------
    >>> arm_blockers()[:5], arm_blockers()[-1]
    (('unreachable', 'shoulder singularity', 'elbow singularity', 'wrist singularity', 'configuration change'), 'joint 6 speed')
    """
    out = []
    for code in (UNREACHABLE, SHOULDER, ELBOW, WRIST, CONFIGURATION, LIMIT, SPEED):
        text = REASONS[code]
        out += [text.replace("N", str(j)) for j in range(1, JOINTS + 1)] if "N" in text else [text]
    return tuple(out)


def reason_text(status: int, joint: int) -> str:
    """The graph file's reason of a status code and its joint (1-based, 0 when none)."""
    return REASONS[int(status)].replace("N", str(int(joint)))


@dataclass(frozen=True)
class Resolution:
    """Where the bisection stops: an interval is not split below these.

    ``length_mm``: wrist-centre travel of an interval; ``angle_deg``: tool
    rotation of an interval; ``speed_fraction``: a speed bound within this
    fraction of a joint's limit of an exact rate at the interval's ends (so
    the move reaches ``1 - speed_fraction`` of the limit there);
    ``max_depth``: at most ``2**max_depth`` intervals per move. A move still undecided there is blocked
    (``proved`` False): on the undecided interval the bounds and the exact
    values at its ends differ by at most about ``M1 h``.
    """

    length_mm: float = 0.05
    angle_deg: float = 0.01
    speed_fraction: float = 0.02
    max_depth: int = 22


@dataclass(frozen=True, eq=False)
class MoveResults:
    """The decision for each move and branch slot.

    ``status`` ``(m, 8) int`` (:data:`REASONS`), ``joint`` ``(m, 8) int`` the
    1-based joint of a limit or speed reason (0 otherwise), ``proved`` ``(m,
    8) bool`` (True: accepted by the proof or blocked by a witness; False:
    blocked undecided at the resolution). ``start`` ``(m, 8, 6)`` the start
    joints used (deg). ``followed`` ``(m, 8) bool``: the branch's path is
    proved (reach, singularity margins, speeds; every joint limit aside), so
    that the fields below hold and other start windings can be checked with
    :func:`winding_ok` (an accepted move is followed and within the limits
    from ``start``). For followed moves: ``change`` ``(m, 8, 6)`` the
    unwrapped joint change from start to end, ``excursion`` ``(m, 8, 6, 2)``
    bounds ``[low, high]`` of each joint relative to its start value along the
    move (outer bounds: the true path is inside), ``travel`` ``(m, 8, 6)``
    each joint's total variation along the move: on each interval of the
    proof, that of the cubic through the exact values and rates at its ends
    (exact for a joint monotone on the interval, an estimate of fourth order
    in the interval's width otherwise), ``rate_ratio`` ``(m, 8)`` an upper bound of
    the largest joint rate over its limit at the programmed speed,
    ``cruise_s`` ``(m, 8)`` an upper bound of the time the path takes at the
    programmed speed slowed down wherever a joint would exceed its speed (or
    acceleration, when the arm states them) limit: the sum over the proof's
    intervals of ``h max(T, max_k M1_k / vmax_k, max_k sqrt(M2_k / amax_k))``
    (``T`` when no limit binds). ``duration_s`` ``(m,)`` the programmed
    duration ``T``. NaN where not followed. ``samples``: the IK
    evaluations the decision took (both ends of every move included).
    """

    status: np.ndarray
    joint: np.ndarray
    proved: np.ndarray
    start: np.ndarray
    change: np.ndarray
    excursion: np.ndarray
    travel: np.ndarray
    rate_ratio: np.ndarray
    followed: np.ndarray
    duration_s: np.ndarray
    cruise_s: np.ndarray
    samples: int = 0

    @property
    def ok(self) -> np.ndarray:
        """``(m, 8) bool``: the move can be followed on that branch from ``start``."""
        return self.status == OK

    def reason(self, move: int, slot: int) -> str:
        """The reason of one move and slot (``"ok"`` when accepted)."""
        return reason_text(self.status[move, slot], self.joint[move, slot])


def winding_ok(results: "MoveResults", move, slot, start, lower, upper, margin, reverse=None):
    """Whether moves can be followed from given start joints, and the joints they end at.

    Parameters
    ----------
    results : MoveResults
    move, slot : (k,) int
        Which move and branch.
    start : (k, 6) float
        The absolute start joints (any winding), deg.
    lower, upper : (6,) float
        The arm's limits; ``margin`` the joint margin, deg.
    reverse : (k,) bool, optional
        Follow the move from its end to its start (the same path backwards).

    Returns
    -------
    ok : (k,) bool
    end : (k, 6) float
        ``start`` plus the move's change (NaN where not followed).
    """
    inside, end = winding_limits(results, move, slot, start, lower, upper, margin, reverse)
    ok = np.asarray(results.followed)[np.asarray(move), np.asarray(slot)] & inside.all(axis=-1)
    return ok, end


def winding_limits(results: "MoveResults", move, slot, start, lower, upper, margin, reverse=None):
    """Per joint, whether followed moves stay inside the limits from given start joints.

    As :func:`winding_ok` (same parameters), but ``inside`` is ``(k, 6)
    bool``, one column per joint (False also where the move is not followed).
    """
    move, slot = np.asarray(move), np.asarray(slot)
    start = np.asarray(start, dtype=float)
    change = results.change[move, slot]  # copies: changed in place below
    exc = results.excursion[move, slot]
    if reverse is not None:
        back = np.flatnonzero(np.asarray(reverse, dtype=bool))
        # the same path from the other end: relative to the end, and the change negated
        exc[back] -= change[back][..., None]
        change[back] = -change[back]
    with np.errstate(invalid="ignore"):
        inside = (start + exc[..., 0] >= np.asarray(lower) + margin) & (start + exc[..., 1] <= np.asarray(upper) - margin)
    return inside, start + change


def canonical_start(joints, lower, upper, margin) -> np.ndarray:
    """The winding of each joint inside ``[lower + margin, upper - margin]`` closest to zero.

    Parameters
    ----------
    joints : (..., 6) float
        Joint values (any winding), deg.
    lower, upper : (6,) float
    margin : float

    Returns
    -------
    (..., 6) float
        NaN where no winding is inside.

    Examples
    --------
    >>> lo, hi = np.array([-170, -70, -70, -190, -125, -360.]), np.array([170, 145, 205, 190, 125, 360.])
    >>> canonical_start([[10, 0, -170, 0, 0, 350]], lo, hi, 1).tolist()
    [[10.0, 0.0, 190.0, 0.0, 0.0, -10.0]]
    """
    q = wrap_deg(joints)
    best = np.full(q.shape, np.nan)
    lo, hi = np.asarray(lower) + margin, np.asarray(upper) - margin
    for k in (0, 1, -1, 2, -2):  # by distance from zero of the wrapped value
        cand = q + 360.0 * k
        inside = (cand >= lo) & (cand <= hi)
        better = inside & (np.isnan(best) | (np.abs(cand) < np.abs(best)))
        best = np.where(better, cand, best)
    return best


# --- one move's geometry ------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class _Moves:
    """Per-move constants in the arm's base frame (arrays over moves)."""

    a: np.ndarray  # (m, 3) TCP start
    delta: np.ndarray  # (m, 3) TCP end - start
    rot_a: np.ndarray  # (m, 3, 3) TCP start orientation
    rotvec: np.ndarray  # (m, 3) body-frame rotation start -> end (theta u)
    omega: np.ndarray  # (m, 3) world angular velocity per unit t
    theta: np.ndarray  # (m,) rad
    lin_max: np.ndarray  # (m,) bound of |C'|
    acc: np.ndarray  # (m,) bound of |C''|
    duration: np.ndarray  # (m,) s
    h_min: np.ndarray  # (m,)


class _Context:
    """The arm's constants for the proof."""

    def __init__(self, kin: ArmKinematics, margins: Margins, threads: int | None = None,
                 slow_down: bool = False):
        arm = kin.arm
        if arm.opw is None:
            raise ArmError(f"move proofs need an OPW arm; {arm.name} is {arm.kind.upper()}")
        if arm.opw.b != 0:
            raise ArmError(f"move proofs need b = 0 (no lateral shoulder offset); {arm.name} has b = {arm.opw.b}")
        p = arm.opw
        self.kin = kin
        self.threads = threads
        self.p = p
        self.k = float(np.hypot(p.a2, p.c3))
        self.sign = arm.sign_corrections
        self.offset = arm.offsets_deg
        self.margins = margins
        tool = kin.tool
        self.tool_rot_t = tool[:3, :3].T
        self.tool_at = tool[:3, 3]
        # the wrist centre in the TCP frame is at -w
        self.w = tool[:3, :3].T @ (tool[:3, 3] + p.c4 * np.array([0.0, 0.0, 1.0]))
        c2, k = p.c2, self.k
        cos_m = np.cos(np.radians(margins.elbow_deg))
        self.s_max = float(np.sqrt(c2 * c2 + k * k + 2 * c2 * k * cos_m))
        self.s_min = float(np.sqrt(max(c2 * c2 + k * k - 2 * c2 * k * cos_m, 0.0)))
        self.lower = arm.lower_deg
        self.upper = arm.upper_deg
        self.vmax = arm.max_speed_dps
        self.amax = arm.max_accel_dps2
        self.slow_down = slow_down
        slots = np.arange(BRANCHES)
        self.back = branch_bits(slots)[1].astype(bool)  # (8,) shoulder behind axis 1


def _moves(ctx: _Context, start: np.ndarray, end: np.ndarray, v_tcp: float, v_ori: float,
           resolution: Resolution) -> _Moves:
    from scipy.spatial.transform import Rotation  # scipy.spatial takes 0.4 s: a scene without an arm skips it

    s = ctx.kin.base_inverse @ start
    e = ctx.kin.base_inverse @ end
    a, b = s[:, :3, 3], e[:, :3, 3]
    rot_a = s[:, :3, :3]
    rel = np.einsum("mji,mjk->mik", rot_a, e[:, :3, :3])
    rotvec = Rotation.from_matrix(rel).as_rotvec()
    theta = np.linalg.norm(rotvec, axis=1)
    omega = np.einsum("mij,mj->mi", rot_a, rotvec)
    axis = np.divide(rotvec, theta[:, None], out=np.zeros_like(rotvec), where=theta[:, None] > 0)
    arm_w = np.linalg.norm(np.cross(axis, ctx.w), axis=1)
    length = np.linalg.norm(b - a, axis=1)
    lin_max = length + theta * arm_w
    duration = np.maximum(length / v_tcp, np.degrees(theta) / v_ori)
    with np.errstate(divide="ignore"):
        h_min = np.minimum(resolution.length_mm / lin_max, np.radians(resolution.angle_deg) / theta)
    h_min = np.maximum(np.minimum(h_min, 1.0), 2.0 ** -resolution.max_depth)
    return _Moves(a=a, delta=b - a, rot_a=rot_a, rotvec=rotvec, omega=omega, theta=theta,
                  lin_max=lin_max, acc=theta * theta * arm_w, duration=duration, h_min=h_min)


# --- exact values and derivatives at sample parameters -------------------------------------------


@dataclass(frozen=True, eq=False)
class _Samples:
    """Exact values at sample parameters (rows), per slot where it matters."""

    q: np.ndarray  # (n, 8, 6) controller joints, deg (wrapped)
    qd: np.ndarray  # (n, 8, 6) their derivatives in t, deg per unit t
    abs5: np.ndarray  # (n, 8) |OPW q5|, rad
    abs5d: np.ndarray  # (n, 8) its derivative in t
    r: np.ndarray  # (n,)
    rd: np.ndarray  # (n,)
    s: np.ndarray  # (n, 8)
    sd: np.ndarray  # (n, 8)
    cd: np.ndarray  # (n,) |C'|
    w3: np.ndarray  # (n, 8) |forearm angular velocity|, rad per unit t
    wrel: np.ndarray  # (n, 8) |flange angular velocity relative to the forearm|

    def pick(self, rows: np.ndarray, slots: np.ndarray) -> "_Samples":
        """One slot per row, keeping a slot axis of length 1 (so that (n, 8) code works on rows)."""
        per_slot = {f: getattr(self, f)[rows, slots][:, None] for f in _PER_SLOT}
        per_sample = {f: getattr(self, f)[rows] for f in ("r", "rd", "cd")}
        return _Samples(**per_slot, **per_sample)

    @staticmethod
    def join(parts: list["_Samples"]) -> "_Samples":
        return _Samples(*(np.concatenate([getattr(p, f) for p in parts]) for f in _Samples.__dataclass_fields__))


_PER_SLOT = ("q", "qd", "abs5", "abs5d", "s", "sd", "w3", "wrel")


def _pose(mv: _Moves, move: np.ndarray, t: np.ndarray):
    from scipy.spatial.transform import Rotation

    rot = mv.rot_a[move] @ Rotation.from_rotvec(t[:, None] * mv.rotvec[move]).as_matrix()
    return rot, mv.a[move] + t[:, None] * mv.delta[move]


def _solve(ctx: _Context, mv: _Moves, move: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``(n, 8, 6)`` IK of the moves' TCP at parameters ``t``."""
    rot, pos = _pose(mv, move, t)
    flange = np.zeros((len(t), 4, 4))
    flange[:, :3, :3] = rot @ ctx.tool_rot_t
    flange[:, :3, 3] = pos - flange[:, :3, :3] @ ctx.tool_at
    flange[:, 3, 3] = 1.0
    return ctx.kin.solve_flange(flange, threads=ctx.threads)


def _evaluate(ctx: _Context, mv: _Moves, move: np.ndarray, t: np.ndarray, joints=None, slots=None) -> _Samples:
    """Exact values and derivatives at parameters ``t`` of moves ``move``.

    ``joints`` ``(n, 8, 6)`` is the IK there (solved when None); with
    ``slots`` ``(n,)`` only that slot of each row is measured (a slot axis of 1).
    """
    p, z = ctx.p, np.array([0.0, 0.0, 1.0])
    rot, pos = _pose(mv, move, t)
    if joints is None:
        joints = _solve(ctx, mv, move, t)
    back = ctx.back
    if slots is not None:
        joints = joints[np.arange(len(t)), slots][:, None]
        back = ctx.back[slots][:, None]
    rw = rot @ ctx.w
    centre = pos - rw
    omega = mv.omega[move]
    cd = mv.delta[move] - np.cross(omega, rw)
    z6 = (rot @ ctx.tool_rot_t)[:, :, 2]
    r2 = centre[:, 0] ** 2 + centre[:, 1] ** 2
    r = np.sqrt(r2)
    with np.errstate(divide="ignore", invalid="ignore"):
        rd = (centre[:, 0] * cd[:, 0] + centre[:, 1] * cd[:, 1]) / r
        t1d = (centre[:, 0] * cd[:, 1] - centre[:, 1] * cd[:, 0]) / r2
        x_plane = np.where(back, r[:, None] + p.a1, r[:, None] - p.a1)
        z_plane = (centre[:, 2] - p.c1)[:, None]
        s = np.hypot(x_plane, z_plane)
        sd = (x_plane * rd[:, None] + z_plane * cd[:, 2:3]) / s

        raw = np.radians(ctx.sign * joints - ctx.offset)  # (n, 8, 6)
        t1, t2, t23 = raw[..., 0], raw[..., 1], raw[..., 1] + raw[..., 2]
        zeros = np.zeros_like(t1)
        x1 = np.stack([np.cos(t1), np.sin(t1), zeros], axis=-1)
        y1 = np.stack([-np.sin(t1), np.cos(t1), zeros], axis=-1)
        j2 = p.a1 * x1 + p.c1 * z
        j3 = j2 + p.c2 * (np.sin(t2)[..., None] * x1 + np.cos(t2)[..., None] * z)
        # the wrist centre's velocity in the arm plane, once axis 1's part is removed
        plane_v = cd - t1d[:, None] * np.cross(z, centre)
        px = np.einsum("nj,nsj->ns", plane_v, x1)
        pz = plane_v[:, 2:3]
        u2, u3 = centre[:, None] - j2, centre[:, None] - j3
        u2x, u3x = np.sum(u2 * x1, axis=-1), np.sum(u3 * x1, axis=-1)
        u2z, u3z = u2[..., 2], u3[..., 2]
        det = u2x * u3z - u2z * u3x
        t2d = -(px * u3x + u3z * pz) / det
        t3d = (u2z * pz + u2x * px) / det
        w3 = t1d[:, None, None] * z + (t2d + t3d)[..., None] * y1
        w_rel = omega[:, None] - w3
        fore = np.sin(t23)[..., None] * x1 + np.cos(t23)[..., None] * z
        c = np.einsum("nsj,nj->ns", fore, z6)
        wf = np.sum(w_rel * fore, axis=-1)
        wz = np.einsum("nsj,nj->ns", w_rel, z6)
        t5d = np.sum(w_rel * np.cross(fore, z6[:, None]), axis=-1) / np.sin(raw[..., 4])
        t4d = (wf - c * wz) / (1 - c * c)
        t6d = (wz - c * wf) / (1 - c * c)
    raw_d = np.stack([np.broadcast_to(t1d[:, None], t2d.shape), t2d, t3d, t4d, t5d, t6d], axis=-1)
    qd = np.degrees(ctx.sign * raw_d)
    qd = np.where(np.isfinite(qd), qd, np.inf)
    wrapped5 = raw[..., 4] - 2 * np.pi * np.round(raw[..., 4] / (2 * np.pi))
    abs5 = np.abs(wrapped5)
    abs5d = np.where(np.isfinite(t5d), np.sign(wrapped5) * t5d, np.inf)
    w3n = np.linalg.norm(w3, axis=-1)
    wreln = np.linalg.norm(w_rel, axis=-1)
    return _Samples(q=joints, qd=qd, abs5=abs5, abs5d=abs5d, r=r, rd=rd, s=s, sd=sd, cd=np.linalg.norm(cd, axis=1),
                    w3=np.where(np.isfinite(w3n), w3n, np.inf), wrel=np.where(np.isfinite(wreln), wreln, np.inf))


def _witness(ctx: _Context, smp: _Samples, duration: np.ndarray):
    """``(code, joint)`` ``(n, 8)`` of the first condition the exact values violate (_PENDING when none)."""
    m = ctx.margins
    code = np.full(smp.s.shape, _PENDING)
    joint = np.zeros(smp.s.shape, dtype=int)
    wrist = np.minimum(smp.abs5, np.pi - smp.abs5)
    exists = ~np.isnan(smp.q[..., 0])
    rate = np.abs(smp.qd) / np.maximum(ctx.vmax * duration[:, None, None], 1e-300)
    # an infinite rate marks a singular sample (a measure is zero there): not a speed witness
    too_fast = np.isfinite(rate) & (rate > 1.0) & (not ctx.slow_down)
    # no winding of the sampled joint is inside its limits: the path is outside there, whatever its turn
    outside = np.isnan(canonical_start(smp.q, ctx.lower, ctx.upper, m.joint_deg)) & exists[..., None]
    checks = [
        (~exists, UNREACHABLE, None),
        (smp.r[:, None] < m.shoulder_mm, SHOULDER, None),
        ((smp.s < ctx.s_min) | (smp.s > ctx.s_max), ELBOW, None),
        (wrist < np.radians(m.wrist_deg), WRIST, None),
        (outside.any(axis=-1), LIMIT, np.argmax(outside, axis=-1) + 1),
        (too_fast.any(axis=-1), SPEED, np.argmax(too_fast, axis=-1) + 1),
    ]
    for failed, what, which in reversed(checks):  # the first in the list wins
        code = np.where(failed, what, code)
        if which is not None:
            joint = np.where(failed, which, joint)
        else:
            joint = np.where(failed, 0, joint)
    return code, joint


# --- bounds on an interval ------------------------------------------------------------------------


def _tighten(m1, d0, d1, m2, h):
    """``M1`` tightened by the exact end derivatives and ``M2`` (both bounds are valid: take the least)."""
    with np.errstate(invalid="ignore"):
        return np.fmin(m1, (np.abs(d0) + np.abs(d1) + m2 * h) / 2)


def _range(v0, v1, m1, h):
    return (v0 + v1 - m1 * h) / 2, (v0 + v1 + m1 * h) / 2


def _lowest(g0, d0, g1, d1, m2, h):
    """A lower bound of ``g`` on ``[0, h]`` from its values and slopes at both ends and ``|g''| <= m2``.

    ``g >= L(x) = g0 + d0 x - m2 x^2 / 2`` and ``g >= R(x) = g1 - d1 (h - x) -
    m2 (h - x)^2 / 2`` (Taylor with remainder); ``L - R`` is linear, so
    ``max(L, R)`` is concave on each side of their crossing and its least
    value is at 0, h or the crossing.
    """
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        half = m2 / 2
        a = g0 - g1 + d1 * h + half * h * h
        b = d0 - d1 - m2 * h
        cross = -a / b
        at_cross = g0 + d0 * cross - half * cross * cross
        ends = np.minimum(np.maximum(g0, g1 - d1 * h - half * h * h), np.maximum(g0 + d0 * h - half * h * h, g1))
        inside = (cross > 0) & (cross < h)
        low = np.where(inside, np.minimum(ends, at_cross), ends)
    # without a finite curvature bound the interior is unbounded below
    return np.where(np.isfinite(low) & np.isfinite(m2), low, -np.inf)


def _span(g0, d0, g1, d1, m1, m2, h):
    """``(low, high)`` of ``g`` on the interval: the better of the first- and second-order bounds."""
    lo, hi = _range(g0, g1, m1, h)
    return (np.fmax(lo, _lowest(g0, d0, g1, d1, m2, h)),
            np.fmin(hi, -_lowest(-g0, -d0, -g1, -d1, m2, h)))


def _bounds(ctx: _Context, mv: _Moves, move: np.ndarray, h: np.ndarray, e0: _Samples, e1: _Samples):
    """Proof of each interval and slot: ``(proved (n, 8), code (n, 8), M1 (n, 8, 6), M2 (n, 8, 6))``.

    ``M1``/``M2`` bound the controller joints' first and second derivatives
    (deg per unit t) on the interval; they are inf where the margins that
    make them valid are not proved.
    """
    p, k, mg = ctx.p, ctx.k, ctx.margins
    c2 = p.c2
    hh = h[:, None]
    acc = mv.acc[move][:, None]
    theta = mv.theta[move][:, None]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        lc = np.fmin(mv.lin_max[move], np.maximum(e0.cd, e1.cd) + mv.acc[move] * h / 2)[:, None]
        # 2. distance to the axis-1 line
        r_lo1 = ((e0.r + e1.r)[:, None] - lc * hh) / 2
        m2r = lc * lc / r_lo1 + acc
        m1r = _tighten(lc, e0.rd[:, None], e1.rd[:, None], m2r, hh)
        r_lo = np.where(r_lo1 > 0, _span(e0.r[:, None], e0.rd[:, None], e1.r[:, None], e1.rd[:, None],
                                         m1r, m2r, hh)[0], r_lo1)
        shoulder_ok = r_lo >= mg.shoulder_mm
        pos_r = r_lo > 0
        # distance to the axis-2 point, per slot
        s_lo1 = (e0.s + e1.s - lc * hh) / 2
        m2p = lc * lc / r_lo + acc
        m2s = lc * lc / s_lo1 + m2p
        m1s = _tighten(lc, e0.sd, e1.sd, m2s, hh)
        s_lo, s_hi = _span(e0.s, e0.sd, e1.s, e1.sd, m1s, m2s, hh)
        valid_s = pos_r & (s_lo1 > 0)
        s_lo = np.where(valid_s, np.maximum(s_lo, s_lo1), 0.0)
        elbow_ok = (s_lo >= ctx.s_min) & (s_hi <= ctx.s_max)
        d_lo = (s_lo**2 - c2 * c2 - k * k) / (2 * c2 * k)
        d_hi = (s_hi**2 - c2 * c2 - k * k) / (2 * c2 * k)
        inside = (d_lo > -1) & (d_hi < 1) & valid_s
        # (the smallest sine of the bend is at one end of the s range: D is monotone in s)
        sin_e = np.where(inside, np.minimum(np.sqrt(np.clip(1 - d_lo**2, 0, None)),
                                            np.sqrt(np.clip(1 - d_hi**2, 0, None))), 0.0)
        ck = c2 * k
        # 3. joints 1-3 (rad per unit t)
        m1_1 = lc / r_lo
        m2_1 = acc / r_lo + 2 * lc * lc / (r_lo * r_lo)
        m1_3 = s_hi * m1s / (ck * sin_e)
        m2_3 = (m1s * m1s + s_hi * m2s) / (ck * sin_e) + s_hi**2 * m1s**2 / (ck * ck * sin_e**3)
        kk = k * k - c2 * c2
        plus = np.maximum(np.abs(s_lo**2 + kk), np.abs(s_hi**2 + kk))
        minus = np.maximum(np.abs(s_lo**2 - kk), np.abs(s_hi**2 - kk))
        g = plus / (2 * ck * s_lo * sin_e)
        g_s = minus / (2 * ck * s_lo**2 * sin_e) + plus / (2 * ck * ck * sin_e**3)
        m1_2 = lc / s_lo + g * m1s
        m2_2 = m2p / s_lo + 2 * lc * lc / s_lo**2 + g * m2s + g_s * m1s**2
        rad = np.radians(1.0)
        d0, d1 = e0.qd * rad, e1.qd * rad  # exact derivatives, rad per unit t (signs of the controller)
        m1_1 = _tighten(m1_1, d0[..., 0], d1[..., 0], m2_1, hh)
        m1_2 = _tighten(m1_2, d0[..., 1], d1[..., 1], m2_2, hh)
        m1_3 = _tighten(m1_3, d0[..., 2], d1[..., 2], m2_3, hh)
        # axes 2 and 3 are parallel: the forearm turns at q2' + q3' about them (same sign convention
        # up to the sign corrections, so bound the sum of magnitudes when the signs differ)
        same = ctx.sign[1] == ctx.sign[2]
        s23 = (d0[..., 1] + d0[..., 2]) if same else (d0[..., 1] - d0[..., 2])
        e23 = (d1[..., 1] + d1[..., 2]) if same else (d1[..., 1] - d1[..., 2])
        m1_23 = _tighten(m1_2 + m1_3, s23, e23, m2_2 + m2_3, hh)
        w3d = m2_1 + m2_2 + m2_3 + m1_1 * m1_23
        # |w3| and |w_rel| are exact at the ends and change at most |w3'| (the flange turns at a
        # constant rate, so w_rel' = -w3')
        w3 = np.fmin(m1_1 + m1_23, np.maximum(e0.w3, e1.w3) + w3d * hh / 2)
        big = np.fmin(theta + w3, np.maximum(e0.wrel, e1.wrel) + w3d * hh / 2)  # Omega
        big_d = w3 * big + w3d
        # 4. wrist
        a5_lo, a5_hi = _range(e0.abs5, e1.abs5, big, hh)
        sin5 = np.where((a5_lo > 0) & (a5_hi < np.pi), np.sin(np.minimum(a5_lo, np.pi - a5_hi)), 0.0)
        m1_46 = big / sin5
        m2_5 = big_d + big * m1_46
        m1_5 = _tighten(big, d0[..., 4], d1[..., 4], m2_5, hh)
        a5_lo2, a5_hi2 = _span(e0.abs5, e0.abs5d, e1.abs5, e1.abs5d, m1_5, m2_5, hh)
        sin5b = np.where((a5_lo2 > 0) & (a5_hi2 < np.pi), np.sin(np.minimum(a5_lo2, np.pi - a5_hi2)), 0.0)
        sin5b = np.maximum(sin5, sin5b)
        wrist_lo = np.where(sin5b > 0, np.minimum(a5_lo2, np.pi - a5_hi2), 0.0)
        wrist_ok = wrist_lo >= np.radians(mg.wrist_deg)
        m1_46 = big / sin5b
        m2_6 = (big_d + big * m1_46) / sin5b + big * big / sin5b**2
        m2_4 = big_d + m2_6 + big * big
        m1_4 = _tighten(m1_46, d0[..., 3], d1[..., 3], m2_4, hh)
        m1_6 = _tighten(m1_46, d0[..., 5], d1[..., 5], m2_6, hh)
        m1 = np.degrees(np.stack([m1_1, m1_2, m1_3, m1_4, m1_5, m1_6], axis=-1))
        m2 = np.degrees(np.stack([np.broadcast_to(m2_1, m2_2.shape), m2_2, m2_3, m2_4, m2_5, m2_6], axis=-1))
    valid = valid_s & inside & (sin5b > 0)
    m1 = np.where(valid[..., None] & np.isfinite(m1) & (m1 >= 0), m1, np.inf)
    m2 = np.where(valid[..., None] & np.isfinite(m2) & (m2 >= 0), m2, np.inf)
    # 5. the joint path is unwrapped from the samples, and no joint is too fast
    unwrap_ok = np.all(m1 * hh[..., None] < 180.0, axis=-1)
    speed_ok = m1 <= ctx.vmax * mv.duration[move][:, None, None]
    exists = ~np.isnan(e0.q[..., 0]) & ~np.isnan(e1.q[..., 0])
    checks = [
        (exists, UNREACHABLE),
        (shoulder_ok, SHOULDER),
        (elbow_ok, ELBOW),
        (wrist_ok, WRIST),
        (unwrap_ok, CONFIGURATION),
        (speed_ok.all(axis=-1), SPEED),
    ]
    code = np.full(exists.shape, _PENDING)
    for passed, what in reversed(checks):
        code = np.where(passed, code, what)
    proved = code == _PENDING
    return proved, code, m1, m2


# --- the search -----------------------------------------------------------------------------------


def decide_moves(
    kin: ArmKinematics,
    start,
    end,
    margins: Margins = Margins(),
    speed_mm_s: float = 1000.0,
    speed_deg_s: float = 500.0,
    resolution: Resolution = Resolution(),
    start_joints=None,
    end_joints=None,
    slow_down: bool = False,
) -> MoveResults:
    """Decide, with a proof, every move on every branch slot (see the module's contract).

    Parameters
    ----------
    kin : ArmKinematics
        An OPW arm with ``b = 0``, placed by its base and tool.
    start, end : (m, 4, 4) float
        TCP poses in the scene frame, mm.
    margins : Margins
    speed_mm_s, speed_deg_s : float
        The programmed TCP speed and orientation speed (RAPID speeddata's
        ``v_tcp`` and ``v_ori``).
    resolution : Resolution
    start_joints, end_joints : (m, 8, 6) float, optional
        The IK of ``start`` and ``end`` when already known (saves solving them).
    slow_down : bool
        The controller slows a move down so that no joint exceeds its speed
        limit (the move is not blocked with ``joint N speed``; its
        ``cruise_s`` grows instead). False: the programmed speed is kept and a
        move that needs a joint beyond its limit is blocked.

    Returns
    -------
    MoveResults

    Raises
    ------
    ArmError
        A DH arm or an OPW arm with ``b != 0``.

    Examples
    --------
    >>> from robtest.arm.catalog import arm_by_name
    >>> from robtest.arm.kinematics import pose_matrices
    >>> kin = ArmKinematics(arm_by_name("abb_irb2400"))
    >>> down = [0, 1, 0, 0]
    >>> a = pose_matrices([[900, -300, 600]], [down])
    >>> b = pose_matrices([[900, 300, 600]], [down])
    >>> result = decide_moves(kin, a, b, speed_mm_s=200)
    >>> int(result.ok.sum()), result.reason(0, 0), np.round(result.change[0, 0], 2).tolist()
    (2, 'ok', [36.87, 0.0, 0.0, 0.0, 0.0, 36.87])
    >>> through_axis = decide_moves(kin, pose_matrices([[400, 0, 900]], [down]),
    ...                             pose_matrices([[-400, 30, 900]], [down]), speed_mm_s=200)
    >>> through_axis.reason(0, 0), bool(through_axis.proved[0, 0])
    ('shoulder singularity', True)
    """
    _Context(kin, margins)  # an arm the proof can take, checked before any work
    start = np.asarray(start, dtype=float).reshape(-1, 4, 4)
    end = np.asarray(end, dtype=float).reshape(-1, 4, 4)
    m = len(start)
    if start_joints is None:
        start_joints = kin.solve(start)
    if end_joints is None:
        end_joints = kin.solve(end)
    workers = min(os.cpu_count() or 1, max(1, m // PARALLEL_MOVES))
    if workers == 1:
        return _decide(_Context(kin, margins, slow_down=slow_down), start, end, speed_mm_s, speed_deg_s, resolution,
                       np.asarray(start_joints, dtype=float), np.asarray(end_joints, dtype=float))
    # moves are decided independently: chunks on every core give the same results
    bounds = np.linspace(0, m, workers + 1).astype(int)
    with ThreadPoolExecutor(max_workers=workers) as pool:
        parts = list(pool.map(lambda k: _decide(
            _Context(kin, margins, threads=1, slow_down=slow_down), start[bounds[k]:bounds[k + 1]], end[bounds[k]:bounds[k + 1]],
            speed_mm_s, speed_deg_s, resolution, np.asarray(start_joints[bounds[k]:bounds[k + 1]], dtype=float),
            np.asarray(end_joints[bounds[k]:bounds[k + 1]], dtype=float)), range(workers)))
    return joined_results(parts)


def joined_results(parts: list[MoveResults]) -> MoveResults:
    """The results of batches of moves decided apart, as one (the moves in order)."""
    fields = [f for f in MoveResults.__dataclass_fields__ if f != "samples"]
    return MoveResults(**{f: np.concatenate([getattr(p, f) for p in parts]) for f in fields},
                       samples=sum(p.samples for p in parts))


def _decide(ctx, start, end, speed_mm_s, speed_deg_s, resolution, start_joints, end_joints) -> MoveResults:
    m = len(start)
    margins = ctx.margins
    mv = _moves(ctx, start, end, speed_mm_s, speed_deg_s, resolution)
    idx = np.arange(m)
    s0 = _evaluate(ctx, mv, idx, np.zeros(m), np.asarray(start_joints, dtype=float))
    s1 = _evaluate(ctx, mv, idx, np.ones(m), np.asarray(end_joints, dtype=float))
    n_samples = 2 * m

    status = np.full((m, BRANCHES), _PENDING)
    joint = np.zeros((m, BRANCHES), dtype=int)
    proved = np.ones((m, BRANCHES), dtype=bool)
    canon = canonical_start(s0.q, ctx.lower, ctx.upper, margins.joint_deg)
    half_turn = np.broadcast_to((mv.theta > np.pi - np.radians(HALF_TURN_DEG))[:, None], status.shape)
    _fail(status, joint, proved, idx, half_turn, CONFIGURATION, 0, True)
    out_of_limits = np.isnan(canon).any(axis=-1) & ~np.isnan(s0.q[..., 0])
    _fail(status, joint, proved, idx, out_of_limits, LIMIT, np.argmax(np.isnan(canon), axis=-1) + 1, True)
    for smp in (s0, s1):
        code, which = _witness(ctx, smp, mv.duration)
        _fail(status, joint, proved, idx, code != _PENDING, code, which, True)

    # pass 1: margins, continuity and speed, by bisection, on one row per (interval, live slot)
    rm, rs = np.nonzero(status == _PENDING)
    t0, t1 = np.zeros(len(rm)), np.ones(len(rm))
    e0, e1 = s0.pick(rm, rs), s1.pick(rm, rs)
    parent_m1 = np.full((len(rm), 1, JOINTS), np.inf)
    parent_m2 = np.full((len(rm), 1, JOINTS), np.inf)
    parent_ok = np.zeros((len(rm), 1), dtype=bool)
    done = []
    while len(rm):
        h = t1 - t0
        ok, code, m1, m2 = _bounds(ctx, mv, rm, h, e0, e1)
        m1, m2 = np.fmin(m1, parent_m1), np.fmin(m2, parent_m2)
        ok = (ok | parent_ok)[:, 0]
        code = code[:, 0]
        need = ~ok
        finest = h <= mv.h_min[rm] * (1 + 1e-9)
        # a speed bound that exceeds the limit by less than the resolution over an exact end rate
        limit = ctx.vmax * mv.duration[rm][:, None]
        exact = np.maximum(np.abs(e0.qd[:, 0]), np.abs(e1.qd[:, 0]))
        with np.errstate(invalid="ignore"):
            close = np.all((m1[:, 0] <= limit) | (m1[:, 0] - exact <= resolution.speed_fraction * limit), axis=-1)
            if ctx.slow_down:
                # slowed down, a joint's rate only sets the time: refined until its bound is within the
                # resolution of an exact end rate, then accepted
                close = np.all((m1[:, 0] <= limit) | (m1[:, 0] - exact <= resolution.speed_fraction
                                                       * np.maximum(limit, exact)), axis=-1)
                ok = ok | ((code == SPEED) & (close | finest))
                need = ~ok
        stuck = need & (finest | ((code == SPEED) & close))
        if stuck.any():
            why = code[stuck]
            # a singularity crossed at the resolution, with a joint turning half a turn across it:
            # the branch changes there
            jump = np.abs(wrap_deg(e1.q[stuck, 0] - e0.q[stuck, 0])).max(axis=-1)
            crossed = np.isin(why, (SHOULDER, ELBOW, WRIST)) & (jump > 90.0)
            why = np.where(crossed, CONFIGURATION, why)
            fast = np.where(why == SPEED, np.argmax(m1[stuck, 0] > limit[stuck], axis=-1) + 1, 0)
            # a crossing of a branch names the failure of that move, whatever else is stuck with it
            first = np.argsort(~crossed, kind="stable")
            _fail(status, joint, proved, rm[stuck][first], np.ones(int(stuck.sum()), bool), why[first],
                  fast[first], False, rs[stuck][first])
        split = need & ~stuck
        if ok.any():
            done.append((rm[ok], rs[ok], t0[ok], t1[ok], e0.q[ok, 0], e1.q[ok, 0], e0.qd[ok, 0], e1.qd[ok, 0],
                         m1[ok, 0], m2[ok, 0]))
        if not split.any():
            break
        rm, rs, t0, t1 = rm[split], rs[split], t0[split], t1[split]
        e0, e1 = _take(e0, split), _take(e1, split)
        m1, m2 = m1[split], m2[split]
        tm = (t0 + t1) / 2
        # one IK per distinct midpoint, shared by the slots of a move
        key = np.stack([rm, tm.view(np.int64)], axis=1)
        uniq, back = np.unique(key, axis=0, return_inverse=True)
        back = back.ravel()
        solved = _solve(ctx, mv, uniq[:, 0], tm[np.unique(back, return_index=True)[1]])
        n_samples += len(uniq)
        em = _evaluate(ctx, mv, rm, tm, solved[back], rs)
        wcode, which = _witness(ctx, em, mv.duration[rm])
        _fail(status, joint, proved, rm, wcode[:, 0] != _PENDING, wcode[:, 0], which[:, 0], True, rs)
        live = status[rm, rs] == _PENDING
        sel = np.concatenate([live, live])
        rm = np.concatenate([rm, rm])[sel]
        rs = np.concatenate([rs, rs])[sel]
        t0, t1 = np.concatenate([t0, tm])[sel], np.concatenate([tm, t1])[sel]
        e0 = _take(_Samples.join([e0, em]), sel)
        e1 = _take(_Samples.join([em, e1]), sel)
        parent_m1 = np.concatenate([m1, m1])[sel]
        parent_m2 = np.concatenate([m2, m2])[sel]
        parent_ok = np.zeros((len(rm), 1), dtype=bool)

    parts = [np.concatenate([d[i] for d in done]) for i in range(10)] if done else None
    result = _limits(ctx, mv, status, joint, proved, canon, parts, s0)
    return _results(result, mv, n_samples)


def _take(smp: _Samples, rows) -> _Samples:
    return _Samples(*(getattr(smp, f)[rows] for f in _Samples.__dataclass_fields__))


def _results(result, mv, n_samples) -> MoveResults:
    status, joint, proved, start, change, excursion, travel, rate_ratio, followed, cruise, extra = result
    return MoveResults(status=status, joint=joint, proved=proved, start=start, change=change,
                       excursion=excursion, travel=travel, rate_ratio=rate_ratio, followed=followed,
                       duration_s=mv.duration, cruise_s=cruise, samples=n_samples + extra)


def _fail(status, joint, proved, move, failed, code, which, witnessed, slots=None):
    """Record the first failure of each (move, slot) (``failed`` ``(n, 8)``, or per row with ``slots``)."""
    if slots is None:
        rows, slots = np.nonzero(failed)
        code = np.broadcast_to(code, failed.shape)[rows, slots]
        which = np.broadcast_to(which, failed.shape)[rows, slots]
        move = move[rows]
    else:
        keep = np.asarray(failed, dtype=bool)
        move, slots, code, which = move[keep], slots[keep], np.asarray(code)[keep], np.asarray(which)[keep]
    fresh = status[move, slots] == _PENDING
    move, slots, code, which = move[fresh], slots[fresh], code[fresh], which[fresh]
    # one failure per (move, slot): the first listed
    key = move * BRANCHES + slots
    _, first = np.unique(key, return_index=True)
    status[move[first], slots[first]] = code[first]
    joint[move[first], slots[first]] = which[first]
    proved[move[first], slots[first]] = witnessed


def _group_starts(key: np.ndarray) -> np.ndarray:
    """Indices where a sorted ``key`` starts a new group."""
    return np.flatnonzero(np.concatenate([[True], key[1:] != key[:-1]]))


def _limits(ctx, mv, status, joint, proved, canon, parts, s0):
    """Pass 2: unwrap the proved joint paths, bound them, and decide the joint limits.

    Works on one row per (interval, live slot): ``(R, 6)`` arrays sorted by
    (move, slot, t0), so that each branch's path is a contiguous group.
    """
    m = status.shape[0]
    margin = ctx.margins.joint_deg
    change = np.full((m, BRANCHES, JOINTS), np.nan)
    excursion = np.full((m, BRANCHES, JOINTS, 2), np.nan)
    travel = np.full((m, BRANCHES, JOINTS), np.nan)
    rate = np.full((m, BRANCHES), np.nan)
    cruise = np.full((m, BRANCHES), np.nan)
    extra = 0
    if parts is None:
        parts = (np.zeros(0, int),) * 2 + (np.zeros(0),) * 2 + (np.zeros((0, JOINTS)),) * 6
    move, slot, t0, t1, q0, q1, d0, d1, m1, m2 = parts
    live = status[move, slot] == _PENDING
    move, slot, t0, t1, q0, q1, d0, d1, m1, m2 = (a[live] for a in (move, slot, t0, t1, q0, q1, d0, d1, m1, m2))
    lo_rel_all = (ctx.lower + margin) - canon  # (m, 8, 6) thresholds of the canonical start
    hi_rel_all = (ctx.upper - margin) - canon
    span = ctx.upper - ctx.lower
    exc_lo = np.full((m, BRANCHES, JOINTS), np.inf)
    exc_hi = np.full((m, BRANCHES, JOINTS), -np.inf)
    low_s = np.full((m, BRANCHES, JOINTS), np.inf)
    high_s = np.full((m, BRANCHES, JOINTS), -np.inf)
    tv = np.zeros((m, BRANCHES, JOINTS))
    pace = np.zeros((m, BRANCHES))
    total = np.full((m, BRANCHES, JOINTS), np.nan)
    peak = np.zeros((m, BRANCHES, JOINTS))
    while len(move):
        # one sort key: the branch, then the parameter (t0 < 1 and exact to 2**-max_depth)
        order = np.argsort((move * BRANCHES + slot) + t0, kind="stable")
        move, slot, t0, t1, q0, q1, d0, d1, m1, m2 = (
            a[order] for a in (move, slot, t0, t1, q0, q1, d0, d1, m1, m2))
        key = move * BRANCHES + slot
        starts = _group_starts(key)
        sizes = np.diff(np.append(starts, len(key)))
        group = np.repeat(np.arange(len(starts)), sizes)
        step = wrap_deg(q1 - q0)
        csum = np.cumsum(step, axis=0)
        u1 = csum - (csum[starts] - step[starts])[group]
        u0 = u1 - step
        h = (t1 - t0)[:, None]
        lo, hi = _range(u0, u1, m1, h)
        g_lo = np.minimum.reduceat(np.minimum(u0, u1), starts, axis=0)
        g_hi = np.maximum.reduceat(np.maximum(u0, u1), starts, axis=0)
        sampled_lo, sampled_hi = g_lo[group], g_hi[group]
        lo_rel, hi_rel = lo_rel_all[move, slot], hi_rel_all[move, slot]

        windings = [(k, np.flatnonzero(abs(360.0 * k) <= span - 2 * margin)) for k in (0, -1, 1, -2, 2)]

        def undecided_rows(lo, hi, lo_rel, hi_rel, s_lo, s_hi):
            out = np.zeros(len(lo), dtype=bool)
            for k, cols in windings:  # the joints whose winding k turns away can be inside the limits
                if not len(cols):
                    continue
                low_t = lo_rel[:, cols] - 360.0 * k
                high_t = hi_rel[:, cols] - 360.0 * k
                # a bound beyond a threshold that no exact sample has crossed yet
                straddle = (((lo[:, cols] < low_t) & (s_lo[:, cols] >= low_t))
                            | ((hi[:, cols] > high_t) & (s_hi[:, cols] <= high_t)))
                out |= straddle.any(axis=1)
            return out

        undecided = undecided_rows(lo, hi, lo_rel, hi_rel, sampled_lo, sampled_hi)
        # the second-order envelope only where the first-order bound leaves a limit undecided
        rows = np.flatnonzero(undecided)
        if len(rows):
            tight = _span(u0[rows], d0[rows], u1[rows], d1[rows], m1[rows], m2[rows], h[rows])
            lo[rows], hi[rows] = tight
            undecided[rows] = undecided_rows(tight[0], tight[1], lo_rel[rows], hi_rel[rows],
                                             sampled_lo[rows], sampled_hi[rows])
        lo, hi = np.minimum(lo, np.minimum(u0, u1)), np.maximum(hi, np.maximum(u0, u1))
        split = undecided & ((t1 - t0) > mv.h_min[move] * (1 + 1e-9))
        active = np.zeros(len(starts), dtype=bool)
        active[group[split]] = True
        # branches with nothing left to refine are final
        fin = ~active
        if fin.any():
            gm, gs = move[starts[fin]], slot[starts[fin]]
            rows = ~active[group]
            fs = _group_starts(key[rows])
            ends = np.append(fs[1:], int(rows.sum())) - 1
            exc_lo[gm, gs] = np.minimum.reduceat(lo[rows], fs, axis=0)
            exc_hi[gm, gs] = np.maximum.reduceat(hi[rows], fs, axis=0)
            low_s[gm, gs], high_s[gm, gs] = g_lo[fin], g_hi[fin]
            tv[gm, gs] = np.add.reduceat(_hermite_variation(u0[rows], u1[rows], d0[rows], d1[rows], h[rows]),
                                         fs, axis=0)
            total[gm, gs] = u1[rows][ends]
            peak[gm, gs] = np.maximum.reduceat(m1[rows], fs, axis=0)
            pace[gm, gs] = np.add.reduceat(_interval_time(ctx, mv, move[rows], h[rows, 0], m1[rows], m2[rows]), fs)
        if not active.any():
            break
        keep = active[group] & ~split
        sm, ss = move[split], slot[split]
        tm = (t0[split] + t1[split]) / 2
        key_mid = np.stack([sm, tm.view(np.int64)], axis=1)
        uniq, back = np.unique(key_mid, axis=0, return_inverse=True)
        back = back.ravel()
        solved = _solve(ctx, mv, uniq[:, 0], tm[np.unique(back, return_index=True)[1]])
        mid = _evaluate(ctx, mv, sm, tm, solved[back], ss)
        extra += len(uniq)
        mq, mqd = mid.q[:, 0], mid.qd[:, 0]
        h_c = ((t1[split] - t0[split]) / 2)[:, None]
        m1a = _tighten(m1[split], d0[split], mqd, m2[split], h_c)
        m1b = _tighten(m1[split], mqd, d1[split], m2[split], h_c)
        move = np.concatenate([move[keep], sm, sm])
        slot = np.concatenate([slot[keep], ss, ss])
        t0 = np.concatenate([t0[keep], t0[split], tm])
        t1 = np.concatenate([t1[keep], tm, t1[split]])
        q0 = np.concatenate([q0[keep], q0[split], mq])
        q1 = np.concatenate([q1[keep], mq, q1[split]])
        d0 = np.concatenate([d0[keep], d0[split], mqd])
        d1 = np.concatenate([d1[keep], mqd, d1[split]])
        m2 = np.concatenate([m2[keep], m2[split], m2[split]])
        m1 = np.concatenate([m1[keep], m1a, m1b])
    # the joint limits from the canonical start
    alive = status == _PENDING
    bad = ((exc_lo < lo_rel_all) | (exc_hi > hi_rel_all)) & alive[..., None]
    witnessed = ((low_s < lo_rel_all) | (high_s > hi_rel_all)) & bad
    r_, s_ = np.nonzero(bad.any(axis=-1))
    which = np.argmax(bad[r_, s_], axis=-1)
    status[r_, s_] = LIMIT
    joint[r_, s_] = which + 1
    proved[r_, s_] = witnessed[r_, s_, which]
    status[status == _PENDING] = OK
    # every followed branch keeps its path, for the limits of other start windings
    change[alive] = total[alive]
    excursion[alive] = np.stack([exc_lo, exc_hi], axis=-1)[alive]
    travel[alive] = tv[alive]
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.max(peak / (ctx.vmax * mv.duration[:, None, None]), axis=-1)
    rate[alive] = ratio[alive]
    cruise[alive] = pace[alive]
    start = np.where(np.isnan(canon), s0.q, canon)
    return status, joint, proved, start, change, excursion, travel, rate, alive, cruise, extra


def _hermite_variation(u0, u1, d0, d1, h) -> np.ndarray:
    """``(R, 6)`` the total variation on each interval of the cubic with values ``u0``, ``u1`` and slopes
    ``d0``, ``d1`` (per unit t) at its ends (``h`` ``(R, 1)`` wide): ``|u1 - u0|`` plus what its turning
    points inside add.

    Examples
    --------
    >>> one = lambda *v: np.array([[float(x)] for x in v])
    >>> float(_hermite_variation(one(0), one(0), one(4), one(-4), one(1))[0, 0])  # up 1 and back: 4 t (1 - t)
    2.0
    >>> float(_hermite_variation(one(0), one(3), one(3), one(3), one(1))[0, 0])  # a straight line
    3.0
    """
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        m0, m1 = h * d0, h * d1
        a = 6 * (u0 - u1) + 3 * (m0 + m1)
        b = 6 * (u1 - u0) - 4 * m0 - 2 * m1
        c = m0
        disc = np.sqrt(np.maximum(b * b - 4 * a * c, 0.0))
        small = np.abs(a) < 1e-12 * (np.abs(b) + np.abs(c) + 1e-300)
        r1 = np.where(small, -c / b, (-b - disc) / (2 * a))
        r2 = np.where(small, np.nan, (-b + disc) / (2 * a))
        lo, hi = np.fmin(r1, r2), np.fmax(r1, r2)

        # the cubic's coefficients, for Horner's rule (powers of arrays cost five times more)
        c3 = 2 * (u0 - u1) + m0 + m1
        c2 = 3 * (u1 - u0) - 2 * m0 - m1

        def value(x):
            return u0 + x * (m0 + x * (c2 + x * c3))

        inside = [np.where((x > 0) & (x < 1), x, np.nan) for x in (lo, hi)]
        # the path 0 -> turning points (in order) -> 1, skipping those outside the interval
        stops = [np.zeros_like(u0)] + inside + [np.ones_like(u0)]
        total = np.zeros_like(u0)
        last = u0
        for x in stops[1:]:
            here = value(x)
            total += np.where(np.isnan(x), 0.0, np.abs(here - last))
            last = np.where(np.isnan(x), last, here)
        plain = np.abs(u1 - u0)
    return np.where(np.isfinite(total), np.maximum(total, plain), plain)


def _interval_time(ctx, mv, move, h, m1, m2) -> np.ndarray:
    """``(R,)`` s: an upper bound of the time on each interval, the programmed pace slowed where a joint's
    speed (``M1 / vmax`` s per unit t) or acceleration (``sqrt(M2 / amax)``) limit needs it."""
    with np.errstate(divide="ignore", invalid="ignore"):
        pace = np.maximum(mv.duration[move], np.max(m1 / ctx.vmax, axis=-1))
        if ctx.amax is not None:
            pace = np.maximum(pace, np.sqrt(np.max(m2 / ctx.amax, axis=-1)))
    return h * pace
