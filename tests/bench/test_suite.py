"""``bench suite``: a small run's figures recomputed from the run itself, and its report."""

import pytest

from robtest.bench import suite


@pytest.mark.slow
def test_a_small_run_and_its_report():
    config = suite.SuiteBenchConfig(points=10, k=2, time_limit_s=3.0, cover_points=12,
                                    cover_time_limit_s=5.0, optimum_time_limit_s=5.0)
    f = suite.measure(config)
    k = f["k_trajectories"]
    assert k["most"] == 2 * (k["points"] - 1) and k["optimum"]["status"] == "optimal"
    for name in ("ours", "greedy", "repeat"):
        m = k["methods"][name]
        assert m["covered"] <= min(k["most"], k["reachable"])
        assert m["coverage"] == pytest.approx(m["covered"] / k["most"], abs=1e-6)
        assert all(q <= 1 + 1e-9 for q in m["qualities"])
        assert m["ratio_to_repeat"] == pytest.approx(m["covered"] / k["methods"]["repeat"]["covered"], abs=1e-3)
    # ours keeps each path at 90% of the proved optimum and covers no less than the greedy steps alone
    assert k["methods"]["ours"]["min_quality"] >= 0.9 - 1e-6
    assert k["methods"]["ours"]["covered"] >= k["methods"]["greedy"]["covered"]
    u = f["until_covered"]
    assert u["covered_share"] == 1.0 and u["count"] >= u["lower_bound"] >= 1
    text = suite.report(f)
    assert "K = 2" in text and f"{u['count']} trajectories, lower bound {u['lower_bound']}" in text
    assert "load average" in text
