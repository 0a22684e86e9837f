"""The configuration graph: every blocking reason on hand-made moves, every arc against dense sampling."""

from __future__ import annotations

import json
import os
from importlib.resources import files

import numpy as np
import pytest
from dense_moves import follow
from scipy.spatial.transform import Rotation

import robtest.graph.arm as arm_graph
from robtest.arm.kinematics import ArmKinematics, poses_from_matrices
from robtest.arm.moves import arm_blockers
from robtest.errors import SceneError
from robtest.graph.arm import ArcFilter, default_arc_filters, scene_poses
from robtest.graph.build import build_graph
from robtest.io import json_text
from robtest.scene import load_scene, scene_from_dict

DOWN = [0.0, 1.0, 0.0, 0.0]
CELL = files("robtest") / "examples" / "cell_irb2400.yaml"
# the IRB 2400's OPW set with wide limits: folded elbows and long swings stay inside them
WIDE = {"opw": {"a1": 100, "a2": -135, "b": 0, "c1": 615, "c2": 705, "c3": 755, "c4": 85},
        "offsets": [0, 0, -90, 0, 0, 0], "limits": {"lower": [-270] * 6, "upper": [270] * 6},
        "speeds": [150, 150, 150, 360, 360, 450]}


def arm_scene(points, **extra):
    """A scene of the IRB 2400 (unless ``arm`` says otherwise) with ``points`` ``[(at, orientation)]``."""
    data = {"robtest": 1, "workspace": {"sphere": {"center": [0, 0, 600], "radius": 3000}},
            "points": [{"name": f"p{i}", "at": [float(v) for v in at],
                        **({} if q is None else {"orientation": [float(v) for v in q]})}
                       for i, (at, q) in enumerate(points)],
            "arm": "abb_irb2400", **extra}
    return scene_from_dict(data)


def same_slot_verdicts(graph, a=0, b=1):
    """``{blocker or 'arc': count}`` over node pairs of points a -> b on the same branch slot."""
    kin = ArmKinematics(arm_by_name_of(graph))
    slots = kin.slots(graph.joints)
    out = {}
    for u in graph.nodes_of(a):
        for v in graph.nodes_of(b):
            if slots[u] == slots[v]:
                code = graph.blocked_by[u, v]
                key = "arc" if code < 0 else graph.blockers[code]
                out[key] = out.get(key, 0) + 1
    return out


def arm_by_name_of(graph):
    return graph.arm.arm


def build(scene, **kw):
    g = build_graph(scene, **kw)
    object.__setattr__(g, "arm", scene.arm)  # for the helper above: the arm these joints are of
    return g


def fk_points(joints):
    at, q = poses_from_matrices(ArmKinematics(arm_scene([([900, 0, 600], DOWN)]).arm.arm).tcp(np.array(joints, float)))
    return list(zip(at, q))


def turned(theta_deg):
    """The tool turned about y by ``theta`` from pointing down."""
    down = Rotation.from_quat(DOWN, scalar_first=True)
    return (Rotation.from_rotvec([0, -np.radians(theta_deg), 0]) * down).as_quat(scalar_first=True)


def on_circle(deg):
    return [900 * np.cos(np.radians(deg)), 900 * np.sin(np.radians(deg)), 900]


# each: the scene's points and sections, the reason of the move p0 -> p1 on its branches
REASONS = {
    "shoulder singularity": dict(points=[([400, 0, 900], DOWN), ([-400, 30, 900], DOWN)], program={"speed": 200}),
    "wrist singularity": dict(points=fk_points([[0, 10, 10, 0, 20, 0], [0, 10, 10, 0, -20, 0]]),
                              program={"speed": 100}),
    "elbow singularity": dict(points=[([175, -400, 530], DOWN), ([175, 400, 530], DOWN)], arm=WIDE,
                              program={"speed": 200}),
    # the tool 700 mm long swings the wrist centre beyond the arm's reach half way
    "unreachable": dict(points=[([900, 0, 615], turned(35)), ([900, 0, 615], turned(145))], arm=WIDE,
                        tool={"at": [0, 0, 700]}, program={"speed": 200}, kinematics={"joint_speed": "slow"}),
    "joint 1 limit": dict(points=[(on_circle(170), DOWN), (on_circle(-170), DOWN)], program={"speed": 200}),
    "joint 1 speed": dict(points=[([400, 70, 1200], DOWN), ([-400, 70, 1200], DOWN)], program={"speed": 1000},
                          kinematics={"shoulder_margin": 40}),
}


@pytest.mark.parametrize("reason", list(REASONS))
def test_each_reason_of_the_arm_blocks_its_hand_made_move(reason):
    case = dict(REASONS[reason])
    scene = arm_scene(case.pop("points"), **case)
    g = build(scene)
    assert reason in g.blockers
    verdicts = same_slot_verdicts(g)
    assert verdicts.get(reason, 0) > 0, verdicts
    # the reverse move follows the same path: the same reasons
    assert same_slot_verdicts(g, 1, 0) == verdicts


def test_zones_the_cost_and_other_branches_block_too():
    points = [([900, -300, 600], DOWN), ([900, 300, 600], DOWN), ([1000, 0, 900], DOWN)]
    post = [{"name": "post", "cylinder": {"from": [900, 0, 0], "to": [900, 0, 700], "radius": 40}}]
    scene = arm_scene(points, zones=post, program={"speed": 200})
    g = build(scene)
    u, v = g.nodes_of(0), g.nodes_of(1)
    assert np.all(g.blocked_by[np.ix_(u, v)] == g.blockers.index("post"))
    # two nodes of one point are no move
    assert np.all(g.blocked_by[np.ix_(u, u)] == g.blockers.index("cost"))
    # between p0 and p2 (free): an arc only to the node on the same slot with the path's end winding,
    # every other node of p2 is another configuration
    kin = ArmKinematics(scene.arm.arm)
    slots = kin.slots(g.joints)
    for a in g.nodes_of(0):
        for b in g.nodes_of(2):
            code = g.blocked_by[a, b]
            if slots[a] != slots[b]:
                assert g.blockers[code] == "configuration change"
        ends = [b for b in g.nodes_of(2) if g.blocked_by[a, b] < 0]
        assert len(ends) <= 1
        if ends:
            others = [b for b in g.nodes_of(2) if slots[b] == slots[a] and b != ends[0]]
            assert all(g.blockers[g.blocked_by[a, b]] == "configuration change" for b in others)
    table = {"matrix": [[None, 1, None], [1, None, 2], [3, 2, None]]}
    g = build(arm_scene(points, cost=table, program={"speed": 200}))
    u, w = g.nodes_of(0), g.nodes_of(2)
    assert not g.arcs[np.ix_(u, w)].any()
    assert "cost" in {g.blockers[c] for c in g.blocked_by[np.ix_(u, w)].ravel()}
    assert g.arcs[np.ix_(w, u)].any() and np.all(g.cost[np.ix_(w, u)][g.arcs[np.ix_(w, u)]] == 3)


def test_the_graph_file_names_nodes_and_the_arms_reasons():
    scene = load_scene(CELL)
    g = build_graph(scene)
    data = json.loads(json_text(g.to_dict()))
    assert data["points"] == list(scene.names)
    assert [n["point"] for n in data["nodes"]] == [scene.names[i] for i in g.point_of]
    assert all(n["name"].startswith(n["point"] + "/") for n in data["nodes"])
    reasons = {r for _, _, r in data["blocked"]}
    links = set(default_arc_filters(scene)[0].reasons)
    assert reasons <= set(arm_blockers()) | {z.name for z in scene.zones} | {"workspace", "cost"} | links
    assert {"configuration change", "robot", "cost"} <= reasons and any(r.endswith(" limit") for r in reasons)
    node = {n["name"]: n for n in data["nodes"]}
    for a, b, c in data["arcs"][:20]:
        assert node[a]["point"] != node[b]["point"] and c > 0
    kin = ArmKinematics.of(scene.arm)
    assert np.allclose(kin.tcp(g.joints)[:, :3, 3], scene.positions[g.point_of], atol=1e-6)
    assert np.array_equal(g.configs, kin.confdata(g.joints))


def test_the_configuration_graph_is_symmetric_with_a_symmetric_cost():
    g = build_graph(load_scene(CELL))
    assert g.symmetric and g.n_arcs > 0


@pytest.mark.slow
def test_every_arc_of_the_bundled_cell_is_followed_by_an_independent_ik():
    scene = load_scene(CELL)
    g = build_graph(scene, arc_filters=())  # the reference knows nothing of the links
    kin = ArmKinematics.of(scene.arm)
    tcp = scene_poses(scene)
    margins = scene.arm.margins
    u, v = np.nonzero(g.arcs)
    for a, b in zip(u, v):
        i, j = g.point_of[a], g.point_of[b]
        d = follow(kin, tcp[i], tcp[j], g.joints[a], margins, 500, 500, n=1200)
        assert not d.lost and d.jump < 5
        assert min(d.limit, d.shoulder, d.elbow, d.wrist) >= -1e-6 and d.rate <= 1.03
        assert np.allclose(d.joints[-1], g.joints[b], atol=1e-3)


def test_some_arcs_of_the_bundled_cell_against_an_independent_ik():
    scene = load_scene(CELL)
    g = build_graph(scene)
    kin = ArmKinematics.of(scene.arm)
    tcp = scene_poses(scene)
    u, v = np.nonzero(g.arcs)
    pick = np.random.default_rng(5).choice(len(u), size=25, replace=False)
    for a, b in zip(u[pick], v[pick]):
        d = follow(kin, tcp[g.point_of[a]], tcp[g.point_of[b]], g.joints[a], scene.arm.margins, 500, 500, n=800)
        assert not d.lost and min(d.limit, d.shoulder, d.elbow, d.wrist) >= -1e-6 and d.rate <= 1.03
        assert np.allclose(d.joints[-1], g.joints[b], atol=1e-3)


def test_an_arc_filter_blocks_with_its_own_reason():
    scene = load_scene(CELL)
    plain = build_graph(scene, arc_filters=())  # the arm's decision alone, without the link check
    seen = []

    def low_moves(batch):
        seen.append(batch)
        # the filter sees the arcs with their end points, joints and the proof's path
        assert np.allclose(batch.start_joints, batch.graph_nodes.joints[batch.source])
        assert np.allclose(batch.start_tcp[:, :3, 3], scene.positions[batch.graph_nodes.point[batch.source]])
        below = (batch.start_tcp[:, 2, 3] < 400) & (batch.end_tcp[:, 2, 3] < 400)
        return np.where(below, 0, -1)

    g = build_graph(scene, arc_filters=[ArcFilter(("low move",), low_moves)])
    assert len(seen) == 1 and len(seen[0].source) == plain.n_arcs
    low = g.blockers.index("low move")
    z = scene.positions[g.point_of, 2]
    assert np.all((g.blocked_by == low) == (plain.arcs & (z[:, None] < 400) & (z[None, :] < 400)))
    names = np.array(g.blockers)[g.blocked_by[~plain.arcs]]
    assert g.n_arcs < plain.n_arcs and np.array_equal(names, np.array(plain.blockers)[plain.blocked_by[~plain.arcs]])
    assert np.isnan(g.cost[g.blocked_by == low]).all()


def test_arm_costs_beyond_the_bound_are_refused_where_the_cost_is(monkeypatch, tmp_path):
    path = tmp_path / "cell.yaml"
    path.write_text(CELL.read_text().replace("clearance: 20", "clearance: 20\ncost: joint_travel"))
    scene = load_scene(path)
    monkeypatch.setattr(arm_graph, "MAX_COST", 100.0)
    with pytest.raises(SceneError) as info:
        build_graph(scene)
    line = next(k for k, text in enumerate(path.read_text().splitlines(), 1) if text.startswith("cost:"))
    assert info.value.problems[0].startswith(f"{path}:{line}: cost: the joint_travel costs of all moves add up to ")


def test_the_graphs_arcs_are_those_of_the_plain_node_by_node_reference():
    from robtest.arm.configurations import node_arcs, pair_moves, point_nodes
    from robtest.scene.program import speed_mm_s

    scene = load_scene(CELL)
    g = build_graph(scene, arc_filters=())  # the reference knows nothing of the links
    kin = ArmKinematics.of(scene.arm)
    tcp = scene_poses(scene)
    margins = scene.arm.margins
    nodes = point_nodes(kin, tcp, margins)
    arcs = node_arcs(kin, nodes, pair_moves(kin, tcp, margins, speed_mm_s(scene.program.speed), 500), margins)

    def key(point, joints):
        return int(point), tuple(np.round(joints, 6))

    graph_nodes = {key(p, q): k for k, (p, q) in enumerate(zip(g.point_of, g.joints))}
    reference = set()
    for u, v in zip(arcs.source, arcs.target):
        a, b = key(nodes.point[u], nodes.joints[u]), key(nodes.point[v], nodes.joints[v])
        if a in graph_nodes and b in graph_nodes:  # the graph drops configurations within a singularity margin
            if scene.zones and g.blockers[g.blocked_by[graph_nodes[a], graph_nodes[b]]] in {z.name for z in scene.zones}:
                continue  # a zone blocks the segment first
            reference.add((graph_nodes[a], graph_nodes[b]))
    assert set(zip(*np.nonzero(g.arcs))) == reference


def test_the_graph_does_not_depend_on_how_the_work_is_cut(monkeypatch):
    scene = load_scene(CELL)
    whole = build_graph(scene)
    monkeypatch.setattr(arm_graph, "MOVES_PER_BATCH", 7)
    monkeypatch.setattr(arm_graph, "_BLOCK_PAIRS", 50)
    cut = build_graph(scene)
    assert np.array_equal(cut.blocked_by, whole.blocked_by)
    assert np.array_equal(cut.cost, whole.cost, equal_nan=True)
    assert cut.zone_stats[-1].free == whole.zone_stats[-1].free


# -- time: the arm's build in batches, stopped by its deadline or a stop request -------------------


def _cell():
    return load_scene(CELL)


def test_the_link_filter_in_small_batches_gives_the_same_graph():
    from robtest.io import json_bytes, json_chunks

    scene = _cell()
    calls = []
    links = default_arc_filters(scene)[0]
    counted = ArcFilter(links.reasons, lambda batch: calls.append(len(batch.source)) or links.check(batch))
    whole = build_graph(scene)
    parts = arm_graph.ARCS_PER_FILTER_BATCH
    try:
        arm_graph.ARCS_PER_FILTER_BATCH = 7  # a move's arcs are still never cut
        cut = build_graph(scene, arc_filters=[counted])
    finally:
        arm_graph.ARCS_PER_FILTER_BATCH = parts
    assert len(calls) > 1 and max(calls) < 7 + 2 * 8 * 8  # many batches, none beyond one move's arcs more
    assert np.array_equal(whole.blocked_by, cut.blocked_by)
    assert np.array_equal(whole.cost, cut.cost, equal_nan=True)
    # the graph file written in blocks of rows is the file of the whole lists
    assert b"".join(json_chunks(cut.file_data())) == json_bytes(cut.to_dict())


def test_a_stop_request_ends_the_arm_moves_after_their_first_batch(monkeypatch):
    import threading

    from robtest.errors import BuildStopped

    monkeypatch.setattr(arm_graph, "MOVES_PER_BATCH", 5)
    stop = threading.Event()
    stop.set()
    with pytest.raises(BuildStopped) as caught:
        build_graph(_cell(), stop=stop)
    assert caught.value.what == "arm moves" and caught.value.done == 5 < caught.value.total


def test_a_stop_request_ends_the_link_checks_between_batches(monkeypatch):
    import threading

    from robtest.errors import BuildStopped

    stop = threading.Event()
    seen = []

    def keep_all(batch):  # a filter that asks to stop once it has seen one batch
        seen.append(len(batch.source))
        stop.set()
        return np.full(len(batch.source), -1)

    monkeypatch.setattr(arm_graph, "ARCS_PER_FILTER_BATCH", 10)
    with pytest.raises(BuildStopped) as caught:
        build_graph(_cell(), arc_filters=[ArcFilter(("never",), keep_all)], stop=stop)
    # one batch per core was in flight: those alone were checked, the first counted as done
    assert caught.value.what == "link checks" and 1 <= len(seen) <= (os.cpu_count() or 1)
    assert caught.value.done in seen and caught.value.done < caught.value.total


def test_a_deadline_in_the_arm_stage_gives_status_unknown_with_how_long_it_needs(monkeypatch, capsys):
    import time

    from robtest.cli import main
    from robtest.plan import plan_scene, search_spec_with

    monkeypatch.setattr(arm_graph, "MOVES_PER_BATCH", 3)
    real = arm_graph.decide_moves

    def slow(*args, **kw):  # each batch of moves as slow as a large cell's
        time.sleep(0.05)
        return real(*args, **kw)

    monkeypatch.setattr(arm_graph, "decide_moves", slow)
    scene = _cell()
    plan, graph = plan_scene(scene, search_spec_with(scene.search, time_limit_s=0.2))
    assert graph is None and plan.status == "unknown" and not plan.interrupted and not plan.path
    assert plan.stats["graph_stage"] == "arm moves"
    assert 0 < plan.stats["graph_pairs_done"] < plan.stats["graph_pairs"]
    assert plan.stats["graph_estimate_s"] > 0.2
    assert main(["plan", str(CELL), "--time-limit", "0.2", "-q"]) == 0
    err = capsys.readouterr().err
    assert "unknown: the graph alone needs about" in err and "here up to its arm moves" in err
    assert "--time-limit" in err
