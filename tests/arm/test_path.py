"""A trajectory's joint path checked again with the arm alone: what it accepts, what it refuses and why."""

from __future__ import annotations

import numpy as np
import pytest

from robtest.arm.catalog import arm_by_name
from robtest.arm.configurations import pair_moves, point_nodes
from robtest.arm.kinematics import ArmKinematics, pose_matrices
from robtest.arm.model import ArmSetup, Margins
from robtest.arm.path import check_joint_path
from robtest.errors import PathError

SETUP = ArmSetup(arm_by_name("abb_irb2400"))
KIN = ArmKinematics.of(SETUP)
DOWN = [0, 1, 0, 0]
TCP = pose_matrices([[900, -300, 600], [900, 300, 600], [1100, 0, 800]], [DOWN] * 3)


def followed_path():
    """Joints of the three waypoints on one branch, each move's end taken from the proof."""
    pairs = pair_moves(KIN, TCP, Margins(), 200, 500)
    nodes = point_nodes(KIN, TCP, Margins())
    q0 = nodes.joints[(nodes.point == 0) & (nodes.slot == 0)][0]
    k01 = list(zip(pairs.first, pairs.second)).index((0, 1))
    k12 = list(zip(pairs.first, pairs.second)).index((1, 2))
    q1 = q0 + pairs.results.change[k01, 0]
    q2 = q1 + pairs.results.change[k12, 0]
    return np.array([q0, q1, q2])


def test_a_followed_path_is_accepted():
    check_joint_path(SETUP, TCP, followed_path(), 200, 500, names=["a", "b", "c"])
    check_joint_path(SETUP, TCP[:1], followed_path()[:1], 200, 500)  # one waypoint, no move


BROKEN = {
    "another turn": (lambda q: q + [[0] * 6, [0] * 6, [0, 0, 0, 0, 0, 360]],
                     "move 1 (b -> c): ends at joint 6"),
    "another branch": (lambda q: np.vstack([q[:2], KIN.solve(TCP[2:])[0, 4]]),
                       "move 1 (b -> c): changes the branch (slot 0 to 4)"),
    "not the pose": (lambda q: q + [[0] * 6, [1, 0, 0, 0, 0, 0], [0] * 6], "waypoint 'b': its joints place the TCP"),
    "beyond a limit": (lambda q: q + [[0] * 6, [0] * 6, [0, 0, 0, 360, 0, 0]], "waypoint 'c': joint 4 = "),
}


@pytest.mark.parametrize("case", list(BROKEN), ids=list(BROKEN))
def test_a_broken_path_says_where_and_why(case):
    change, message = BROKEN[case]
    with pytest.raises(PathError, match=message.replace("(", r"\(").replace(")", r"\)")):
        check_joint_path(SETUP, TCP, change(followed_path()), 200, 500, names=["a", "b", "c"])


def test_a_move_too_fast_for_the_arm_is_refused():
    with pytest.raises(PathError, match="blocked on its branch: joint"):
        far = pose_matrices([[400, 70, 1200], [-400, 70, 1200]], [DOWN] * 2)
        q = KIN.solve(far)[:, 0]
        check_joint_path(SETUP, far, q, 1000, 500)
