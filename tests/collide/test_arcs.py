"""The link check as an arc filter of the configuration graph: per node arc, decided once per path."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from robtest.arm.configurations import node_arcs, pair_moves, point_nodes
from robtest.arm.kinematics import ArmKinematics, pose_matrices
from robtest.arm.rates import BranchPaths
from robtest.collide.arcs import LinkFilter
from robtest.collide.sweep import sweep_moves
from robtest.scene import scene_from_dict

SCENE = {
    "robtest": 1,
    "workspace": {"sphere": {"center": [0, 0, 600], "radius": 2500}},
    "arm": "abb_irb2400",
    "tool": {"at": [0, 0, 150]},
    "clearance": 5,
    "zones": [{"name": "lamp", "sphere": {"center": [700, 0, 1236], "radius": 40}},
              {"name": "table", "box": {"min": [600, -800, -100], "max": [1300, 800, 400]}}],
    "points": [{"name": "a", "at": [900, -300, 600]}, {"name": "b", "at": [900, 300, 600]},
               {"name": "c", "at": [1100, 0, 450]}, {"name": "d", "at": [700, -500, 800]}],
}


def _batch(scene):
    """Every node arc the arm accepts, as the configuration graph hands them to its filters."""
    kin = ArmKinematics.of(scene.arm)
    tcp = pose_matrices(scene.positions, [p.orientation or scene.program.orientation for p in scene.points])
    nodes = point_nodes(kin, tcp, scene.arm.margins)
    pairs = pair_moves(kin, tcp, scene.arm.margins, 200, 500)
    arcs = node_arcs(kin, nodes, pairs, scene.arm.margins)
    i, j = nodes.point[arcs.source], nodes.point[arcs.target]
    return SimpleNamespace(scene=scene, kin=kin, graph_nodes=nodes, source=arcs.source, target=arcs.target,
                           start_tcp=tcp[i], end_tcp=tcp[j], start_joints=nodes.joints[arcs.source],
                           end_joints=nodes.joints[arcs.target], slot=nodes.slot[arcs.source], move=arcs.pair,
                           reverse=arcs.reverse, results=pairs.results), tcp, pairs


def test_the_filter_names_the_link_and_the_zone_and_decides_each_path_once():
    scene = scene_from_dict(SCENE)
    batch, tcp, pairs = _batch(scene)
    links = LinkFilter(scene)
    verdict = links(batch)
    assert len(verdict) == len(batch.move) > 20
    reasons = [links.reasons[v] if v >= 0 else "ok" for v in verdict]
    ab = [r for r, m in zip(reasons, batch.move) if {pairs.first[m], pairs.second[m]} == {0, 1}]
    assert ab and set(ab) == {"forearm hits lamp"}  # a -> b passes under the lamp, both ways
    assert "ok" in reasons
    # the two directions of a path and every winding of its nodes agree
    by_path = {}
    for m, s, v in zip(batch.move.tolist(), batch.slot.tolist(), verdict.tolist()):
        by_path.setdefault((m, s), set()).add(v)
    assert all(len(v) == 1 for v in by_path.values())
    assert int(links.counts.sum()) == len(by_path)  # each path decided once
    # the same verdicts as the sweep asked directly, path by path
    model = links.model
    zones = [(z.name, z.shape) for z in scene.zones]
    keys = sorted(by_path)
    move = np.array([k[0] for k in keys])
    slot = np.array([k[1] for k in keys])
    paths = BranchPaths(batch.kin, tcp[pairs.first], tcp[pairs.second], scene.arm.margins)
    direct = sweep_moves(model, paths, move, slot, zones, scene.clearance)
    names = [z for z, _ in zones]
    for r, key in enumerate(keys):
        expected = direct.reason(r, model, names)
        got = by_path[key].pop()
        assert (links.reasons[got] if got >= 0 else "ok") == expected


def test_the_reasons_list_every_link_against_every_zone_and_link():
    links = LinkFilter(scene_from_dict(SCENE))
    assert "forearm hits lamp" in links.reasons and "tool hits base" in links.reasons
    assert "wrist hits table (undecided at 1 mm)" in links.reasons
    assert len(set(links.reasons)) == len(links.reasons)
