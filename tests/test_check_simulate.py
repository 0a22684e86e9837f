"""Simulated executions: each injected fault fails exactly the checks it should."""

from pathlib import Path

import numpy as np
import pytest

from robtest.check.compare import check_execution, thresholds_for
from robtest.check.motion import ideal_trajectory
from robtest.check.simulate import FaultError, parse_fault, simulate
from robtest.check.trace import Trace, csv_from_trace
from robtest.io import read_json
from robtest.plan import plan_from_dict

PLAN_FILE = Path(__file__).parent / "data" / "logs" / "plan-square.json"
PERIOD_S = 0.01


@pytest.fixture(scope="module")
def plan():
    return plan_from_dict(read_json(PLAN_FILE), source=str(PLAN_FILE))


def judge(plan, *faults, seed=0, **thresholds):
    trace = simulate(plan, [parse_fault(f) for f in faults], seed=seed, period_s=PERIOD_S)
    return check_execution(plan, trace, thresholds_for(plan.check, **thresholds))


def failures(report):
    """Which checks failed: point position, point time, unreached points, move position."""
    return {
        "point_position": {p.index for p in report.points if p.reached and not p.position_ok},
        "point_time": {p.index for p in report.points if p.reached and not p.time_ok},
        "unreached": {p.index for p in report.points if not p.reached},
        "move_position": {m.index for m in report.moves if not m.position_ok},
    }


NOTHING = {"point_position": set(), "point_time": set(), "unreached": set(),
           "move_position": set()}


def test_ideal_trace_passes_with_zero_deviation(plan):
    report = judge(plan)
    assert report.passed
    assert failures(report) == NOTHING
    assert report.max_mm < 1e-9
    # The arrival is measured by interpolating a level crossing between samples.
    assert max(abs(p.delay_s) for p in report.points) <= 0.1 * PERIOD_S


def test_lag_fails_time_not_position(plan):
    report = judge(plan, "lag:0.3")
    assert failures(report) == {**NOTHING, "point_time": {1, 2, 3, 4}}
    assert report.points[0].delay_s == pytest.approx(0.0, abs=PERIOD_S)
    for point in report.points[1:]:
        assert point.delay_s == pytest.approx(0.3, abs=PERIOD_S)
    assert report.max_mm < 1e-9


def test_slow_fails_time_more_and_more(plan):
    report = judge(plan, "slow:0.8")
    assert failures(report) == {**NOTHING, "point_time": {1, 2, 3, 4}}
    delays = [p.delay_s for p in report.points]
    assert all(b > a for a, b in zip(delays, delays[1:]))
    # Played at 0.8 of its speed: each point at 1/0.8 of its ideal time.
    for point in report.points[1:]:
        assert point.observed_s == pytest.approx(point.ideal_s / 0.8, abs=PERIOD_S)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_offset_fails_position_not_time(plan, seed):
    report = judge(plan, "offset:3", seed=seed)
    found = failures(report)
    assert found["point_time"] == set() and found["unreached"] == set()
    assert found["move_position"] and found["point_position"]
    # A constant shift is never farther from the path than its length.
    assert 1.0 < report.max_mm <= 3.0 + 1e-9


def test_overshoot_fails_the_moves_leaving_each_stop(plan):
    report = judge(plan, "overshoot:3")
    # The point is reached on time, then the TCP goes past it while the next
    # move starts: the deviation counts to that move (and to the last one,
    # which ends in the overshoot).
    assert failures(report) == {**NOTHING, "move_position": {2, 3, 4}}
    assert 2.9 <= report.max_mm <= 3.0 + 1e-9


def test_noise_above_the_threshold_fails_position_only(plan):
    report = judge(plan, "noise:0.5")
    found = failures(report)
    assert found["point_time"] == set() and found["unreached"] == set()
    assert found["move_position"] == {1, 2, 3, 4}


def test_noise_below_the_threshold_passes(plan):
    report = judge(plan, "noise:0.05")
    assert report.passed
    assert 0 < report.max_mm < 1.0


def test_a_noisy_robot_standing_still_at_the_end_is_not_late(plan):
    # Noise picks a random "closest" sample in a long wait; the time must not follow it.
    trace = simulate(plan, [parse_fault("noise:0.05")], seed=3)
    rng = np.random.default_rng(4)
    wait = np.arange(1, 501) * PERIOD_S + trace.times_s[-1]
    still = trace.positions_mm[-1] + rng.normal(0, 0.05, (len(wait), 3))
    waiting = Trace(np.concatenate([trace.times_s, wait]), np.vstack([trace.positions_mm, still]))
    report = check_execution(plan, waiting)
    assert report.passed
    assert abs(report.points[-1].delay_s) < 0.02


def test_miss_fails_that_point_and_its_moves(plan):
    report = judge(plan, "miss:2")
    found = failures(report)
    assert found["unreached"] == {2}
    assert found["move_position"] == {2, 3}
    assert found["point_position"] == set()
    # Points before it are on time; after it, early (the shortcut is shorter).
    assert not {0, 1} & found["point_time"]
    assert all(report.points[k].delay_s < -0.1 for k in (3, 4))
    assert [m.passed for m in report.moves] == [True, False, False, False]


def test_miss_defaults_to_the_middle_point(plan):
    assert failures(judge(plan, "miss"))["unreached"] == {len(plan.waypoints) // 2}


def test_faults_compose_and_keep_their_own_randomness(plan):
    alone = simulate(plan, [parse_fault("offset:3")], seed=5)
    both = simulate(plan, [parse_fault("offset:3"), parse_fault("lag:0.3")], seed=5)
    ideal = simulate(plan)
    # The offset's direction does not depend on the other faults.
    shift_alone = alone.positions_mm[0] - ideal.positions_mm[0]
    shift_both = both.positions_mm[0] - ideal.positions_mm[0]
    np.testing.assert_allclose(shift_alone, shift_both)
    found = failures(check_execution(plan, both))
    assert found["point_time"] == {1, 2, 3, 4} and found["move_position"]


def test_same_seed_same_bytes_other_seed_other_noise(plan):
    faults = [parse_fault("noise:0.2"), parse_fault("offset:1")]
    first = csv_from_trace(simulate(plan, faults, seed=11))
    assert csv_from_trace(simulate(plan, faults, seed=11)) == first
    assert csv_from_trace(simulate(plan, faults, seed=12)) != first


def test_sampling_period_and_span(plan):
    trace = simulate(plan, period_s=0.004)
    np.testing.assert_allclose(np.diff(trace.times_s), 0.004)
    ideal = ideal_trajectory(plan)
    assert trace.times_s[-1] >= ideal.duration_s > trace.times_s[-2]
    np.testing.assert_allclose(trace.positions_mm[-1], ideal.points[-1])


@pytest.mark.parametrize("text, message", [
    ("wobble", "unknown kind 'wobble'"),
    ("noise:abc", "'abc' is not a number"),
    ("noise:-1", r"noise amount must be in \[0, inf\) mm"),
    ("slow:0", r"slow amount must be in \(0, 1\] factor"),
    ("slow:1.5", r"slow amount must be in \(0, 1\]"),
    ("lag:nan", "lag amount must be"),
    ("miss:1.5", "miss takes a point index"),
])
def test_bad_fault_specs(text, message):
    with pytest.raises(FaultError, match=message):
        parse_fault(text)


def test_fault_that_does_not_fit_the_plan(plan):
    with pytest.raises(FaultError, match="miss:9: the path has points 0 to 4"):
        simulate(plan, [parse_fault("miss:9")])
    with pytest.raises(FaultError, match="noise: given twice"):
        simulate(plan, [parse_fault("noise:1"), parse_fault("noise:2")])
    with pytest.raises(FaultError, match="period"):
        simulate(plan, period_s=0.0)
