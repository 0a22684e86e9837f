"""The arm, base, tool and kinematics sections of a scene: valid ones, every bad input located."""

from __future__ import annotations

import copy
import re

import numpy as np
import pytest
import yaml

from robtest.arm.model import Margins
from robtest.cli import main
from robtest.errors import SceneError
from robtest.scene import load_scene, scene_from_dict

SCENE = {
    "robtest": 1,
    "workspace": {"sphere": {"center": [0, 0, 800], "radius": 2000}},
    "points": [
        {"name": "p10", "at": [900, -300, 600]},
        {"name": "p20", "at": [900, 300, 600]},
        {"name": "p30", "at": [1000, 0, 900], "orientation": [0, 0.7071068, 0, 0.7071068]},
    ],
    "arm": "abb_irb2400",
}

INLINE_OPW = {
    "opw": {"a1": 100, "a2": -135, "b": 0, "c1": 615, "c2": 705, "c3": 755, "c4": 85},
    "offsets": [0, 0, -90, 0, 0, 0],
    "sign_corrections": [1, 1, 1, 1, 1, 1],
    "limits": {"lower": [-180, -100, -60, -200, -120, -400], "upper": [180, 110, 65, 200, 120, 400]},
    "speeds": [150, 150, 150, 360, 360, 450],
}


def scene(**changes):
    data = copy.deepcopy(SCENE)
    for key, value in changes.items():
        if value is None:
            data.pop(key, None)
        else:
            data[key] = value
    return data


def problems(data, tmp_path):
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    with pytest.raises(SceneError) as info:
        load_scene(path)
    return info.value.problems


def test_without_an_arm_nothing_changes():
    assert scene_from_dict(scene(arm=None)).arm is None


def test_a_catalog_arm_with_defaults():
    s = scene_from_dict(scene())
    assert s.arm.arm.name == "abb_irb2400"
    assert s.arm.margins == Margins(joint_deg=1, wrist_deg=5, shoulder_mm=50, elbow_deg=5)
    assert np.allclose(s.arm.base.matrix, np.eye(4)) and np.allclose(s.arm.tool.matrix, np.eye(4))


def test_inline_opw_base_tool_and_margins():
    s = scene_from_dict(scene(
        arm={**INLINE_OPW, "name": "my2400"},
        base={"at": [0, 0, 100], "orientation": [0.7071068, 0, 0, 0.7071068]},
        tool={"at": [0, 0, 150]},
        kinematics={"joint_margin": 2, "wrist_margin": 10, "shoulder_margin": 80, "elbow_margin": 3},
    ))
    assert s.arm.arm.name == "my2400" and s.arm.arm.opw.c3 == 755
    assert s.arm.margins == Margins(2, 10, 80, 3)
    assert s.arm.tool.at.tolist() == [0, 0, 150]
    assert s.arm.base.matrix[:3, 0] == pytest.approx([0, 1, 0], abs=1e-6)


def test_arms_whose_moves_are_not_certified_are_refused_where_named(tmp_path):
    dh = {"dh": {"a": [0, -425, -392.2, 0, 0, 0], "d": [162.5, 0, 0, 133.3, 99.7, 99.6],
                 "alpha": [90, 0, 0, 90, -90, 0]},
          "limits": {"lower": [-360] * 6, "upper": [360] * 6}, "speeds": [180] * 6}
    points = [{"name": "a", "at": [400, 200, 300]}, {"name": "b", "at": [-300, 300, 400]}]
    found = problems(scene(arm=dh, points=points), tmp_path)
    assert any(re.match(r".*scene\.yaml:\d+: arm: inline cannot be planned: robtest certifies the moves of "
                        r"OPW arms with b = 0 only .* a DH arm with an offset wrist", p) for p in found), found
    found = problems(scene(arm="ur5e", points=points), tmp_path)
    assert any("arm: ur5e cannot be planned" in p and "(a UR arm)" in p for p in found), found
    offset = {**INLINE_OPW, "opw": {**INLINE_OPW["opw"], "b": 20}}
    found = problems(scene(arm=offset), tmp_path)
    assert any("lateral shoulder offset b = 20 mm" in p for p in found), found


BAD = {
    "unknown name": (dict(arm="abb_irb240"), "arm: unknown arm 'abb_irb240' (did you mean 'abb_irb2400'?)"),
    "far name": (dict(arm="zzz"), "arm: unknown arm 'zzz' (the catalog: abb_irb120_3_58"),
    "not a name": (dict(arm=5), "arm: must be a catalog name or a mapping of parameters, got 5"),
    "no kind": (dict(arm={k: v for k, v in INLINE_OPW.items() if k != "opw"}), "arm: must have exactly one of opw and dh"),
    "missing length": (dict(arm={**INLINE_OPW, "opw": {"a1": 1}}), "arm.opw.c4: required, missing"),
    "bad length": (dict(arm={**INLINE_OPW, "opw": {**INLINE_OPW["opw"], "c2": -5}}), "arm.opw.c2: must be > 0, got -5"),
    "bad sign": (dict(arm={**INLINE_OPW, "sign_corrections": [1, 1, 2, 1, 1, 1]}), "arm.sign_corrections: each must be 1 or -1"),
    "limits order": (dict(arm={**INLINE_OPW, "limits": {"lower": [0] * 6, "upper": [0] * 6}}),
                     "arm.limits.lower[0]: must be below the upper limit 0, got 0"),
    "no speeds": (dict(arm={k: v for k, v in INLINE_OPW.items() if k != "speeds"}), "arm.speeds: required, missing"),
    "zero speed": (dict(arm={**INLINE_OPW, "speeds": [150, 0, 150, 360, 360, 450]}), "arm.speeds[1]: must be > 0, got 0"),
    "short speeds": (dict(arm={**INLINE_OPW, "speeds": [1, 2]}), "arm.speeds: must be a list of 6 numbers"),
    "unknown inline key": (dict(arm={**INLINE_OPW, "speed": 1}), "arm.speed: unknown key 'speed' (did you mean 'speeds'?)"),
    "base quaternion": (dict(base={"orientation": [1, 1, 0, 0]}), "base.orientation: quaternion [w, x, y, z] must have norm 1"),
    "tool vector": (dict(tool={"at": [0, 0]}), "tool.at: must be a list of 3 numbers"),
    "tool key": (dict(tool={"position": [0, 0, 1]}), "tool.position: unknown key 'position'"),
    "negative margin": (dict(kinematics={"joint_margin": -1}), "kinematics.joint_margin: must be >= 0, got -1"),
    "huge margin": (dict(kinematics={"wrist_margin": 90}), "kinematics.wrist_margin: must be < 90 degrees, got 90"),
    "margin key": (dict(kinematics={"elbo_margin": 2}), "kinematics.elbo_margin: unknown key 'elbo_margin' (did you mean 'elbow_margin'?)"),
    "tool without arm": (dict(arm=None, tool={"at": [0, 0, 1]}), "tool: needs an arm: section"),
    "out of reach": (dict(points=SCENE["points"] + [{"name": "far", "at": [1900, 0, 300]}]),
                     "points[3]: point 'far' is unreachable by abb_irb2400 (out of reach)"),
    "on the axis": (dict(points=SCENE["points"] + [{"name": "top", "at": [0, 10, 1500]}]),
                    "point 'top' is unreachable by abb_irb2400 ("),
}


@pytest.mark.parametrize("case", list(BAD), ids=list(BAD))
def test_bad_input_is_located(case, tmp_path):
    changes, expected = BAD[case]
    found = problems(scene(**changes), tmp_path)
    assert any(expected in p for p in found), found
    assert all(re.match(r".*scene\.yaml:\d+: ", p) for p in found), found


def test_a_point_beyond_a_joint_limit_says_which(tmp_path):
    # close above the base, tool down: the elbow would have to fold beyond its limits
    found = problems(scene(points=SCENE["points"] + [{"name": "up", "at": [200, 0, 1700]}]), tmp_path)
    assert any("'up' is unreachable by abb_irb2400 (" in p and "limit" in p for p in found), found


def test_bad_arm_exits_2_through_the_cli(tmp_path, capsys):
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump(scene(arm="abb_irb240"), sort_keys=False))
    out = tmp_path / "graph.json"
    assert main(["graph", str(path), "--json", str(out)]) == 2
    err = capsys.readouterr().err
    assert "arm: unknown arm 'abb_irb240' (did you mean 'abb_irb2400'?)" in err
    assert "Traceback" not in err and not out.exists()


def test_arm_costs_and_the_joint_speed_mode_are_read():
    s = scene_from_dict(scene(cost={"joint_travel": {"weights": [2, 1, 1, 0.5, 0.5, 0.25]}},
                              kinematics={"joint_speed": "slow"}))
    assert s.cost_kind == "joint_travel" and s.arm_cost.weights == (2, 1, 1, 0.5, 0.5, 0.25)
    assert s.arm.slow_down
    # every move has a cost (0 here: the arm gives each node-to-node move its own)
    assert np.isnan(np.diag(s.cost)).all() and np.nansum(s.cost) == 0 and np.isfinite(s.cost[0, 1:]).all()
    plain = scene_from_dict(scene(cost="joint_travel"))
    assert plain.arm_cost.weights == (1.0,) * 6 and not plain.arm.slow_down
    assert scene_from_dict(scene(cost="time")).arm_cost.kind == "time"
    assert scene_from_dict(scene(cost={"time": None})).arm_cost.kind == "time"
    assert scene_from_dict(scene(arm=None)).arm_cost is None


ARM_NEEDS = {
    "joint travel without an arm": (dict(arm=None, cost="joint_travel"),
                                    "cost: joint_travel is a cost of the arm's motion: it needs an arm: section"),
    "time without an arm": (dict(arm=None, cost={"time": {}}), "cost: time is a cost of the arm's motion"),
    "weights size": (dict(cost={"joint_travel": {"weights": [1, 1]}}),
                     "cost.joint_travel.weights: must be a list of 6 numbers"),
    "negative weight": (dict(cost={"joint_travel": {"weights": [1, 1, -1, 1, 1, 1]}}),
                        "cost.joint_travel.weights[2]: must be within 0 and 1e+06, got -1"),
    "zero weights": (dict(cost={"joint_travel": {"weights": [0] * 6}}),
                     "cost.joint_travel.weights: must have a weight > 0"),
    "weights key": (dict(cost={"joint_travel": {"weight": [1] * 6}}),
                    "cost.joint_travel.weight: unknown key 'weight' (did you mean 'weights'?)"),
    "time options": (dict(cost={"time": {"x": 1}}), "cost.time.x: unknown key 'x'"),
    "cost name": (dict(cost="joint_travl"), "(did you mean 'joint_travel'?)"),
    "joint speed mode": (dict(kinematics={"joint_speed": "slowly"}),
                         "kinematics.joint_speed: must be one of block, slow, got 'slowly' (did you mean 'slow'?)"),
    "reserved zone name": (dict(zones=[{"name": "wrist singularity",
                                        "sphere": {"center": [-900, 0, 600], "radius": 50}}]),
                           "zones[0].name: 'wrist singularity' is reserved with an arm"),
    "vmax": (dict(program={"speed": "vmax"}),
             "program.speed: vmax depends on the robot and has no value in mm/s: with an arm"),
}


@pytest.mark.parametrize("case", list(ARM_NEEDS), ids=list(ARM_NEEDS))
def test_what_an_arm_scene_needs_is_located(case, tmp_path):
    changes, expected = ARM_NEEDS[case]
    found = problems(scene(**changes), tmp_path)
    assert any(expected in p for p in found), found
    assert all(re.match(r".*scene\.yaml:\d+: ", p) for p in found), found


def test_a_zone_may_be_named_like_a_reason_without_an_arm():
    s = scene_from_dict(scene(arm=None, zones=[{"name": "joint 1 limit",
                                                "sphere": {"center": [-900, 0, 600], "radius": 50}}]))
    assert s.zones[0].name == "joint 1 limit"
