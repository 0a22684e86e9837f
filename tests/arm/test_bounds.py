"""The proof's ingredients checked one by one: the envelope bound, and the derivative bounds of the joints."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from robtest.arm import moves as M
from robtest.arm.catalog import arm_by_name
from robtest.arm.kinematics import ArmKinematics, wrap_deg
from robtest.arm.model import Frame, Margins


def test_lowest_is_below_every_function_it_can_be():
    rng = np.random.default_rng(0)
    x = np.linspace(0, 1, 2001)
    for _ in range(300):
        a, b, c, w = rng.normal(size=4)
        g = a + b * x + c * np.sin(w * 3 * x)  # |g''| <= |c| (3w)^2
        d = b + c * 3 * w * np.cos(w * 3 * x)
        m2 = abs(c) * (3 * w) ** 2
        low = M._lowest(g[0], d[0], g[-1], d[-1], m2, 1.0)
        assert low <= g.min() + 1e-12
        assert M._span(g[0], d[0], g[-1], d[-1], np.abs(d).max(), m2, 1.0)[1] >= g.max() - 1e-12


def test_lowest_without_a_curvature_bound_knows_nothing():
    assert M._lowest(1.0, 0.0, 1.0, 0.0, np.inf, 1.0) == -np.inf


@pytest.mark.parametrize("name", ["abb_irb2400"] + [pytest.param(n, marks=pytest.mark.slow) for n in (
    "kuka_kr6_r900_2", "kuka_kr16_2", "fanuc_lrmate200id", "abb_irb120_3_58", "abb_irb6700_200_260")])
def test_derivative_bounds_hold_on_every_proved_interval(name):
    arm = arm_by_name(name)
    kin = ArmKinematics(arm, tool=Frame(np.array([20.0, 0.0, 100.0])))
    rng = np.random.default_rng(7)
    n = 40
    q = rng.uniform(0.7 * arm.lower_deg, 0.7 * arm.upper_deg, size=(n, 6))
    start = kin.tcp(q)
    end = start.copy()
    end[:, :3, 3] += rng.normal(size=(n, 3)) * 150
    end[:, :3, :3] = Rotation.from_rotvec(rng.normal(size=(n, 3)) * 0.4).as_matrix() @ start[:, :3, :3]
    margins = Margins(joint_deg=0, wrist_deg=2, shoulder_mm=20, elbow_deg=2)
    ctx = M._Context(kin, margins)
    mv = M._moves(ctx, start, end, 200.0, 90.0, M.Resolution())
    move = np.arange(n)
    t0 = rng.uniform(0, 0.8, n)
    t1 = t0 + rng.uniform(0.02, 0.2, n)
    checked = 0
    for slot in range(8):
        e0 = M._evaluate(ctx, mv, move, t0).pick(move, np.full(n, slot))
        e1 = M._evaluate(ctx, mv, move, t1).pick(move, np.full(n, slot))
        ok, _, m1, m2 = M._bounds(ctx, mv, move, t1 - t0, e0, e1)
        for k in np.flatnonzero(ok[:, 0]):
            ts = np.linspace(t0[k], t1[k], 801)
            dense = M._evaluate(ctx, mv, np.full(len(ts), k), ts)
            qd = dense.qd[:, slot]
            assert np.all(np.isfinite(qd))
            assert np.all(np.abs(qd) <= m1[k, 0] * (1 + 1e-9) + 1e-9), (k, slot)
            second = np.abs(np.diff(qd, axis=0)) / np.diff(ts)[:, None]
            assert np.all(second <= m2[k, 0] * (1 + 1e-6) + 1e-6), (k, slot)
            steps = wrap_deg(np.diff(dense.q[:, slot], axis=0))
            assert np.all(np.abs(steps) < 10)  # the slot's solution is continuous there
            assert np.all(dense.r >= margins.shoulder_mm)
            checked += 1
    assert checked >= 10
