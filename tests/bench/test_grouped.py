"""Configuration-like grouped graphs for the search benchmark, and a small
grouped run of ``robtest bench search``."""

import numpy as np
import pytest

from oracle import best_loop_free_cost, random_graph
from robtest.bench import search
from robtest.bench.grouped import BRANCHES, NODES_PER_POINT, configuration_graph


def test_every_point_gets_nodes_on_branches_and_moves_keep_the_branch():
    points = random_graph(np.random.default_rng(5), 12, 0.8, symmetric=True)
    g = configuration_graph(points, seed=5)
    counts = np.bincount(g.groups, minlength=points.n)
    assert g.points == points.names and g.n_points == points.n
    assert counts.min() >= NODES_PER_POINT[0] and counts.max() <= NODES_PER_POINT[1]
    branch = g.configs[:, 3]
    assert branch.min() >= 0 and branch.max() < BRANCHES
    i, j = np.nonzero(g.arcs)
    assert (branch[i] == branch[j]).all()  # no move changes the branch
    base = points.cost[g.groups[i], g.groups[j]]
    assert np.isfinite(base).all()  # a move between nodes is a move between points
    ratio = g.cost[i, j] / base
    assert ratio.min() >= 1.0 and ratio.max() <= 1.5
    assert g.symmetric
    change = g.blockers.index("configuration change")
    assert ((g.blocked_by == change) == ~g.arcs & (branch[:, None] != branch[None, :])).all()
    again = configuration_graph(points, seed=5)
    assert np.array_equal(again.cost, g.cost, equal_nan=True) and again.names == g.names


def test_its_optimum_is_a_path_on_one_branch():
    points = random_graph(np.random.default_rng(2), 7, 0.9, symmetric=True)
    g = configuration_graph(points, seed=2)
    best = best_loop_free_cost(g.cost, groups=g.groups)
    branch = g.configs[:, 3]
    per_branch = []
    for b in range(BRANCHES):
        keep = branch == b
        if keep.any():
            sub = np.where(keep[:, None] & keep[None, :], g.cost, np.nan)
            per_branch.append(best_loop_free_cost(sub, groups=g.groups))
    assert best == pytest.approx(max(per_branch))


@pytest.mark.slow
def test_a_small_grouped_run_and_its_table():
    config = search.SearchBenchConfig(sizes=(8,), seeds=1, time_limit_s=20.0,
                                      methods=("ours", "plain-8"), families=("points", "grouped"))
    result = search.run_benchmark(config)
    runs = result["runs"]
    assert [(r["family"], r["method"]) for r in runs] == [
        ("points", "ours"), ("points", "plain-8"), ("grouped", "ours"), ("grouped", "plain-8")]
    assert all(r["status"] == "optimal" for r in runs)
    grouped = [r for r in runs if r["family"] == "grouped"]
    assert abs(grouped[0]["cost"] - grouped[1]["cost"]) <= 1e-2
    assert grouped[0]["nodes"] > 8
    table = search.report(result)
    assert "grouped: " in table and "| points | nodes | density | ours | plain-8 |" in table


def test_the_families_option():
    import argparse

    from robtest.cli.bench import search_arguments, search_config

    parser = argparse.ArgumentParser()
    search_arguments(parser)
    config = search_config(parser.parse_args(["--quick", "--families", "points,grouped"]))
    assert config.families == ("points", "grouped")
    assert search_config(parser.parse_args(["--quick"])).families == ("points",)
    with pytest.raises(SystemExit):  # argparse: an unknown family is a usage error, status 2
        parser.parse_args(["--families", "configs"])
