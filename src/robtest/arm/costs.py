"""The arm's cost of a move, from its certified joint path: joint travel and time.

Contract: each function of :data:`ARM_COSTS` takes the
:class:`~.moves.MoveResults` of some moves, the scene's
:class:`~.model.ArmCost` and the program's :class:`Pace`, and returns
``(m, 8) float``: the cost of each move on each branch slot (NaN where the
branch's path is not followed). A move and its reverse follow the same joint
path, so each cost is the same both ways.

- ``joint_travel``: ``sum_k weights[k] * travel[k]``, degrees, where
  ``travel`` is each joint's total variation along the move over the
  proof's samples (a lower bound of the true variation, exact for a joint
  that moves one way, as most do between two samples of the proof).
- ``time``: seconds. The path's cruise time ``cruise_s`` (the programmed
  pace, slowed wherever a joint's speed limit needs it when the arm slows
  down, or its acceleration limit when the arm states them: an upper bound
  from the proof's intervals) with the TCP leaving and reaching each point at
  rest (``fine`` points) at the program's acceleration ``a``: a trapezoid of
  the path's programmed length ``L = v T``, ``T_c + v_c / a`` when ``L >=
  v_c^2 / a`` with ``v_c = L / T_c``, else ``2 sqrt(L / a)``. Without a
  binding joint limit this is the simulator's duration of the move
  (:mod:`robtest.check.motion`); jerk, payload and corner zones are not
  modelled.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .model import ArmCost
from .moves import MoveResults

__all__ = ["Pace", "ARM_COSTS", "joint_travel_cost", "time_cost"]


@dataclass(frozen=True)
class Pace:
    """The program's motion settings a cost needs: TCP ``speed_mm_s`` and ``acceleration_mm_s2``."""

    speed_mm_s: float
    acceleration_mm_s2: float


def joint_travel_cost(results: MoveResults, cost: ArmCost, pace: Pace) -> np.ndarray:
    """``(m, 8)`` degrees: the weighted total variation of the joints along each move.

    Examples
    --------
    >>> from robtest.arm.catalog import arm_by_name
    >>> from robtest.arm.kinematics import ArmKinematics, pose_matrices
    >>> from robtest.arm.moves import decide_moves
    >>> kin = ArmKinematics(arm_by_name("abb_irb2400"))
    >>> r = decide_moves(kin, pose_matrices([[900, -300, 600]], [[0, 1, 0, 0]]),
    ...                  pose_matrices([[900, 300, 600]], [[0, 1, 0, 0]]), speed_mm_s=200)
    >>> # axes 1 and 6 turn 36.87 degrees each; axes 2, 3 and 5 go and come back as the reach shortens
    >>> round(float(joint_travel_cost(r, ArmCost("joint_travel"), Pace(200, 2000))[0, 0]), 2)
    92.06
    """
    weights = np.asarray(cost.weights, dtype=float)
    return np.einsum("msj,j->ms", results.travel, weights)


def time_cost(results: MoveResults, cost: ArmCost, pace: Pace) -> np.ndarray:
    """``(m, 8)`` seconds: each move's duration for the arm (see the module's contract).

    Examples
    --------
    >>> from robtest.arm.catalog import arm_by_name
    >>> from robtest.arm.kinematics import ArmKinematics, pose_matrices
    >>> from robtest.arm.moves import decide_moves
    >>> kin = ArmKinematics(arm_by_name("abb_irb2400"))
    >>> r = decide_moves(kin, pose_matrices([[900, -300, 600]], [[0, 1, 0, 0]]),
    ...                  pose_matrices([[900, 300, 600]], [[0, 1, 0, 0]]), speed_mm_s=200)
    >>> round(float(time_cost(r, ArmCost("time"), Pace(200, 2000))[0, 0]), 6)  # 600 mm at 200 mm/s + 0.1 s
    3.1
    """
    a = float(pace.acceleration_mm_s2)
    length = pace.speed_mm_s * results.duration_s[:, None]  # (m, 1): the programmed length
    cruise = results.cruise_s
    with np.errstate(divide="ignore", invalid="ignore"):
        v = length / cruise
        trapezoid = cruise + v / a
        triangle = 2.0 * np.sqrt(length / a)
    return np.where(length >= v * v / a, trapezoid, triangle)


#: Arm cost kind -> ``(results, cost, pace) -> (m, 8) float``.
ARM_COSTS: dict[str, Callable[[MoveResults, ArmCost, Pace], np.ndarray]] = {
    "joint_travel": joint_travel_cost,
    "time": time_cost,
}
