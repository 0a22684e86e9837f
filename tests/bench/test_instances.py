"""Random and paper scenes of bench.instances: valid points, every zone kind, uniform, the paper's density."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from robtest.bench.instances import paper_scene, random_scene, scene_yaml
from robtest.cli import main
from robtest.geometry.points import point_distance
from robtest.graph.build import build_graph
from robtest.scene.load import load_scene, scene_from_dict
from robtest.shapes import Box, Capsule, Cylinder, Sphere


def run_random(tmp_path, *options):
    out = tmp_path / "scene.yaml"
    code = main(["random", *options, "-o", str(out)])
    return code, out


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_written_scene_loads_with_valid_points_and_every_kind(tmp_path, seed):
    code, out = run_random(tmp_path, "--points", "200", "--zones", "11", "--seed", str(seed))
    assert code == 0
    scene = load_scene(out)  # the loader's own validation accepts every point
    assert len(scene.points) == 200 and len(scene.zones) == 11
    robot = scene.zones[0]
    assert robot.name == "robot" and isinstance(robot.shape, Cylinder)
    np.testing.assert_allclose(robot.shape.start[:2], scene.workspace.center[:2])
    kinds = {type(z.shape) for z in scene.zones}
    assert kinds == {Sphere, Box, Cylinder, Capsule}
    boxes = [z.shape for z in scene.zones if isinstance(z.shape, Box)]
    assert any(not np.allclose(box.rotation, np.eye(3)) for box in boxes)
    at = scene.positions
    assert np.all(np.linalg.norm(at - scene.workspace.center, axis=1) <= scene.workspace.radius)
    for zone in scene.zones:
        assert np.all(point_distance(zone.shape, at) > scene.clearance)
    assert len(set(scene.names)) == 200


def test_points_fill_the_workspace_uniformly():
    data = random_scene(2000, 1, seed=9)
    at = np.array([p["at"] for p in data["points"]])
    center = np.array(data["workspace"]["sphere"]["center"])
    r = np.linalg.norm(at - center, axis=1) / data["workspace"]["sphere"]["radius"]
    # uniform in a ball: P(r <= x) = x^3 (the robot's body removes little)
    for x in (0.5, 0.8):
        assert np.mean(r <= x) == pytest.approx(x**3, abs=0.03)
    assert np.all(np.round(at, 1) == at)  # 0.1 mm


def test_scene_yaml_round_trips():
    data = random_scene(20, 6, seed=3)
    assert yaml.safe_load(scene_yaml(data)) == data


def test_random_scene_rejects_impossible_counts():
    with pytest.raises(ValueError, match="n_points >= 1"):
        random_scene(0, 3, seed=1)


def test_paper_scene_has_the_density_of_table_1():
    densities = []
    for n in (10, 13, 16):
        for seed in range(10):
            data = paper_scene(n, seed)
            scene = scene_from_dict(data, None, "paper")
            assert [z.name for z in scene.zones] == ["robot"] and scene.cost_kind == "distance"
            densities.append(build_graph(scene).density)
    # Table I: 0.74-0.82 by size, mean 0.77
    assert 0.72 < np.mean(densities) < 0.84
    assert paper_scene(12, 4) == paper_scene(12, 4)
