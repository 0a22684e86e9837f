"""The LKH-3 peer of ``bench search``: its reduction gives the Held-Karp optimum on small graphs,
its paths pass the validator, and the benchmark skips it with a message when elkai is absent."""

import numpy as np
import pytest
from oracle import best_loop_free_cost, graph_from_costs, random_graph

from robtest.bench import lkh, search
from robtest.errors import BenchConfigError
from robtest.solve import SearchOptions
from robtest.solve.validate import check_path


@pytest.mark.parametrize("seed", range(6))
def test_on_complete_graphs_the_peer_finds_the_held_karp_optimum(seed):
    pytest.importorskip("elkai")
    graph = random_graph(np.random.default_rng(seed), 9, 1.0, symmetric=seed % 2 == 0)
    path, stats = lkh.lkh_path(graph.cost, 0.2, seed=1)
    cost = check_path(graph, path, SearchOptions())
    assert cost == pytest.approx(best_loop_free_cost(graph.cost), abs=0.1)  # 0.01 per arc rounding
    assert stats["chains"] == 1


def test_a_tour_through_a_missing_arc_is_cut_into_a_valid_path():
    pytest.importorskip("elkai")
    # two cliques joined by nothing: no path visits every point
    cost = np.full((8, 8), np.nan)
    for part in (range(4), range(4, 8)):
        for i in part:
            for j in part:
                if i != j:
                    cost[i, j] = 1.0 + i + j

    graph = graph_from_costs(cost)
    path, stats = lkh.lkh_path(cost, 0.2)
    assert stats["chains"] == 2
    assert check_path(graph, path, SearchOptions()) == pytest.approx(best_loop_free_cost(cost))


def test_an_absent_peer_is_skipped_with_a_message(monkeypatch):
    monkeypatch.setattr(lkh, "available", lambda: False)
    told = []
    config = search.SearchBenchConfig(sizes=(6,), seeds=1, time_limit_s=1.0, methods=("dfs",), peers=("lkh",))
    result = search.run_benchmark(config, on_skip=told.append)
    assert told == [result["skipped"]["lkh"]] and "elkai is not installed" in told[0]
    assert [r["method"] for r in result["runs"]] == ["dfs"]
    assert told[0] in search.report(result)


def test_an_unknown_peer_is_refused():
    with pytest.raises(BenchConfigError, match="peers: unknown magic; known: lkh"):
        search.run_benchmark(search.SearchBenchConfig(peers=("magic",)))


@pytest.mark.slow
def test_the_side_by_side_table_compares_best_costs():
    pytest.importorskip("elkai")
    config = search.SearchBenchConfig(sizes=(12,), seeds=1, time_limit_s=2.0, methods=("ours",), peers=("lkh",))
    result = search.run_benchmark(config)
    ours, peer = result["runs"]
    assert (ours["method"], peer["method"]) == ("ours", "lkh")
    assert ours["status"] == "optimal" and peer["cost"] <= ours["cost"] + 1e-2
    table = search.report(result)
    assert "| points | seed | ours best | ours gap to own bound | ours time | lkh best | lkh time | ours vs lkh |" in table
    assert f"| 12 | 1 | {ours['cost']:.1f} | 0.0000% |" in table
