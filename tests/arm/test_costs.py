"""The arm's costs of a move, recomputed from a dense path of an independent IK."""

from __future__ import annotations

import numpy as np
import pytest
from dense_moves import follow

from robtest.arm.catalog import arm_by_name, arm_from_parameters
from robtest.arm.costs import Pace, joint_travel_cost, time_cost
from robtest.arm.kinematics import ArmKinematics
from robtest.arm.model import ArmCost, Margins
from robtest.bench.kinematics import random_cell
from robtest.arm.moves import SPEED, decide_moves

V_ORI = 500.0


def decided(kin, n=12, seed=4, speed=1000.0, slow=False):
    tcp = random_cell(n, seed)
    i, j = np.triu_indices(n, 1)
    r = decide_moves(kin, tcp[i], tcp[j], Margins(), speed, V_ORI, slow_down=slow)
    return tcp, i, j, r


def dense(kin, tcp, i, j, r, k, s, speed, n=1500):
    return follow(kin, tcp[i[k]], tcp[j[k]], r.start[k, s], Margins(), speed, V_ORI, n=n)


def programmed(tcp, i, j, k, speed):
    """The programmed duration of the move, from the poses alone."""
    a, b = tcp[i[k]], tcp[j[k]]
    length = np.linalg.norm(b[:3, 3] - a[:3, 3])
    cos = (np.trace(a[:3, :3].T @ b[:3, :3]) - 1) / 2
    angle = np.degrees(np.arccos(np.clip(cos, -1, 1)))
    return max(length / speed, angle / V_ORI), length


def test_joint_travel_is_the_weighted_variation_of_the_dense_path():
    kin = ArmKinematics(arm_by_name("abb_irb2400"))
    tcp, i, j, r = decided(kin)
    weights = (2.0, 1.0, 1.0, 0.5, 0.5, 0.25)
    cost = joint_travel_cost(r, ArmCost("joint_travel", weights), Pace(1000, 2000))
    assert np.isnan(cost[~r.followed]).all() and np.isfinite(cost[r.followed]).all()
    checked = 0
    for k, s in zip(*np.nonzero(r.ok)):
        if checked == 30:
            break
        d = dense(kin, tcp, i, j, r, k, s, 1000)
        variation = np.abs(np.diff(d.joints, axis=0)).sum(axis=0)
        expected = float(np.dot(weights, variation))
        # the proof's cubics between its samples against 1,500 samples of another IK
        assert cost[k, s] == pytest.approx(expected, rel=2e-3, abs=0.02)
        checked += 1
    assert checked == 30


def test_time_at_the_programmed_speed_is_the_trapezoid_of_the_move():
    kin = ArmKinematics(arm_by_name("abb_irb2400"))
    speed, accel = 800.0, 1500.0
    tcp, i, j, r = decided(kin, speed=speed)
    cost = time_cost(r, ArmCost("time"), Pace(speed, accel))
    for k, s in zip(*np.nonzero(r.ok)):
        duration, _ = programmed(tcp, i, j, k, speed)
        length = speed * duration  # the programmed length (the rotation's when it sets the pace)
        if length >= speed * speed / accel:
            expected = duration + speed / accel
        else:
            expected = 2 * np.sqrt(length / accel)
        assert cost[k, s] == pytest.approx(expected, rel=1e-9)


def test_slowed_down_the_time_bounds_the_dense_paths_time():
    kin = ArmKinematics(arm_by_name("abb_irb2400"))
    speed = 2500.0
    tcp, i, j, r = decided(kin, n=16, speed=speed, slow=True)
    blocked = decided(kin, n=16, speed=speed)[3]
    slowed = r.ok & (blocked.status == SPEED)  # accepted because the arm slows down
    assert slowed.any()
    checked = longer = 0
    for k, s in zip(*np.nonzero(slowed)):
        if checked == 25:
            break
        d = dense(kin, tcp, i, j, r, k, s, speed, n=3000)
        duration, _ = programmed(tcp, i, j, k, speed)
        h = 1.0 / (len(d.joints) - 1)
        rate = np.abs(np.diff(d.joints, axis=0)) / h / kin.arm.max_speed_dps  # s per unit t, per joint
        needed = float(np.sum(h * np.maximum(duration, rate.max(axis=1))))
        longer += needed > duration * 1.1  # the joints slow it down
        assert r.cruise_s[k, s] >= needed * (1 - 1e-3)  # an upper bound
        assert r.cruise_s[k, s] <= needed * 1.05  # and a close one
        checked += 1
    assert checked > 0 and longer > 0


def test_joint_accelerations_slow_a_move_when_the_arm_states_them():
    base = arm_by_name("abb_irb2400")
    params = dict(opw=vars(base.opw), offsets_deg=base.offsets_deg, sign_corrections=base.sign_corrections,
                  lower_deg=base.lower_deg, upper_deg=base.upper_deg, max_speed_dps=base.max_speed_dps)
    fast = ArmKinematics(arm_from_parameters(**params))
    gentle = ArmKinematics(arm_from_parameters(**params, max_accel_dps2=[30.0] * 6))
    _, _, _, r0 = decided(fast, n=8)
    _, _, _, r1 = decided(gentle, n=8)
    both = r0.ok & r1.ok
    assert np.allclose(r0.cruise_s[both], np.broadcast_to(r0.duration_s[:, None], both.shape)[both])
    assert np.all(r1.cruise_s[both] >= r0.cruise_s[both] - 1e-12)
    assert np.any(r1.cruise_s[both] > 1.5 * r0.cruise_s[both])
