"""``robtest bench search``: configuration, runs and the Markdown report."""

import argparse

import pytest

from robtest.bench import search
from robtest.errors import RobtestError


def parse(*argv):
    parser = argparse.ArgumentParser()
    search.add_arguments(parser)
    return search.config_from_args(parser.parse_args(list(argv)))


def test_quick_and_explicit_configurations():
    assert parse("--quick") == search.QUICK
    config = parse("--sizes", "10,20", "--seeds", "2", "--time-limit", "3", "--methods", "ours,dfs")
    assert config == search.SearchBenchConfig((10, 20), 2, 3.0, ("ours", "dfs"))


@pytest.mark.parametrize("argv, message", [
    (("--sizes", "10,x"), "--sizes: expected numbers"),
    (("--sizes", "1"), "--sizes: every size must be >= 2"),
    (("--seeds", "0"), "--seeds: must be >= 1"),
    (("--time-limit", "0"), "--time-limit: must be > 0"),
    (("--methods", "ours,magic"), "--methods: unknown magic"),
])
def test_bad_options_are_errors(argv, message):
    with pytest.raises(RobtestError, match=message):
        parse(*argv)


def test_a_small_run_and_its_table():
    config = search.SearchBenchConfig(sizes=(9,), seeds=2, time_limit_s=10.0,
                                      methods=("ours", "plain-8", "dfs"))
    seen = []
    result = search.run_benchmark(config, on_run=seen.append)
    runs = result["runs"]
    assert len(runs) == len(seen) == 6
    # every method proves 9 points, and all agree on each seed's optimum
    for seed in (1, 2):
        costs = [r["cost"] for r in runs if r["seed"] == seed]
        assert all(r["status"] == "optimal" for r in runs)
        assert max(costs) - min(costs) <= 1e-2
    table = search.report(result)
    lines = table.splitlines()
    assert lines[0].startswith("| points | density | ours | plain-8 | dfs | ours vs plain-8 | dfs vs plain-8 |")
    row = lines[2].split(" | ")
    assert row[0] == "| 9"
    ours = sorted(r["time_s"] for r in runs if r["method"] == "ours")
    # the cell is the median of the two runs, as the runs file says
    assert row[2] == search._seconds(sum(ours) / 2)
    assert "Machine:" in table
