"""The arm's link capsules: their positions against an independent FK, their defaults, the scene's section."""

from __future__ import annotations

import numpy as np
import pytest

from link_oracle import joint_axes, link_points
from robtest.arm.catalog import arm_by_name, arm_names
from robtest.arm.kinematics import ArmKinematics
from robtest.arm.model import ArmSetup, Frame
from robtest.collide.links import LINKS, LinkSpec, default_radii, link_model, link_segments
from robtest.errors import ArmError, SceneError
from robtest.geometry.segments import segment_segment_sq_distance
from robtest.scene import scene_from_dict

OPW_ARMS = [name for name in arm_names() if arm_by_name(name).opw is not None]


@pytest.mark.parametrize("name", OPW_ARMS)
def test_segments_agree_with_an_independent_fk_of_the_opw_parameters(name):
    arm = arm_by_name(name)
    setup = ArmSetup(arm, base=Frame(at=np.array([100.0, -50, 30]), orientation=(0.9238795, 0, 0, 0.3826834)),
                     tool=Frame(at=np.array([10.0, 20, 150]), orientation=(0.7071068, 0.7071068, 0, 0)))
    kin = ArmKinematics.of(setup)
    model = link_model(setup)
    joints = np.random.default_rng(7).uniform(arm.lower_deg, arm.upper_deg, (300, 6))
    a, b = link_segments(model, kin, joints)
    points = link_points(arm, joints, kin.tool[:3, 3], kin.base)
    assert np.allclose(a, points[:, model.segments], atol=1e-9)
    assert np.allclose(b, points[:, model.segments + 1], atol=1e-9)
    assert np.allclose(b[:, -1], kin.tcp(joints)[:, :3, 3], atol=1e-9)  # the tool ends at the TCP


@pytest.mark.parametrize("name", OPW_ARMS)
def test_the_reach_bounds_hold_in_every_configuration(name):
    """Each segment point's distance to each joint axis is at most the model's bound."""
    arm = arm_by_name(name)
    setup = ArmSetup(arm, tool=Frame(at=np.array([30.0, -40, 200])))
    kin = ArmKinematics.of(setup)
    model = link_model(setup)
    joints = np.random.default_rng(8).uniform(arm.lower_deg, arm.upper_deg, (500, 6))
    pts = link_points(arm, joints, kin.tool[:3, 3])
    axes = joint_axes(arm, joints)
    for k, seg in enumerate(model.segments):
        for u in np.linspace(0, 1, 5):
            p = pts[:, seg] + u * (pts[:, seg + 1] - pts[:, seg])
            for j, (origin, direction) in enumerate(axes):
                off = p - origin
                dist = np.linalg.norm(off - np.sum(off * direction, axis=1)[:, None] * direction, axis=1)
                moved = model.reach[j, k] > 0
                assert np.all(dist <= model.reach[j, k] + 1e-6) or not moved, (LINKS[model.link[k]], j)


def test_default_radii_follow_the_lengths():
    radii = default_radii(arm_by_name("kuka_kr6_r900_2"))
    assert radii == {"base": 140.0, "shoulder": 70.0, "upper_arm": 70.0, "forearm": 50.0, "wrist": 70.0,
                     "tool": 20.0}
    with pytest.raises(ArmError, match="need an OPW arm"):
        default_radii(arm_by_name("ur5e"))


def test_pairs_touching_in_the_zero_pose_are_left_out():
    setup = ArmSetup(arm_by_name("abb_irb2400"), tool=Frame(at=np.array([0.0, 0, 150])))
    model = link_model(setup)
    kin = ArmKinematics.of(setup)
    a, b = link_segments(model, kin, np.zeros((1, 6)))
    pairs = {tuple(p) for p in model.self_pairs.tolist()}
    for i in range(len(model)):
        for j in range(i + 1, len(model)):
            adjacent = model.link[j] - model.link[i] <= 1
            touching = np.sqrt(segment_segment_sq_distance(a[:, i], b[:, i], a[:, j], b[:, j]))[0] <= (
                model.radius[i] + model.radius[j])
            assert ((i, j) in pairs) == (not adjacent and not touching)
    assert link_model(setup, LinkSpec(self_collision=False)).self_pairs.shape == (0, 2)


def test_a_tool_at_the_flange_has_no_capsule_and_links_can_be_left_out():
    arm = arm_by_name("abb_irb2400")
    assert "tool" not in link_model(ArmSetup(arm)).names
    model = link_model(ArmSetup(arm, tool=Frame(at=np.array([0.0, 0, 100]))),
                       LinkSpec(radii={"forearm": 80.0}, disabled=("base",)))
    assert model.names == ("shoulder", "upper_arm", "forearm", "forearm", "wrist", "tool")
    assert model.radius[model.names.index("forearm")] == 80.0


SCENE = {
    "robtest": 1,
    "workspace": {"sphere": {"center": [0, 0, 0], "radius": 2000}},
    "arm": "abb_irb2400",
    "tool": {"at": [0, 0, 150]},
    "points": [{"name": "a", "at": [900, -300, 600]}, {"name": "b", "at": [900, 300, 600]}],
}


def test_the_scene_section_adjusts_the_links():
    scene = scene_from_dict({**SCENE, "arm_links": {"forearm": {"radius": 80}, "base": {"enabled": False},
                                                    "self_collision": False, "resolution": 0.5}})
    assert scene.arm_links == LinkSpec(radii={"forearm": 80.0}, disabled=("base",), self_collision=False,
                                       resolution_mm=0.5)
    assert scene_from_dict(SCENE).arm_links is None


@pytest.mark.parametrize("section, message", [
    ({"forarm": {"radius": 80}}, "arm_links.forarm: unknown key 'forarm' (did you mean 'forearm'?)"),
    ({"forearm": {"radius": -1}}, "arm_links.forearm.radius: must be >= 0, got -1"),
    ({"forearm": {"enabled": "no"}}, "arm_links.forearm.enabled: must be true or false, got 'no'"),
    ({"resolution": 0}, "arm_links.resolution: must be > 0, got 0"),
    ({"tool": 20}, "arm_links.tool: must be a mapping, got 20"),
    ({"ignore_zones": "post"}, "arm_links.ignore_zones: must be a list of zone names, got 'post'"),
    ({"ignore_zones": ["post", "column"]}, "arm_links.ignore_zones[1]: no zone named 'column' in the scene"),
])
def test_a_bad_section_is_located(section, message):
    post = {"name": "post", "cylinder": {"from": [0, 0, 0], "to": [0, 0, 300], "radius": 100}}
    with pytest.raises(SceneError) as info:
        scene_from_dict({**SCENE, "zones": [post], "arm_links": section})
    assert info.value.problems == [message]


def test_the_section_needs_an_arm():
    plain = {k: v for k, v in SCENE.items() if k not in ("arm", "tool")}
    with pytest.raises(SceneError, match="arm_links: needs an arm: section"):
        scene_from_dict({**plain, "arm_links": {"forearm": {"radius": 80}}})


def test_an_ignored_zone_blocks_the_tcp_but_not_the_links():
    """The arm's own column as a zone: it blocks the base link everywhere unless ignored."""
    from robtest.graph.build import build_graph

    column = {"name": "column", "cylinder": {"from": [0, 0, -100], "to": [0, 0, 400], "radius": 250}}
    scene = scene_from_dict({**SCENE, "zones": [column]})
    hit = build_graph(scene)
    assert hit.n_arcs == 0 and hit.blocked_counts().get("base hits column", 0) > 0
    ignored = build_graph(scene_from_dict({**SCENE, "zones": [column], "arm_links": {"ignore_zones": ["column"]}}))
    assert ignored.n_arcs > 0 and ignored.blocked_counts().get("base hits column", 0) == 0
