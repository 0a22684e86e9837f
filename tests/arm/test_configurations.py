"""Nodes per point, pair moves, and node-to-node arcs, checked against dense sampling."""

from __future__ import annotations

import numpy as np
from dense_moves import follow

from robtest.arm.catalog import arm_by_name
from robtest.arm.configurations import joint_windings, node_arcs, pair_moves, point_nodes
from robtest.arm.kinematics import ArmKinematics, pose_matrices
from robtest.arm.model import Margins
from robtest.arm.moves import winding_ok


def cell(n=6, seed=3):
    rng = np.random.default_rng(seed)
    at = np.column_stack([rng.uniform(600, 1200, n), rng.uniform(-500, 500, n), rng.uniform(300, 1000, n)])
    return pose_matrices(at, [[0, 1, 0, 0]] * n)


def test_windings_cover_every_turn_inside_the_limits():
    arm = arm_by_name("abb_irb2400")
    w = joint_windings([10, 0, 0, 0, 0, 350], arm.lower_deg, arm.upper_deg, 1.0)
    assert sorted(v[5] for v in w) == [-370.0, -10.0, 350.0]
    assert joint_windings([0, 109.5, 0, 0, 0, 0], arm.lower_deg, arm.upper_deg, 1.0) == []


def test_nodes_are_the_points_solutions_with_their_confdata():
    kin = ArmKinematics(arm_by_name("abb_irb2400"))
    tcp = cell()
    nodes = point_nodes(kin, tcp, Margins())
    assert len(nodes) > 0
    assert np.allclose(kin.tcp(nodes.joints)[:, :3, 3], tcp[nodes.point][:, :3, 3], atol=1e-6)
    assert np.array_equal(kin.slots(nodes.joints), nodes.slot)
    assert np.array_equal(nodes.config[:, 3], kin.confdata(nodes.joints)[:, 3])


def test_arcs_end_where_the_joint_path_ends_and_stay_inside():
    kin = ArmKinematics(arm_by_name("abb_irb2400"))
    tcp = cell()
    margins = Margins()
    nodes = point_nodes(kin, tcp, margins)
    pairs = pair_moves(kin, tcp, margins, 200, 500)
    arcs = node_arcs(kin, nodes, pairs, margins)
    assert len(arcs.source) > 0 and arcs.reverse.any() and (~arcs.reverse).any()
    arm = kin.arm
    for u, v in list(zip(arcs.source, arcs.target))[:12]:
        a, b = nodes.point[u], nodes.point[v]
        d = follow(kin, tcp[a], tcp[b], nodes.joints[u], margins, 200, 500, n=1500)
        assert not d.lost and d.limit >= 0 and d.shoulder >= 0 and d.wrist >= 0 and d.rate <= 1
        assert np.allclose(d.joints[-1], nodes.joints[v], atol=1e-4)
    # the reverse of a feasible arc, from its end, is feasible and comes back
    k = int(arcs.pair[0])
    ok, end = winding_ok(pairs.results, [k], [nodes.slot[arcs.source[0]]], [nodes.joints[arcs.target[0]]],
                         arm.lower_deg, arm.upper_deg, margins.joint_deg, reverse=[not arcs.reverse[0]])
    assert ok[0] and np.allclose(end[0], nodes.joints[arcs.source[0]], atol=1e-6)
