"""Limits by design through real processes: a clear refusal with status 2 and nothing written,
never an allocation that cannot succeed (issue 11), and the time contract at scale."""

from __future__ import annotations

import json

import pytest

from processes import DATA, EXAMPLES, robtest

PLAN = DATA / "logs" / "plan-square.json"
FIG3 = EXAMPLES / "fig3.yaml"


def refused(done, *words):
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr
    for word in words:
        assert word in done.stderr, done.stderr


@pytest.mark.parametrize("option", [["--fault", "slow:1e-9"], ["--fault", "lag:1e9"], ["--period-ms", "1e-6"],
                                    ["--fault", "lag:1e300", "--period-ms", "1e-300"]])
def test_simulate_refuses_a_log_no_memory_holds(tmp_path, option):
    out = tmp_path / "log.csv"
    done = robtest("simulate", PLAN, "-o", out, *option)
    refused(done, "samples", "--period-ms")
    assert "needs" in done.stderr and not out.exists() and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("option", [["--period-ms", "1e-6"], ["--fault", "lag:1e9"],
                                    ["--fault", "joint-slow:2:1e-9"]])
def test_simulate_with_the_arm_refuses_a_log_no_memory_holds(tmp_path, option):
    plan = tmp_path / "arm-plan.json"
    assert robtest("plan", EXAMPLES / "cell_irb2400.yaml", "-q", "--json", plan).returncode == 0
    out = tmp_path / "joints.csv"
    done = robtest("simulate", plan, "-o", out, "--json", tmp_path / "arm.json", *option)
    refused(done, "samples", "--period-ms")
    assert sorted(p.name for p in tmp_path.iterdir()) == [".robtest-manifest.json", "arm-plan.json"]


def test_the_arm_logs_estimate_holds_its_peak():
    """The estimate per sample with the arm is above what a simulated log of the bundled cell takes."""
    import tracemalloc

    from robtest.check.simulate import simulation
    from robtest.check.trace import csv_from_trace
    from robtest.limits import ARM_SAMPLE_BYTES
    from robtest.plan import plan_scene
    from robtest.scene import load_scene

    plan, _ = plan_scene(load_scene(EXAMPLES / "cell_irb2400.yaml"), deterministic=True)
    tracemalloc.start()
    try:
        run = simulation(plan, [], period_s=0.004)
        csv_from_trace(run.trace)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert run.trace.joints_deg is not None and peak / len(run.trace) < ARM_SAMPLE_BYTES


@pytest.mark.parametrize("where", ["before", "after"])
def test_the_memory_limit_is_an_option_before_or_after_the_command(tmp_path, where):
    out = tmp_path / "graph.json"
    limit = ["--max-memory", "500"]
    args = [*limit, "graph", FIG3, "--json", out] if where == "before" else ["graph", FIG3, "--json", out, *limit]
    done = robtest(*args)
    # the scene's n x n arrays are refused as it is read, before the graph's own estimate
    refused(done, "6 points need about", "the memory limit 500 bytes (--max-memory)", "use fewer points")
    assert not out.exists()


def test_plan_refuses_before_searching_and_writes_nothing(tmp_path):
    # 2,000 bytes hold the scene and its graph (32 and 24 bytes a pair), not the search (80)
    done = robtest("--max-memory", "2000", "plan", FIG3, "-o", tmp_path / "out", "--json", tmp_path / "p.json")
    refused(done, "the graph and search of 6 points", "needs about 2.8 KiB", "--max-memory")
    assert list(tmp_path.iterdir()) == []


def test_check_refuses_a_log_it_cannot_hold(tmp_path):
    log = tmp_path / "log.csv"
    assert robtest("simulate", PLAN, "-o", log).returncode == 0
    done = robtest("--max-memory", "10K", "check", PLAN, log, "--json", tmp_path / "r.json")
    refused(done, "rows", "judge a shorter log")
    assert not (tmp_path / "r.json").exists()


def test_a_bad_size_is_an_argument_error():
    done = robtest("graph", FIG3, "--max-memory", "lots")
    refused(done, "--max-memory: expected a size such as 4G")


def test_within_the_limit_nothing_changes(tmp_path):
    done = robtest("--max-memory", "80%", "graph", FIG3, "-q")
    assert done.returncode == 0, done.stderr


@pytest.mark.slow
def test_a_plan_whose_graph_needs_longer_than_its_time_says_so_in_time(tmp_path):
    from robtest.bench.instances import random_scene, scene_yaml

    scene = tmp_path / "large.yaml"
    scene.write_text(scene_yaml(random_scene(2500, 6, seed=1)))
    out = tmp_path / "out"
    done = robtest("plan", scene, "--time-limit", "0.3", "-o", out)
    assert done.returncode == 0, done.stderr
    assert "more than the time limit of 0.3 s: its build stopped" in done.stderr
    assert "--time-limit above" in done.stderr
    result = json.loads((out / "plan.json").read_text())
    assert result["status"] == "unknown" and result["path"] == []
    assert result["stats"]["graph_pairs_done"] < result["stats"]["graph_pairs"] == 2500 * 2499 // 2
    assert sorted(p.name for p in out.iterdir()) == [".robtest-manifest.json", "plan.json"]


@pytest.mark.slow
def test_a_20000_point_scene_is_refused_clearly(tmp_path):
    from robtest.bench.instances import random_scene, scene_yaml

    scene = tmp_path / "huge.yaml"
    scene.write_text(scene_yaml(random_scene(20_000, 6, seed=1)))
    for args in (["plan", scene, "--time-limit", "5"], ["graph", scene, "--max-memory", "2G"]):
        done = robtest(*args, timeout=600)
        refused(done, "20000 points", "need", "--max-memory")
