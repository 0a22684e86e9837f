"""``robtest bench check``: the benchmark runs end to end on a small log and reports its figures."""

import pytest

from robtest.bench.check import make_log, measure, report
from robtest.check.readers import read_log


def test_the_log_has_about_the_rows_asked_for(tmp_path):
    plan, log, samples = make_log(3000, 2, tmp_path)
    assert plan.exists() and 3000 <= samples <= 3000 + 1000  # whole moves: a few seconds more
    assert len(read_log(log)) == samples


@pytest.mark.slow
def test_measure_runs_both_processes_and_compares_them():
    figures = measure(3000, 1, 1)
    assert figures["passed"] is True and figures["check"]["exit"] == 0
    assert figures["check"]["max_rss_mb"] > 0 and figures["baseline_pandas"]["wall_s"] > 0
    assert figures["ratio_to_pandas"] > 0
    assert "robtest check" in report(figures)


def test_with_an_arm_the_log_has_joints_and_every_verdict_is_judged(tmp_path):
    from robtest.check.compare import check_execution
    from robtest.check.jointpath import joint_model_of
    from robtest.plan import read_plan

    plan_path, log, samples = make_log(3000, 2, tmp_path, arm="abb_irb2400")
    plan, trace = read_plan(plan_path), read_log(log)
    assert plan.arm == "abb_irb2400" and trace.joints_deg is not None and len(trace) == samples
    report = check_execution(plan, trace, joint_model=joint_model_of(plan))
    assert report.passed and report.not_judged == {}
