"""The scene's ``suite`` section: defaults, every value read, every problem located."""

from __future__ import annotations

import pytest

from robtest.errors import SceneError
from robtest.scene.load import load_scene, scene_from_dict
from robtest.scene.model import SuiteSpec
from robtest.scene.suite import COVER_KINDS
from robtest.suite.coverage import COVERAGES

BASE = {
    "robtest": 1,
    "workspace": {"sphere": {"center": [0, 0, 0], "radius": 100}},
    "points": [{"name": "a", "at": [0, 0, 0]}, {"name": "b", "at": [30, 40, 0]}],
}


def _scene(suite):
    return scene_from_dict({**BASE, "suite": suite})


def test_a_scene_without_the_section_has_the_defaults():
    assert scene_from_dict(BASE).suite == SuiteSpec()


def test_every_value_is_read():
    spec = _scene({"trajectories": 4, "cover": "zones", "near": 50, "min_quality": 0.8,
                   "time_limit": 30}).suite
    assert spec == SuiteSpec(trajectories=4, until_covered=None, cover="zones", near_mm=50.0,
                             min_quality=0.8, time_limit_s=30.0)


@pytest.mark.parametrize("value, share", [(True, 1.0), (False, None), (0.95, 0.95), (1, 1.0)])
def test_until_covered_is_true_false_or_a_share(value, share):
    assert _scene({"until_covered": value}).suite.until_covered == share


@pytest.mark.parametrize("suite, message", [
    ({"trajectories": 0}, "suite.trajectories: must be an integer >= 1, got 0"),
    ({"trajectories": 2.5}, "suite.trajectories: must be an integer, got 2.5"),
    ({"trajectories": 10_001}, "suite.trajectories: must be <= 10000, got 10001"),
    ({"until_covered": 1.5}, "suite.until_covered: must be <= 1, got 1.5"),
    ({"until_covered": 0}, "suite.until_covered: must be > 0, got 0"),
    ({"until_covered": "all"}, "suite.until_covered: must be true, false or a share in (0, 1], got 'all'"),
    ({"trajectories": 3, "until_covered": True}, "suite.until_covered: give trajectories or until_covered, not both"),
    ({"cover": "zone"}, "suite.cover: unknown coverage 'zone' (did you mean 'zones'?)"),
    ({"cover": "everything"}, "suite.cover: unknown coverage 'everything' (one of moves, directed-moves"),
    ({"near": 0}, "suite.near: must be > 0, got 0"),
    ({"min_quality": 1.2}, "suite.min_quality: must be <= 1, got 1.2"),
    ({"min_quality": -0.1}, "suite.min_quality: must be >= 0, got -0.1"),
    ({"time_limit": 0}, "suite.time_limit: must be > 0, got 0"),
    ({"k": 3}, "suite.k: unknown key"),
    ([3], "suite: must be a mapping, got a list of 1"),
])
def test_each_problem_is_told_where(suite, message):
    with pytest.raises(SceneError) as caught:
        _scene(suite)
    assert any(p.startswith(message) for p in caught.value.problems), caught.value.problems


def test_problems_of_the_section_carry_the_file_line(tmp_path):
    text = ("robtest: 1\nworkspace: {sphere: {center: [0, 0, 0], radius: 100}}\n"
            "points:\n  - {name: a, at: [0, 0, 0]}\n"
            "suite:\n  trajectories: 3\n  cover: moves\n  min_quality: 2\n")
    path = tmp_path / "cell.yaml"
    path.write_text(text)
    with pytest.raises(SceneError, match=r"cell.yaml:8: suite.min_quality: must be <= 1, got 2"):
        load_scene(path)


def test_the_cover_kinds_are_the_coverages_of_the_suite_package():
    assert tuple(COVERAGES) == COVER_KINDS
