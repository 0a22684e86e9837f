"""URScript emitter: golden programs, units, rotation vectors against an independent formula.

Regenerate the golden files with ``ROBTEST_REGENERATE_GOLDEN=1`` (see test_emit_rapid.py).
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from robtest.emit.urscript import emit_urscript, rotation_vector_from_quaternion
from robtest.errors import EmitError
from robtest.plan import Plan
from robtest.scene.model import ProgramSpec

from test_emit_rapid import GOLDEN, REGENERATE, awkward_plan, fig3_plan, make_plan

MOVEL = re.compile(
    r"^  movel\(p\[([^\]]*)\], a=([-\d.]+), v=([-\d.]+), r=([-\d.]+)\)(?:  # (\d+): .*)?$", re.MULTILINE
)


def matrix_from_quaternion(q) -> np.ndarray:
    w, x, y, z = np.asarray(q, float) / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def matrix_from_rotation_vector(r) -> np.ndarray:
    """Rodrigues' formula, written separately from the emitter's conversion."""
    r = np.asarray(r, float)
    angle = np.linalg.norm(r)
    if angle < 1e-12:
        return np.eye(3)
    k = r / angle
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


@pytest.mark.parametrize("name, plan_factory", [("fig3_traj2.script", fig3_plan),
                                                ("awkward_names.script", awkward_plan)])
def test_urscript_matches_golden(name, plan_factory):
    text = emit_urscript(plan_factory())
    golden = GOLDEN / name
    if REGENERATE:
        golden.write_text(text, encoding="utf-8")
    assert text == golden.read_text(encoding="utf-8")


@pytest.mark.parametrize("plan_factory", [fig3_plan, awkward_plan])
def test_program_structure_units_and_order(plan_factory):
    plan = plan_factory()
    text = emit_urscript(plan)
    code = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    assert code[0] == f"def {plan.program.module}():"
    assert code[-1] == "end"
    moves = MOVEL.findall(text)
    assert len(moves) == len(code) - 2 == len(plan.path)
    for k, (pose, a, v, r, number) in enumerate(moves):
        values = [float(c) for c in pose.split(", ")]
        assert len(values) == 6
        w = plan.waypoints[k]
        np.testing.assert_allclose(np.array(values[:3]) * 1000, w.at, atol=5e-4)  # metres
        q = w.orientation or plan.program.orientation
        np.testing.assert_allclose(matrix_from_rotation_vector(values[3:]), matrix_from_quaternion(q), atol=1e-5)
        assert float(a) == plan.program.acceleration_mm_s2 / 1000
        assert number == ("" if k == 0 else str(k))
    last_r = float(moves[-1][3])
    assert last_r == 0.0  # the program ends at rest


def test_speed_and_blend_conversions():
    plan = awkward_plan()  # 123.4567 mm/s, z10
    moves = MOVEL.findall(emit_urscript(plan))
    assert {m[2] for m in moves} == {"0.123457"}
    assert [m[3] for m in moves] == ["0.01"] * (len(moves) - 1) + ["0"]
    fig3 = MOVEL.findall(emit_urscript(fig3_plan()))  # v500, fine
    assert {(m[2], m[3]) for m in fig3} == {("0.5", "0")}


def test_z0_blend_is_its_radius():
    plan = fig3_plan()
    program = ProgramSpec(**{**plan.program.__dict__, "zone": "z0", "speed": "v7000"})
    moves = MOVEL.findall(emit_urscript(Plan(**{**plan.__dict__, "program": program})))
    assert [(m[2], m[3]) for m in moves] == [("7", "0.0003"), ("7", "0.0003"), ("7", "0")]


def test_rotation_vector_matches_an_independent_formula():
    rng = np.random.default_rng(11)
    q = rng.normal(size=(500, 4))
    q[:20, 1:] *= 1e-9  # near identity
    q[20:40, 0] = 0.0  # exactly half turns
    for quaternion in q:
        r = rotation_vector_from_quaternion(quaternion)
        assert np.linalg.norm(r) <= np.pi + 1e-12
        np.testing.assert_allclose(matrix_from_rotation_vector(r), matrix_from_quaternion(quaternion), atol=1e-9)


def test_rotation_vector_known_values():
    np.testing.assert_allclose(rotation_vector_from_quaternion([0, 1, 0, 0]), [np.pi, 0, 0])
    np.testing.assert_allclose(rotation_vector_from_quaternion([1, 0, 0, 0]), [0, 0, 0])
    s = np.sqrt(0.5)
    np.testing.assert_allclose(rotation_vector_from_quaternion([s, 0, 0, s]), [0, 0, np.pi / 2])
    np.testing.assert_allclose(rotation_vector_from_quaternion([-s, 0, 0, -s]), [0, 0, np.pi / 2])


def test_rotation_vector_rejects_a_zero_quaternion():
    with pytest.raises(EmitError, match="not a unit quaternion"):
        rotation_vector_from_quaternion([0, 0, 0, 0])


@pytest.mark.parametrize(
    "field, value, message",
    [
        ("speed", "vmax", "vmax depends on the robot"),
        ("speed", "fast", "unknown speeddata"),
        ("zone", "z3", "unknown zonedata"),
        ("module", "1st", "not a URScript name"),
        ("module", "def", "not a URScript name"),
        ("acceleration_mm_s2", 0.0, "must be > 0"),
    ],
)
def test_unwritable_settings_raise(field, value, message):
    plan = fig3_plan()
    program = ProgramSpec(**{**plan.program.__dict__, field: value})
    with pytest.raises(EmitError, match=message):
        emit_urscript(Plan(**{**plan.__dict__, "program": program}))


def test_empty_plan_raises():
    with pytest.raises(EmitError, match="no trajectory"):
        emit_urscript(make_plan([], status="unknown"))


def test_names_are_only_in_comments():
    text = emit_urscript(awkward_plan())
    for line in text.splitlines():
        if "movel" in line:
            code = line.split("#")[0]
            assert "pick" not in code and "station" not in code
