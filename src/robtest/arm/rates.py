"""Exact joints and bounds of the joints' rates along moves on their branches (for the arm's links).

Contract: :class:`BranchPaths` holds moves (TCP start and end poses in the
scene frame, the controller's interpolation: position linear in the move
parameter ``t``, orientation by slerp) of an OPW arm with ``b = 0``. For rows
``(move, slot)`` it gives the exact IK solution of that branch slot at any
parameters (:meth:`BranchPaths.points`), and over an interval ``[t0, t1]``
an upper bound of every joint's rate ``|dq/dt|`` valid on the whole interval
(:meth:`BranchPaths.rate_bounds`): the bounds ``M1`` of the certified move
proof of :mod:`.moves` (docs/arms.md, "The proof"), from the exact values and
derivatives at both ends. A bound is ``inf`` where the proof's margins cannot
be established on the interval (split it); on a move that
:func:`~.moves.decide_moves` followed on that slot, halving intervals makes
every bound finite. The path of a followed move stays in its slot, so the
slot's solution at ``t`` is the path's joint vector there (up to whole turns).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kinematics import ArmKinematics
from .model import Margins
from .moves import Resolution, _bounds, _Context, _evaluate, _moves, _Samples, _solve

__all__ = ["PathPoints", "BranchPaths"]


@dataclass(frozen=True, eq=False)
class PathPoints:
    """Exact values along rows ``(move, slot)`` at parameters ``t``: ``joints`` ``(n, 6)`` deg
    (wrapped; NaN where the slot has no solution), and what the rate bounds need."""

    move: np.ndarray
    slot: np.ndarray
    t: np.ndarray
    joints: np.ndarray
    samples: _Samples

    def take(self, rows) -> "PathPoints":
        """The points of some rows (indices or a mask)."""
        smp = _Samples(*(getattr(self.samples, f)[rows] for f in _Samples.__dataclass_fields__))
        return PathPoints(self.move[rows], self.slot[rows], self.t[rows], self.joints[rows], smp)

    @staticmethod
    def join(parts: list["PathPoints"]) -> "PathPoints":
        """The rows of several, one after the other."""
        smp = _Samples.join([p.samples for p in parts])
        return PathPoints(*(np.concatenate([getattr(p, f) for p in parts]) for f in ("move", "slot", "t", "joints")),
                          smp)


class BranchPaths:
    """Joint paths of moves ``start[k] -> end[k]`` on the arm's branch slots.

    Parameters
    ----------
    kin : ArmKinematics
        An OPW arm with ``b = 0``, placed by its base and tool.
    start, end : (m, 4, 4) float
        TCP poses in the scene frame, mm.
    margins : Margins
        The singularity margins the proof keeps (those of the moves' decision).

    Examples
    --------
    >>> from robtest.arm.catalog import arm_by_name
    >>> from robtest.arm.kinematics import pose_matrices
    >>> kin = ArmKinematics(arm_by_name("abb_irb2400"))
    >>> down = [0, 1, 0, 0]
    >>> paths = BranchPaths(kin, pose_matrices([[900, -300, 600]], [down]),
    ...                     pose_matrices([[900, 300, 600]], [down]))
    >>> rows, slot = np.array([0]), np.array([0])
    >>> start, middle, end = (paths.points(rows, slot, np.array([t])) for t in (0.0, 0.5, 1.0))
    >>> bool(np.all(np.isinf(paths.rate_bounds(start, end))))   # the wrist's margin is not proved in one
    True
    >>> halves = np.vstack([paths.rate_bounds(start, middle), paths.rate_bounds(middle, end)])
    >>> bool(36.87 <= halves[:, 0].max() < 40), bool(np.all(np.isfinite(halves)))   # axis 1 turns 36.87 deg
    (True, True)
    """

    def __init__(self, kin: ArmKinematics, start, end, margins: Margins = Margins()):
        self.kin = kin
        self._ctx = _Context(kin, margins)
        start = np.asarray(start, dtype=float).reshape(-1, 4, 4)
        end = np.asarray(end, dtype=float).reshape(-1, 4, 4)
        # the speeds only set the moves' durations, which the rate bounds do not use
        self._mv = _moves(self._ctx, start, end, 1.0, 1.0, Resolution())

    @property
    def tcp_speed(self) -> np.ndarray:
        """``(m,)`` mm per unit t: the TCP's speed along each move (its length)."""
        return np.linalg.norm(self._mv.delta, axis=1)

    @property
    def turn_rate(self) -> np.ndarray:
        """``(m,)`` rad per unit t: the tool's constant rate of turn along each move."""
        return self._mv.theta

    def solve(self, move, t) -> np.ndarray:
        """``(n, 8, 6)`` IK of every slot of moves ``move`` at parameters ``t``."""
        return _solve(self._ctx, self._mv, np.asarray(move), np.asarray(t, dtype=float))

    def points(self, move, slot, t, joints=None) -> PathPoints:
        """The exact values of rows ``(move, slot)`` at parameters ``t`` (all ``(n,)``).

        ``joints`` ``(n, 8, 6)``: the IK there when already known (the scene's points).
        """
        move, slot = np.asarray(move), np.asarray(slot)
        t = np.asarray(t, dtype=float)
        if joints is None:
            joints = self.solve(move, t)
        smp = _evaluate(self._ctx, self._mv, move, t, np.asarray(joints, dtype=float), slot)
        return PathPoints(move, slot, t, smp.q[:, 0], smp)

    def rate_bounds(self, first: PathPoints, second: PathPoints) -> np.ndarray:
        """``(n, 6)`` deg per unit t: bounds of ``|dq_j/dt|`` on each row's interval
        ``[first.t, second.t]`` (``inf`` where the proof's margins do not hold on it)."""
        h = second.t - first.t
        _, _, m1, _ = _bounds(self._ctx, self._mv, first.move, h, first.samples, second.samples)
        return m1[:, 0]
