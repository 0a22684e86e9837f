"""Judging a trace: thresholds, time origin, per-move timing, attribution, joints, reports."""

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pytest

from robtest.check.compare import (
    DEFAULT_ARRIVAL_MARGIN_MM,
    DEFAULT_MAX_DELAY_S,
    DEFAULT_MAX_DEVIATION_MM,
    DEFAULT_REACH_RADIUS_MM,
    Thresholds,
    _deviation_stats,
    check_execution,
    compare_trace,
    thresholds_for,
)
from robtest.check.joints import JointModel
from robtest.check.motion import ideal_trajectory, trajectory_through
from robtest.check.readers import read_log_text
from robtest.check.report import verdict_table
from robtest.check.simulate import parse_fault, simulate
from robtest.check.trace import Trace, csv_from_trace
from robtest.errors import LogFormatError
from robtest.io import read_json
from robtest.plan import Waypoint, plan_from_dict
from robtest.scene.model import CheckSpec

PLAN_FILE = Path(__file__).parents[1] / "data" / "logs" / "plan-square.json"
STRICT = Thresholds(max_deviation_mm=1.0, max_delay_s=0.1, reach_radius_mm=10.0)


@pytest.fixture(scope="module")
def plan():
    return plan_from_dict(read_json(PLAN_FILE), source=str(PLAN_FILE))


def failed(report):
    """{verdict name: moves that failed it}."""
    out = {}
    for move in report.moves:
        for name in move.failed:
            out.setdefault(name, set()).add(move.index)
    return out


def waiting(trace, seconds, clock=0.0):
    """``trace`` after the robot stood ``seconds`` at its first sample, on another clock."""
    period = float(np.diff(trace.times_s[:2])[0])
    idle = np.arange(1, int(round(seconds / period)) + 1)[::-1] * -period
    times = np.concatenate([idle, trace.times_s]) + clock
    positions = np.vstack([np.repeat(trace.positions_mm[:1], len(idle), axis=0),
                           trace.positions_mm])
    joints = None
    if trace.joints_deg is not None:
        joints = np.vstack([np.repeat(trace.joints_deg[:1], len(idle), axis=0), trace.joints_deg])
    return Trace(times, positions, "late.csv", joints_deg=joints)


# --- thresholds ----------------------------------------------------------------------------

def test_each_threshold_is_its_own_setting():
    assert thresholds_for(None) == Thresholds(DEFAULT_MAX_DEVIATION_MM, DEFAULT_MAX_DELAY_S,
                                              DEFAULT_REACH_RADIUS_MM, DEFAULT_ARRIVAL_MARGIN_MM)
    scene = CheckSpec(max_deviation_mm=2.0, max_delay_s=0.3)
    assert thresholds_for(scene) == Thresholds(2.0, 0.3)
    # A looser position threshold leaves the reach radius where it was.
    assert thresholds_for(scene, max_deviation_mm=5.0).reach_radius_mm == DEFAULT_REACH_RADIUS_MM
    given = thresholds_for(scene, 0.5, None, 4.0, arrival_margin_mm=0.2, max_joint_speed_pct=90)
    assert (given.max_deviation_mm, given.max_delay_s, given.reach_radius_mm) == (0.5, 0.3, 4.0)
    assert given.arrival_margin_mm == 0.2 and given.max_joint_speed_pct == 90.0
    with pytest.raises(TypeError, match="unknown threshold"):
        thresholds_for(scene, tolerance=3)


def test_a_zero_threshold_still_finds_the_points(plan):
    thresholds = thresholds_for(CheckSpec(max_deviation_mm=0.0, max_delay_s=0.0))
    report = check_execution(plan, simulate(plan, [parse_fault("noise:0.01")]), thresholds)
    assert all(p.reached for p in report.points)
    assert not report.passed and all(not m.position_ok for m in report.moves)


# --- statistics and attribution -----------------------------------------------------------

def test_ideal_log_written_and_read_back_passes_with_zero_deviation(plan):
    trace = read_log_text(csv_from_trace(simulate(plan)), "ideal.csv")
    report = check_execution(plan, trace)
    assert report.passed
    assert report.max_mm <= 1e-4  # the CSV keeps 4 decimals of a mm
    assert max(abs(m.delay_s) for m in report.moves) < 1e-3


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
    assert move.worst_s == pytest.approx(1.3 - report.time_shift_s)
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
    assert failed(report) == {"position": {3}}


# --- the time origin and per-move timing --------------------------------------------------

def test_a_one_second_wait_before_the_start_passes(plan):
    late = waiting(simulate(plan), 1.0, clock=5000.0)
    report = check_execution(plan, late, STRICT)
    assert report.passed
    assert report.time_shift_s == pytest.approx(5000.0, abs=0.01)  # the program starts there
    assert report.points[0].observed_s == pytest.approx(-1.0, abs=0.01)
    assert max(abs(m.delay_s) for m in report.moves) < 0.01


def test_the_old_time_origin_and_timing_stay_as_options(plan):
    late = waiting(simulate(plan), 1.0)
    by_start = check_execution(plan, late, STRICT, align="start", timing="cumulative")
    assert not by_start.passed
    assert all(p.delay_s == pytest.approx(1.0, abs=0.01) for p in by_start.points[1:])
    assert failed(by_start) == {"time": {1, 2, 3, 4}}
    # Timed per move, the wait belongs to no move: even from the first arrival it passes.
    assert check_execution(plan, late, STRICT, align="start").passed


def test_one_missed_point_fails_its_own_moves_not_every_later_one(plan):
    trace = simulate(plan, [parse_fault("miss:2")])
    per_move = check_execution(plan, trace, STRICT)
    assert [m.passed for m in per_move.moves] == [True, False, False, True]
    assert per_move.moves[3].delay_s == pytest.approx(0.0, abs=0.01)
    cumulative = check_execution(plan, trace, STRICT, timing="cumulative")
    # Measured from the origin, the shortcut makes every later point early.
    assert all(cumulative.points[k].delay_s < -0.1 for k in (3, 4))
    assert [m.passed for m in cumulative.moves] == [True, False, False, False]


def test_a_stop_fails_the_time_of_its_own_move_only(plan):
    report = check_execution(plan, simulate(plan, [parse_fault("stop:0.5")]), STRICT)
    assert failed(report) == {"time": {2}}
    assert report.moves[1].delay_s == pytest.approx(0.5, abs=0.01)
    assert "point p30 reached 0.500 s late after its move's departure" in \
        " ".join(report.moves[1].problems(STRICT))


def test_the_way_to_the_start_is_not_judged(plan):
    # A real program's first MoveL brings the robot to the start from elsewhere.
    ideal = ideal_trajectory(plan)
    home = ideal.points[0] + np.array([0.0, -300.0, 200.0])
    to_start = trajectory_through(["home", "p10"], np.vstack([home, ideal.points[0]]), 500, 2000)
    approach_t = np.arange(0, to_start.duration_s, 0.01)
    trace = simulate(plan)
    times = np.concatenate([approach_t, trace.times_s + approach_t[-1] + 0.01]) + 100.0
    positions = np.vstack([to_start.position_at(approach_t), trace.positions_mm])
    for align in ("departure", "start"):
        report = check_execution(plan, Trace(times, positions, "real.csv"), STRICT, align=align)
        assert report.passed
        assert report.unjudged_samples == pytest.approx(len(approach_t), abs=3)
        # Judging starts within the arrival margin of the start point: the last of its
        # way there can deviate by that much, never more.
        assert report.max_mm <= STRICT.arrival_margin_mm
    assert f"{report.unjudged_samples} samples before the robot was first at p10 are not judged" \
        in verdict_table(report)


def test_a_log_that_never_reaches_the_start_is_judged_whole(plan):
    report = check_execution(plan, simulate(plan, [parse_fault("miss:0")]), STRICT)
    assert report.unjudged_samples == 0
    assert not report.points[0].reached and not report.passed


# --- zones ---------------------------------------------------------------------------------

def test_a_log_that_stops_where_the_plan_blends_fails_position_at_the_corners(plan):
    zoned = replace(plan, program=replace(plan.program, zone="z50"))
    assert check_execution(zoned, simulate(zoned), STRICT).passed
    stopping = check_execution(zoned, simulate(plan), STRICT)  # the robot ran it with fine
    # It goes to each corner's point: the corner path passes 50 sqrt(2) / 4 mm from it.
    assert failed(stopping)["position"] == {1, 2, 3, 4}  # each corner is two moves' end and start
    assert stopping.max_mm == pytest.approx(50 * np.sqrt(2) / 4, rel=0.05)


# --- joints ----------------------------------------------------------------------------

MM_PER_DEG = 10.0


def gantry(q):
    """A toy arm: the first three joints move the TCP 10 mm per degree along x, y, z."""
    q = np.asarray(q, dtype=float)
    quaternions = np.tile([1.0, 0.0, 0.0, 0.0], (len(q), 1))
    return q[:, :3] * MM_PER_DEG, quaternions


def joints_of(positions):
    return np.column_stack([positions / MM_PER_DEG, np.zeros((len(positions), 3))])


GANTRY = JointModel("gantry", lower_deg=np.full(6, -60.0), upper_deg=np.full(6, 60.0),
                    speed_deg_s=np.full(6, 80.0), tcp_from_joints=gantry)


@dataclass(frozen=True)
class JointWaypoint(Waypoint):
    """A waypoint as a plan made with an arm has it (the arm package adds ``joints``)."""

    joints: tuple[float, ...] = ()


@pytest.fixture(scope="module")
def arm_plan(plan):
    waypoints = tuple(JointWaypoint(w.name, w.at, w.orientation,
                                    tuple(joints_of(np.array([w.at]))[0]))
                      for w in plan.waypoints)
    return replace(plan, waypoints=waypoints)


def joint_trace(plan, *faults):
    trace = simulate(plan, [parse_fault(f) for f in faults])
    return replace(trace, joints_deg=joints_of(trace.positions_mm))


def test_a_clean_log_with_joints_passes_every_verdict(arm_plan):
    report = check_execution(arm_plan, joint_trace(arm_plan), STRICT, joint_model=GANTRY)
    assert report.passed and report.not_judged == {}
    assert all(set(m.verdicts.values()) == {True} for m in report.moves)


def test_joint_verdicts_are_not_judged_without_what_they_need(plan, arm_plan):
    report = check_execution(plan, joint_trace(plan), STRICT)
    assert report.passed
    assert report.not_judged == {"joint_limits": "no joint limits (the scene has no arm)",
                                 "configuration": "the plan has no joint values",
                                 "joint_position": "the plan has no joint values",
                                 "joint_speed": "no joint speed limits (the scene has no arm)"}
    assert {m.verdicts["joint_noise"] for m in report.moves} == {True}  # needs joints only
    assert {m.verdicts["configuration"] for m in report.moves} == {None}
    without = check_execution(arm_plan, simulate(arm_plan), STRICT, joint_model=GANTRY)
    assert set(without.not_judged.values()) == {"the log has no joints"}


def test_each_joint_fault_is_caught_by_its_own_verdict_only(arm_plan):
    trace = joint_trace(arm_plan)
    ideal = ideal_trajectory(arm_plan)
    # Another winding at p30: joint 4 a turn away (the TCP is where it should be).
    near_p30 = np.abs(trace.times_s - ideal.arrival_s[2]) < 0.3
    flipped = trace.joints_deg.copy()
    flipped[near_p30, 3] += 360.0
    wide = replace(GANTRY, lower_deg=np.full(6, -720.0), upper_deg=np.full(6, 720.0),
                   speed_deg_s=np.full(6, 1e6))
    report = check_execution(arm_plan, replace(trace, joints_deg=flipped), STRICT,
                             joint_model=wide)
    assert failed(report) == {"configuration": {2}}
    assert "joint 4 is 360.00 deg, planned 0.00 deg: 1.0 turns away" in \
        " ".join(report.moves[1].problems(STRICT))
    # A joint 2 deg off its planned value at p30 (joint 5: it moves no TCP): joint_position.
    shifted = trace.joints_deg.copy()
    shifted[near_p30, 4] += 2.0
    report = check_execution(arm_plan, replace(trace, joints_deg=shifted), STRICT,
                             joint_model=wide)
    assert failed(report) == {"joint_position": {2}}
    # Beyond a limit: joint 1 above 35 deg (x above 350 mm) on the moves that go there.
    tight = replace(GANTRY, upper_deg=np.array([35.0, 60, 60, 60, 60, 60]))
    report = check_execution(arm_plan, trace, STRICT, joint_model=tight)
    assert failed(report) == {"joint_limits": {1, 2, 3}}
    assert "joint 1 at 40.00 deg" in " ".join(report.moves[0].problems(STRICT))
    # Too fast: the plan runs at 500 mm/s, 50 deg/s on one joint; a limit of 40 deg/s.
    slow_arm = replace(GANTRY, speed_deg_s=np.full(6, 40.0))
    report = check_execution(arm_plan, trace, STRICT, joint_model=slow_arm)
    assert set(failed(report)) == {"joint_speed"}


def test_a_log_of_joints_alone_needs_forward_kinematics(arm_plan):
    trace = joint_trace(arm_plan)
    alone = replace(trace, positions_mm=None)
    with pytest.raises(LogFormatError, match="joints and no TCP positions.*forward kinematics"):
        check_execution(arm_plan, alone, STRICT)
    report = check_execution(arm_plan, alone, STRICT, joint_model=GANTRY)
    assert report.passed
    np.testing.assert_allclose(report.positions_mm, trace.positions_mm)


# --- reports ---------------------------------------------------------------------------

def test_report_table_and_json(plan):
    report = check_execution(plan, simulate(plan, [parse_fault("miss:2")]))
    table = verdict_table(report)
    rows = {line.split()[0]: line for line in table.splitlines() if line[:3].strip().isdigit()}
    assert rows["1"].endswith("pass") and rows["2"].endswith("FAIL position")
    assert "move 2 (p20 -> p30): point p30 never reached" in table
    assert table.index("point p30 never reached") < table.index("move 2 (p20 -> p30): deviation")
    assert table.rstrip().endswith("FAIL: 2 of 4 moves failed (position 2)")
    data = report.to_dict()
    assert data["passed"] is False and data["scene"] == "square"
    assert [m["passed"] for m in data["moves"]] == [True, False, False, True]
    assert data["points"][2] == {**data["points"][2], "reached": False, "observed_s": None}
    # What was there keeps its meaning; the rest is added.
    assert {"max_deviation_mm": 1.0, "max_delay_s": 0.1, "reach_radius_mm": 10.0}.items() \
        <= data["thresholds"].items()
    assert data["align"] == "departure" and data["timing"] == "move"
    assert data["moves"][1]["verdicts"] == {"position": False, "time": None,
                                            "joint_limits": None, "configuration": None,
                                            "joint_position": None, "joint_speed": None,
                                            "joint_noise": None}
    assert data["path_distances"]["hausdorff_mm"]["exact"] is True
    assert data["log_units"] is None  # built in memory, not read from a file


def test_passing_table_says_so(plan):
    table = verdict_table(check_execution(plan, simulate(plan)))
    assert table.rstrip().endswith("PASS: all 4 moves within the thresholds")
    assert "FAIL" not in table
    assert "whole path: Hausdorff 0.000 mm, discrete Frechet 0.000 mm" in table


def test_the_deviation_of_each_move_is_what_numpy_says_of_its_samples():
    rng = np.random.default_rng(3)
    deviation = rng.exponential(0.2, 500)
    deviation[[40, 41, 300]] = 5.0  # a tie for the worst sample: the first one's time
    times = np.arange(500) * 0.01
    cuts = [0, 60, 60, 61, 250, 500]  # a move without samples, one of one sample
    slices = [np.arange(lo, hi) for lo, hi in zip(cuts, cuts[1:])]
    slices[3] = slices[3][::-1].copy()  # samples need not be in time order
    for mine, stats in zip(slices, _deviation_stats(deviation, times, slices)):
        if not mine.size:
            assert stats == (None, None, None, None)
            continue
        values = deviation[mine]
        assert stats[0] == values.max()
        assert stats[1] == pytest.approx(values.mean(), rel=1e-12)
        assert stats[2] == pytest.approx(np.percentile(values, 95), rel=1e-12)
        assert stats[3] == times[mine[np.argmax(values)]]
    assert _deviation_stats(deviation, times, [np.empty(0, int)] * 2) == [(None,) * 4] * 2
