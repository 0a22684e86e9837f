"""Simulated executions: each injected fault is caught by its verdict, and only by it."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from arm_plans import arm_plan
from robtest.arm.catalog import arm_by_name
from robtest.check.compare import check_execution, thresholds_for
from robtest.check.jointpath import PLANNING_SHARE, joint_model_of
from robtest.check.motion import ideal_trajectory
from robtest.check.report import verdict_table
from robtest.check.simulate import Fault, FaultError, parse_fault, simulate, simulation
from robtest.check.trace import Trace, csv_from_trace
from robtest.io import read_json
from robtest.plan import Waypoint, plan_from_dict

PLAN_FILE = Path(__file__).parents[1] / "data" / "logs" / "plan-square.json"
PERIOD_S = 0.01


@pytest.fixture(scope="module")
def plan():
    return plan_from_dict(read_json(PLAN_FILE), source=str(PLAN_FILE))


def random_plan(plan, seed, zone, points=10, speed="v800"):
    rng = np.random.default_rng(seed)
    at = rng.uniform(-500, 500, (points, 3)) + [900.0, 0.0, 700.0]
    waypoints = tuple(Waypoint(f"p{i}", tuple(float(v) for v in p)) for i, p in enumerate(at))
    return replace(plan, path=tuple(w.name for w in waypoints), waypoints=waypoints,
                   program=replace(plan.program, zone=zone, speed=speed))


def judge(plan, *faults, seed=0, **options):
    trace = simulate(plan, [parse_fault(f) for f in faults], seed=seed, period_s=PERIOD_S)
    return check_execution(plan, trace, thresholds_for(plan.check), **options)


def failed(report):
    """{verdict name: moves that failed it}."""
    out = {}
    for move in report.moves:
        for name in move.failed:
            out.setdefault(name, set()).add(move.index)
    return out


PLANS = [("square", None), ("square z10", "z10"), ("random fine", "fine"), ("random z50", "z50")]


@pytest.fixture(scope="module", params=PLANS, ids=[p[0] for p in PLANS])
def any_plan(request, plan):
    name, zone = request.param
    if name.startswith("square"):
        return plan if zone is None else replace(plan, program=replace(plan.program, zone=zone))
    return random_plan(plan, 3, zone)


def test_a_clean_log_passes_every_verdict_at_the_default_thresholds(any_plan):
    report = judge(any_plan)
    assert report.passed and failed(report) == {}
    assert report.max_mm < 1e-9
    assert max(abs(m.delay_s) for m in report.moves) < 1e-6
    assert report.distances.hausdorff.upper < 1e-9 and report.distances.frechet.exact


@pytest.mark.parametrize("fault, verdict", [
    ("slow:0.8", "time"),
    ("stop:0.5", "time"),
    ("overshoot:3", "position"),
    ("offset:3", "position"),
    ("noise:0.5", "position"),
    ("miss", "position"),
])
def test_each_fault_is_caught_by_its_verdict_only(any_plan, fault, verdict):
    report = judge(any_plan, fault, seed=1)
    found = failed(report)
    skipped = len(any_plan.waypoints) // 2
    if fault == "miss" and any_plan.program.zone != "fine" and "time" in found:
        # With zones, skipping a point changes the corners at its neighbours too, so
        # the moves through them take another time: those moves, and no other.
        assert found.pop("time") <= {skipped - 1, skipped, skipped + 1, skipped + 2}
    assert set(found) == {verdict}


def test_which_moves_each_fault_fails(plan):
    assert failed(judge(plan, "slow:0.8")) == {"time": {1, 2, 3, 4}}
    assert failed(judge(plan, "stop:0.5")) == {"time": {2}}  # the middle move, only
    # The point is reached on time, then the TCP goes past it while the next move
    # starts: the deviation counts to that move (and to the last one, which ends in it).
    assert failed(judge(plan, "overshoot:3")) == {"position": {2, 3, 4}}
    assert failed(judge(plan, "miss:2")) == {"position": {2, 3}}


def test_a_wait_before_the_start_is_no_fault(any_plan):
    # lag: the robot stands at the start 0.3 s longer; the old options see it as late.
    assert judge(any_plan, "lag:0.3").passed
    late = judge(any_plan, "lag:0.3", align="start", timing="cumulative")
    assert set(failed(late)) == {"time"}
    for point in late.points[1:]:
        assert point.delay_s == pytest.approx(0.3, abs=PERIOD_S)


def test_slow_plays_every_point_later_in_proportion(plan):
    report = judge(plan, "slow:0.8", timing="cumulative", align="start")
    for point in report.points[1:]:
        assert point.observed_s == pytest.approx(point.ideal_s / 0.8, abs=PERIOD_S)
    # Per move, each end is read from the sample within the arrival margin and the ideal
    # (not slowed) time from there: a few ms short at each end, far below the threshold.
    for move in judge(plan, "slow:0.8").moves:
        assert move.observed_s == pytest.approx(move.ideal_s / 0.8, abs=2 * PERIOD_S)


def test_noise_below_the_threshold_passes(any_plan):
    report = judge(any_plan, "noise:0.05")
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
    assert abs(report.moves[-1].delay_s) < 0.02


def test_miss_defaults_to_the_middle_point(plan):
    report = judge(plan, "miss")
    assert [p.index for p in report.points if not p.reached] == [len(plan.waypoints) // 2]


def test_faults_compose_and_keep_their_own_randomness(plan):
    alone = simulate(plan, [parse_fault("offset:3")], seed=5)
    both = simulate(plan, [parse_fault("offset:3"), parse_fault("slow:0.9")], seed=5)
    ideal = simulate(plan)
    # The offset's direction does not depend on the other faults.
    np.testing.assert_allclose(alone.positions_mm[0] - ideal.positions_mm[0],
                               both.positions_mm[0] - ideal.positions_mm[0])
    assert set(failed(check_execution(plan, both))) == {"position", "time"}


def test_same_seed_same_bytes_other_seed_other_noise(plan):
    faults = [parse_fault("noise:0.2"), parse_fault("offset:1")]
    first = csv_from_trace(simulate(plan, faults, seed=11))
    assert csv_from_trace(simulate(plan, faults, seed=11)) == first
    assert csv_from_trace(simulate(plan, faults, seed=12)) != first


def test_noise_draws_are_those_of_earlier_versions(plan):
    # A kind added later (stop) must not change what a seed draws for the others.
    trace = simulate(plan, [parse_fault("noise:1")], seed=7)
    expected = np.random.default_rng([7, 5]).normal(0.0, 1.0, trace.positions_mm.shape)
    np.testing.assert_allclose(trace.positions_mm - simulate(plan).positions_mm, expected)


def test_a_stop_holds_the_path_and_delays_what_follows(plan):
    clean, stopped = simulate(plan), simulate(plan, [parse_fault("stop:0.5")])
    assert len(stopped) == len(clean) + 50
    ideal = ideal_trajectory(plan)
    halt = 0.5 * (ideal.arrival_s[1] + ideal.arrival_s[2])
    holding = (stopped.times_s > halt + 0.01) & (stopped.times_s < halt + 0.49)
    assert np.ptp(stopped.positions_mm[holding], axis=0).max() == 0.0
    np.testing.assert_allclose(stopped.positions_mm[-1], clean.positions_mm[-1])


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
    ("stop:-1", r"stop amount must be in \[0, inf\) s"),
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


# --- with an arm ---------------------------------------------------------------------------

#: A cell of an IRB 2400, fast enough (v3000, 8 m/s^2) that its joints 1 and 3 are at their
#: limits on some moves.
ARM_CELL = np.array([[900, -400, 600], [900, 400, 600], [1100, 0, 900], [800, -300, 500],
                     [1000, 300, 700], [700, -100, 800]], dtype=float)


@pytest.fixture(scope="module", params=["fine", pytest.param("z50", marks=pytest.mark.slow)])
def arm_cell(request):
    plan = arm_plan("abb_irb2400", ARM_CELL, speed="v3000", zone=request.param,
                    acceleration=8000.0)
    return plan, joint_model_of(plan)


def judge_arm(cell, *faults, seed=1, model=None):
    plan, joint_model = cell
    trace = simulate(plan, [parse_fault(f) for f in faults], seed=seed, period_s=PERIOD_S)
    return check_execution(plan, trace, thresholds_for(plan.check),
                           joint_model=model or joint_model)


def test_a_clean_arm_log_passes_every_verdict_at_the_default_thresholds(arm_cell):
    report = judge_arm(arm_cell)
    assert report.passed and report.not_judged == {}
    assert all(set(m.verdicts.values()) == {True} for m in report.moves)
    assert report.max_mm < 1e-6 and max(abs(m.delay_s) for m in report.moves) < 1e-6
    # The arm slows some moves down: the moves are timed against what the arm can do.
    assert report.ideal.limits and report.to_dict()["arm_timing"]["slowed_moves"]
    assert "ideal motion: abb_irb2400's, slowed where a joint's limit needs it" in \
        verdict_table(report)


@pytest.mark.parametrize("fault, verdict", [
    ("miss", "position"),
    ("slow", "time"),
    ("stop", "time"),
    ("overshoot", "position"),
    ("offset", "position"),
    ("noise:0.5", "position"),
    ("joint-slow:1", "time"),
    ("joint-lag:3", "position"),
    ("joint-offset:2", "joint_position"),
    ("joint-noise", "joint_noise"),
])
def test_each_fault_on_an_arm_is_caught_by_its_verdict_only(arm_cell, fault, verdict):
    assert set(failed(judge_arm(arm_cell, fault))) == {verdict}


@pytest.mark.slow
def test_a_slow_joint_delays_the_moves_that_need_it_only(arm_cell):
    plan, _ = arm_cell
    clean = simulate(plan)
    half = 0.5 * PLANNING_SHARE * arm_by_name("abb_irb2400").max_speed_dps[0]
    report = judge_arm(arm_cell)
    fast = {m.index for m, mine in zip(report.moves, moves_samples(report))
            if np.abs(np.diff(clean.joints_deg[mine + report.unjudged_samples, 0])).max()
            / PERIOD_S > half}
    slowed = failed(judge_arm(arm_cell, "joint-slow:1"))["time"]
    assert slowed and slowed <= fast


def moves_samples(report):
    return [np.flatnonzero(report.move == m.index) for m in report.moves]


def test_a_lagging_joint_moves_the_tcp_off_the_path_where_it_moves(arm_cell):
    plan, model = arm_cell
    lagging = simulate(plan, [parse_fault("joint-lag:3:0.05")])
    clean = simulate(plan)
    np.testing.assert_allclose(lagging.joints_deg[5:, 2], clean.joints_deg[:-5, 2], atol=1e-6)
    np.testing.assert_array_equal(lagging.joints_deg[:, [0, 1, 3, 4, 5]],
                                  clean.joints_deg[:, [0, 1, 3, 4, 5]])
    # The TCP is where the joints put it.
    positions, _ = model.tcp_from_joints(lagging.joints_deg)
    np.testing.assert_allclose(lagging.positions_mm, positions, atol=1e-9)


@pytest.mark.slow
def test_readings_faults_leave_the_tcp_on_the_path(arm_cell):
    plan, _ = arm_cell
    clean = simulate(plan)
    for fault in ("joint-offset:2:2", "joint-noise:0.1"):
        faulty = simulate(plan, [parse_fault(fault)], seed=3)
        np.testing.assert_array_equal(faulty.positions_mm, clean.positions_mm)
    offset = simulate(plan, [parse_fault("joint-offset:2:-1.5")])
    np.testing.assert_allclose(offset.joints_deg[:, 1] - clean.joints_deg[:, 1], -1.5)


@pytest.mark.slow
def test_the_arms_limits_judged_with_the_arm_in_the_loop(arm_cell):
    plan, model = arm_cell
    # Limits: the arm's joint 1 range narrowed below what the plan reaches.
    narrow = replace(model, upper_deg=np.array([10.0, 110, 65, 200, 120, 400]))
    report = judge_arm(arm_cell, model=narrow)
    assert set(failed(report)) == {"joint_limits"}
    # Speeds: the arm's joint 1 limit halved, which the arm's motion was not timed for.
    slow = replace(model, speed_deg_s=model.speed_deg_s * np.array([0.5, 1, 1, 1, 1, 1]))
    report = judge_arm(arm_cell, model=slow)
    assert set(failed(report)) == {"joint_speed"}
    assert "joint 1 at" in " ".join(p for m in report.moves for p in m.problems(
        report.thresholds))


def test_another_branch_is_another_configuration(arm_cell):
    plan, model = arm_cell
    flipped = arm_plan("abb_irb2400", ARM_CELL, speed="v3000", zone=plan.program.zone,
                       acceleration=8000.0, slot=4)
    trace = simulate(flipped)  # the same TCP motion, the wrist flipped
    report = check_execution(plan, trace, joint_model=model)
    assert set(failed(report)) == {"configuration"}
    assert "the arm is front up flip, planned front up noflip" in \
        " ".join(report.moves[0].problems(report.thresholds))


def test_joint_faults_need_an_arm_and_name_a_joint(plan):
    with pytest.raises(FaultError, match="joint-lag:2: needs a plan with an arm"):
        simulate(plan, [parse_fault("joint-lag:2")])
    with pytest.raises(FaultError, match="names a joint first, 1 to 6"):
        parse_fault("joint-offset:7:1")
    with pytest.raises(FaultError, match="names a joint first"):
        parse_fault("joint-slow")
    assert parse_fault("joint-offset:3:-2") == Fault("joint-offset", -2.0, 3)


def test_the_simulation_says_where_the_arm_limits_the_speed(arm_cell):
    plan, _ = arm_cell
    run = simulation(plan)
    lines = run.summary()
    assert lines[0].startswith("arm abb_irb2400: joint accelerations model: each joint")
    assert any("joint 1 speed holds the TCP to" in line or "joint 3" in line for line in lines)
    data = run.to_dict()["arm"]
    assert data["slowed_moves"][0].keys() >= {"move", "joint", "limit", "speed_share",
                                              "programmed_s", "arm_s"}
    assert data["arm_s"] > data["programmed_s"]
