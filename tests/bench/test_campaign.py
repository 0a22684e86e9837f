"""robtest bench campaign, tiny: both sides agree and every figure is there."""

from __future__ import annotations

import pytest

from robtest.bench.campaign import CampaignBenchConfig, bench_campaign, report_markdown
from robtest.graph.columnar import row_ranges


@pytest.mark.slow
def test_the_benchmark_measures_both_sides_of_the_same_work():
    pytest.importorskip("distributed")
    config = CampaignBenchConfig(scenes=4, points=(6, 7), graph_points=300, job_pairs=5_000)
    figures = bench_campaign(config)
    tasks, graph = figures["tasks"], figures["graph"]
    assert tasks["recorded"] == tasks["agree"] == 4 and tasks["failed"] == 0
    assert tasks["serial_s"] > 0 and tasks["cluster_s"] > 0 and tasks["speedup"] > 0
    assert graph["same_file"] and graph["same_arcs"] and graph["ranges"] == len(row_ranges(300, 5_000)) > 1
    assert len(graph["worker_peak_mb"]) == 2
    assert all(p >= r > 0 for p, r in zip(graph["worker_peak_mb"], graph["worker_ready_mb"]))
    text = report_markdown(figures)
    assert "speed-up, same run" in text and "same bytes both ways: True" in text
