"""robtest bench kinematics: the figures are computed and the proof never accepts what sampling blocks."""

from __future__ import annotations

import numpy as np

from robtest.arm.catalog import arm_by_name
from robtest.arm.kinematics import ArmKinematics
from robtest.arm.model import Margins
from robtest.arm.moves import decide_moves
from robtest.bench.kinematics import measure, random_cell, report, sampled_check
from robtest.cli import main


def test_measure_small_run_and_its_report():
    f = measure("abb_irb2400", [12], seed=2, v_tcp=500.0, compare=30, ik_targets=2000, plan_points=8,
                plan_time_limit=10)
    assert f["ik"]["targets"] == 2000 and f["ik"]["targets_per_s"] > 0
    cell = f["cells"][0]
    assert cell["moves"] == 66 and cell["branches"] == 66 * 8
    assert cell["accepted"] + cell["blocked_witnessed"] + cell["blocked_at_resolution"] == 66 * 8
    assert f["compare"]["proof_accepts_sampled_blocks"] == 0
    (graph,) = f["graphs"]
    assert graph["points"] == 12 and graph["nodes"] > 12 and graph["arcs"] > 0 and graph["peak_mb"] > 0
    plan = f["plan"]
    assert plan["points"] == 8 and plan["status"] == "optimal" and plan["gap"] == 0
    assert plan["seconds"] >= plan["graph_seconds"]
    text = report(f)
    assert "must be 0" in text and "12 points" in text
    assert "graph   12 pts" in text and "plan     8 pts  optimal" in text


def test_sampled_check_blocks_a_move_through_the_axis():
    kin = ArmKinematics(arm_by_name("abb_irb2400"))
    tcp = random_cell(8, seed=4)
    first, second = np.triu_indices(8, 1)
    result = decide_moves(kin, tcp[first], tcp[second], Margins(), 300, 500)
    sampled = sampled_check(kin, tcp[first], tcp[second], result.start, Margins(), 300, 500)
    assert not np.any(result.ok & ~sampled)
    assert np.any(sampled)


def test_the_cli_runs_the_benchmark(capsys):
    assert main(["bench", "kinematics", "--points", "10", "--compare", "10", "--ik-targets", "1000",
                 "--plan-points", "0"]) == 0
    assert "robtest bench kinematics" in capsys.readouterr().out
