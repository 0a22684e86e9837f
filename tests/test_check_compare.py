"""Judging a trace: thresholds, statistics, time origin, move attribution, reports."""

from pathlib import Path

import numpy as np
import pytest

from robtest.check.compare import (
    DEFAULT_MAX_DELAY_S,
    DEFAULT_MAX_DEVIATION_MM,
    REACH_RADIUS_FACTOR,
    Thresholds,
    check_execution,
    compare_trace,
    thresholds_for,
)
from robtest.check.motion import ideal_trajectory, trajectory_through
from robtest.check.readers import read_log_text
from robtest.check.report import verdict_table
from robtest.check.simulate import parse_fault, simulate
from robtest.check.trace import Trace, csv_from_trace
from robtest.io import read_json
from robtest.plan import plan_from_dict
from robtest.scene.model import CheckSpec

PLAN_FILE = Path(__file__).parent / "data" / "logs" / "plan-square.json"
STRICT = Thresholds(max_deviation_mm=1.0, max_delay_s=0.1, reach_radius_mm=10.0)


@pytest.fixture(scope="module")
def plan():
    return plan_from_dict(read_json(PLAN_FILE), source=str(PLAN_FILE))


def test_thresholds_command_line_then_scene_then_defaults():
    assert thresholds_for(None) == Thresholds(
        DEFAULT_MAX_DEVIATION_MM, DEFAULT_MAX_DELAY_S,
        REACH_RADIUS_FACTOR * DEFAULT_MAX_DEVIATION_MM)
    scene = CheckSpec(max_deviation_mm=2.0, max_delay_s=0.3)
    assert thresholds_for(scene) == Thresholds(2.0, 0.3, 20.0)
    assert thresholds_for(scene, max_deviation_mm=0.5, reach_radius_mm=4.0) == \
        Thresholds(0.5, 0.3, 4.0)


def test_ideal_log_written_and_read_back_passes_with_zero_deviation(plan):
    trace = read_log_text(csv_from_trace(simulate(plan)), "ideal.csv")
    report = check_execution(plan, trace)
    assert report.passed
    assert report.max_mm <= 1e-4  # the CSV keeps 4 decimals of a mm


def test_statistics_of_a_known_deviation():
    ideal = trajectory_through("ab", np.array([[0.0, 0, 0], [1000, 0, 0]]), 500, 1000)
    t = np.arange(0, 2.6, 0.01)
    offsets = np.where(t < 1.3, 0.5, 3.0)  # half the samples 0.5 mm off, half 3 mm
    positions = ideal.position_at(t) + offsets[:, None] * np.array([0.0, 1.0, 0.0])
    report = compare_trace(ideal, Trace(t, positions), STRICT)
    np.testing.assert_allclose(report.deviation_mm, offsets, atol=1e-9)
    move = report.moves[0]
    assert move.samples == len(t)
    assert move.max_mm == pytest.approx(3.0)
    assert move.mean_mm == pytest.approx(offsets.mean())
    assert move.p95_mm == pytest.approx(np.percentile(offsets, 95))
    assert move.worst_s == pytest.approx(1.3)
    assert not move.position_ok and not report.passed


def test_a_fault_during_one_move_fails_that_move_only(plan):
    ideal = ideal_trajectory(plan)
    trace = simulate(plan)
    positions = trace.positions_mm.copy()
    during_third = (trace.times_s > ideal.arrival_s[2] + 0.05) & \
                   (trace.times_s < ideal.arrival_s[3] - 0.05)
    positions[during_third] += [0.0, 4.0, 0.0]  # across the move (it runs in x and z)
    report = compare_trace(ideal, Trace(trace.times_s, positions), STRICT)
    assert [m.passed for m in report.moves] == [True, True, False, True]
    assert report.moves[2].max_mm == pytest.approx(4.0, abs=0.2)
    assert all(p.passed for p in report.points)


def test_departure_alignment_ignores_a_late_start(plan):
    trace = simulate(plan)
    idle = np.arange(1, 151)[::-1] * -0.01  # 1.5 s standing at the start before the program
    times = np.concatenate([idle, trace.times_s]) + 5000.0  # and a clock that is not at 0
    positions = np.vstack([np.repeat(trace.positions_mm[:1], len(idle), axis=0),
                           trace.positions_mm])
    late = Trace(times, positions, "late.csv")
    by_start = check_execution(plan, late, STRICT, align="start")
    assert not by_start.passed
    assert all(p.delay_s == pytest.approx(1.5, abs=0.01) for p in by_start.points[1:])
    by_departure = check_execution(plan, late, STRICT, align="departure")
    assert by_departure.passed
    assert by_departure.time_shift_s == pytest.approx(5000.0, abs=0.01)  # the program starts there
    assert max(abs(p.delay_s) for p in by_departure.points[1:]) < 0.01


def test_report_table_and_json(plan):
    trace = simulate(plan, [parse_fault("miss:2")])
    report = check_execution(plan, trace)
    table = verdict_table(report)
    rows = {line.split()[0]: line for line in table.splitlines()[4:9]}
    assert rows["1"].endswith("pass") and rows["2"].endswith("FAIL")
    assert "move 2 (p20 -> p30): point p30 never reached" in table
    assert table.index("point p30 never reached") < table.index("move 2 (p20 -> p30): deviation")
    assert table.rstrip().endswith("FAIL: 3 of 4 moves failed")
    data = report.to_dict()
    assert data["passed"] is False and data["scene"] == "square"
    assert [m["passed"] for m in data["moves"]] == [True, False, False, False]
    assert data["points"][2] == {**data["points"][2], "reached": False, "observed_s": None}
    assert data["thresholds"] == {"max_deviation_mm": 1.0, "max_delay_s": 0.1,
                                  "reach_radius_mm": 10.0}


def test_passing_table_says_so(plan):
    table = verdict_table(check_execution(plan, simulate(plan)))
    assert table.rstrip().endswith("PASS: all 4 moves within the thresholds")
    assert "FAIL" not in table


def test_a_zero_threshold_still_finds_the_points(plan):
    thresholds = thresholds_for(CheckSpec(max_deviation_mm=0.0, max_delay_s=0.0))
    assert thresholds.reach_radius_mm == pytest.approx(1.0)
    report = check_execution(plan, simulate(plan, [parse_fault("noise:0.01")]), thresholds)
    assert all(p.reached for p in report.points)
    assert not report.passed and all(not m.position_ok for m in report.moves)


def test_the_way_to_the_start_is_not_judged(plan):
    # A real program's first MoveL brings the robot to the start from elsewhere.
    ideal = ideal_trajectory(plan)
    home = ideal.points[0] + np.array([0.0, -300.0, 200.0])
    to_start = trajectory_through(["home", "p10"], np.vstack([home, ideal.points[0]]), 500, 2000)
    approach_t = np.arange(0, to_start.duration_s, 0.01)
    trace = simulate(plan)
    times = np.concatenate([approach_t, trace.times_s + approach_t[-1] + 0.01]) + 100.0
    positions = np.vstack([to_start.position_at(approach_t), trace.positions_mm])
    report = check_execution(plan, Trace(times, positions, "real.csv"), STRICT)
    assert report.passed
    assert report.unjudged_samples == pytest.approx(len(approach_t), abs=3)
    # Judging starts where the robot is within half a threshold of the start
    # point: the last of its way there can deviate by that much, never more.
    assert report.max_mm <= 0.5 * STRICT.max_deviation_mm
    assert max(abs(p.delay_s) for p in report.points) < 0.02
    assert f"{report.unjudged_samples} samples before the robot was first at p10 are not judged" \
        in verdict_table(report)
    departure = check_execution(plan, Trace(times, positions, "real.csv"), STRICT,
                                align="departure")
    assert departure.passed and departure.time_shift_s == pytest.approx(report.time_shift_s,
                                                                        abs=0.01)


def test_a_log_that_never_reaches_the_start_is_judged_whole(plan):
    report = check_execution(plan, simulate(plan, [parse_fault("miss:0")]), STRICT)
    assert report.unjudged_samples == 0
    assert not report.points[0].reached and not report.passed
