"""The Graph record: point graphs as the contract says, grouped graphs (several
nodes per point) with their helpers, their checks and their graph file."""

import json

import numpy as np
import pytest

from oracle import graph_from_costs, random_grouped_graph
from robtest.graph.model import Graph, symmetric_costs
from robtest.io import json_text

N = np.nan


def grouped():
    """Points a (nodes a/0, a/1) and b (node b/0); arcs a/0 -> b/0 (3), b/0 -> a/1 (4)."""
    cost = np.full((3, 3), N)
    cost[0, 2], cost[2, 1] = 3.0, 4.0
    blocked = np.where(np.isnan(cost), 1, -1)
    blocked[1, 2] = 0  # a zone blocks a/1 -> b/0
    return Graph(
        names=("a/0", "a/1", "b/0"),
        positions=np.array([[0.0, 0, 0], [0, 0, 0], [100, 0, 0]]),
        cost=cost,
        blocked_by=blocked,
        blockers=("wall", "cost"),
        groups=np.array([0, 0, 1]),
        points=("a", "b"),
        joints=np.arange(18.0).reshape(3, 6),
        configs=np.array([[0, 0, 0, 0], [0, -1, 0, 1], [1, 0, 0, 0]]),
    )


def test_a_point_graph_is_its_own_grouping():
    g = graph_from_costs(np.array([[N, 1.0], [2.0, N]]))
    assert not g.grouped
    assert g.n == g.n_points == 2
    assert g.point_names == g.names == ("p0", "p1")
    assert g.point_of.tolist() == [0, 1]
    assert g.group(1) == 1 and g.nodes_of(1).tolist() == [1]
    assert g.point_index("p1") == g.index("p1") == 1


def test_grouped_helpers_name_points_and_nodes():
    g = grouped()
    assert g.grouped and g.n == 3 and g.n_points == 2
    assert g.point_names == ("a", "b")
    assert g.point_of.tolist() == [0, 0, 1]
    assert [g.group(k) for k in range(3)] == [0, 0, 1]
    assert g.nodes_of(0).tolist() == [0, 1] and g.nodes_of(1).tolist() == [2]
    assert g.point_index("b") == 1 and g.index("a/1") == 1
    with pytest.raises(KeyError):
        g.point_index("a/1")
    assert g.n_arcs == 2 and g.density == pytest.approx(2 / 6)


def test_point_graph_file_is_unchanged():
    g = graph_from_costs(np.array([[N, 1.5], [N, N]]))
    assert g.to_dict() == {
        "robtest": 1,
        "points": ["p0", "p1"],
        "arcs": [["p0", "p1", 1.5]],
        "blocked": [["p1", "p0", "cost"]],
    }


def test_grouped_graph_file_lists_nodes_with_their_point():
    data = grouped().to_dict()
    assert data["points"] == ["a", "b"]
    assert data["nodes"] == [
        {"name": "a/0", "point": "a", "joints": [0.0, 1.0, 2.0, 3.0, 4.0, 5.0], "config": [0, 0, 0, 0]},
        {"name": "a/1", "point": "a", "joints": [6.0, 7.0, 8.0, 9.0, 10.0, 11.0], "config": [0, -1, 0, 1]},
        {"name": "b/0", "point": "b", "joints": [12.0, 13.0, 14.0, 15.0, 16.0, 17.0], "config": [1, 0, 0, 0]},
    ]
    assert data["arcs"] == [["a/0", "b/0", 3.0], ["b/0", "a/1", 4.0]]
    assert ["a/1", "b/0", "wall"] in data["blocked"]
    assert len(data["arcs"]) + len(data["blocked"]) == 3 * 2
    assert json.loads(json_text(data)) == data  # writable as the graph file


def test_grouped_graph_file_without_joints_has_name_and_point_only():
    g = random_grouped_graph(np.random.default_rng(3), 4, max_nodes=3)
    nodes = g.to_dict()["nodes"]
    assert [set(n) for n in nodes] == [{"name", "point"}] * g.n
    assert [n["point"] for n in nodes] == [g.point_names[p] for p in g.point_of]


@pytest.mark.parametrize(
    "change, message",
    [
        ({"groups": np.array([0, 1])}, r"groups must be \(3,\) int"),
        ({"groups": np.array([0.0, 0.0, 1.0])}, "groups must be"),
        ({"groups": np.array([0, 0, 2])}, "groups must index the 2 points"),
        ({"groups": None}, "points given without groups"),
        ({"joints": np.zeros((3, 5))}, r"joints must be \(3, 6\)"),
        ({"configs": np.zeros((2, 4))}, r"configs must be \(3, 4\)"),
    ],
)
def test_inconsistent_groups_are_refused(change, message):
    g = grouped()
    fields = {k: getattr(g, k) for k in ("names", "positions", "cost", "blocked_by", "blockers",
                                         "groups", "points", "joints", "configs")}
    fields.update(change)
    with pytest.raises(ValueError, match=message):
        Graph(**fields)


def test_symmetric_costs_compares_arcs_and_costs_both_ways():
    assert symmetric_costs(np.array([[N, 2.0], [2.0, N]]))
    assert not symmetric_costs(np.array([[N, 2.0], [N, N]]))
    assert not symmetric_costs(np.array([[N, 2.0], [3.0, N]]))
    assert graph_from_costs(np.array([[N, 2.0], [2.0, N]])).symmetric
