"""The ``implicit`` kind in scene files: loading, located errors, placement checks."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from robtest.errors import SceneError
from robtest.scene import load_scene, scene_from_dict
from robtest.scene.model import Implicit

TANK = "(x/300)^2 + (y/200)^2 + ((z-400)/100)^2 <= 1"


def scene_data(zone_spec=None, workspace=None, points=None) -> dict:
    return {
        "robtest": 1,
        "name": "implicit-cell",
        "workspace": workspace or {"sphere": {"center": [0, 0, 0], "radius": 1000}},
        "zones": [{"name": "tank", "implicit": zone_spec}] if zone_spec is not None else [],
        "points": points
        or [{"name": "p1", "at": [-500, 0, 400]}, {"name": "p2", "at": [500, 0, 400]}],
    }


def problems_of(data) -> list[str]:
    with pytest.raises(SceneError) as info:
        scene_from_dict(data)
    return info.value.problems


def test_implicit_zone_and_workspace_load(tmp_path):
    path = tmp_path / "cell.yaml"
    path.write_text(
        textwrap.dedent(
            f"""\
            robtest: 1
            name: tank-cell
            workspace:
              implicit:
                inequalities: ["x^2 + y^2 + z^2 <= 1000^2", "z >= -100"]
            zones:
              - name: tank
                implicit:
                  inequalities: ["{TANK}"]
                  box: [[-300, 300], [-200, 200], [300, 500]]
            points:
              - {{name: p1, at: [-500, 0, 400]}}
              - {{name: p2, at: [500, 0, 400]}}
            """
        )
    )
    scene = load_scene(path)
    assert isinstance(scene.workspace, Implicit)
    assert scene.workspace.inequalities == ("x^2 + y^2 + z^2 <= 1000^2", "z >= -100")
    assert scene.workspace.box is None
    tank = scene.zones[0].shape
    assert tank.inequalities == (TANK,)
    np.testing.assert_array_equal(tank.box, [[-300, 300], [-200, 200], [300, 500]])


def test_syntax_error_names_the_inequality_line_and_column(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(
        textwrap.dedent(
            """\
            robtest: 1
            workspace: {sphere: {center: [0, 0, 0], radius: 1000}}
            zones:
              - name: tank
                implicit:
                  inequalities:
                    - "x^2 + y^2 <= 100^2"
                    - "sqrt(x^2 + y^2 <= 1"
            points: [{name: p1, at: [500, 0, 0]}]
            """
        )
    )
    with pytest.raises(SceneError) as info:
        load_scene(path)
    assert info.value.problems == [
        f"{path}:8: zones[0].implicit.inequalities[1]: col 16: expected ')', found '<='"
    ]


@pytest.mark.parametrize(
    "spec, message",
    [
        ({"inequalities": []}, r"zones\[0\]\.implicit\.inequalities: must be a non-empty list"),
        ({"inequalities": TANK}, r"zones\[0\]\.implicit\.inequalities: must be a non-empty list"),
        ({"inequalities": [3]}, r"zones\[0\]\.implicit\.inequalities\[0\]: must be a string"),
        ({"inequalities": ["x <= 1 <= 2"]}, r"inequalities\[0\]: col 8: only one comparison"),
        ({"inequalities": ["1 <= 2"]}, r"inequalities\[0\]: col 1: the inequality does not depend"),
        ({}, r"zones\[0\]\.implicit\.inequalities: required, missing"),
        ({"inequalities": [TANK], "bxo": 1}, r"zones\[0\]\.implicit\.bxo: unknown key.*'box'"),
        ({"inequalities": [TANK], "box": [[0, 1], [0, 1]]}, r"implicit\.box: must be a list of 3"),
        ({"inequalities": [TANK], "box": [[0, 1], [0, 1], [0]]}, r"implicit\.box\[2\]: must be a list of 2"),
        ({"inequalities": [TANK], "box": [[0, 1], [2, 1], [0, 1]]}, r"implicit\.box\[1\]: low must be < high"),
    ],
)
def test_bad_implicit_zone_is_located(spec, message):
    problems = problems_of(scene_data(spec))
    assert len(problems) == 1, problems
    assert re.search(message, problems[0]), problems[0]


def test_every_bad_inequality_is_reported_at_once():
    problems = problems_of(scene_data({"inequalities": ["x +", "(y", "z <= 1"]}))
    assert [p.split(":")[0] for p in problems] == [
        "zones[0].implicit.inequalities[0]",
        "zones[0].implicit.inequalities[1]",
    ]


def test_point_inside_an_implicit_zone_is_reported():
    points = [{"name": "p1", "at": [-500, 0, 400]}, {"name": "inside", "at": [0, 0, 400]}]
    problems = problems_of(scene_data({"inequalities": [TANK]}, points=points))
    assert problems == ["points[1]: point 'inside' is inside zone 'tank'"]


def test_point_outside_an_implicit_workspace_is_reported():
    workspace = {"implicit": {"inequalities": ["x^2 + y^2 + z^2 <= 1000^2", "z >= 0"]}}
    points = [{"name": "p1", "at": [-500, 0, 400]}, {"name": "low", "at": [0, 0, -10]}]
    problems = problems_of(scene_data(workspace=workspace, points=points))
    assert problems == ["points[1]: point 'low' is outside the workspace"]


CELL = """\
robtest: 1
name: tank-cell
workspace:                      # a ball less a column round the robot's axis
  implicit:
    inequalities: ["x^2 + y^2 + z^2 <= 1000^2", "x^2 + y^2 >= 50^2"]
zones:
  - name: tank
    implicit:
      inequalities: ["(x/300)^2 + (y/200)^2 + ((z-400)/100)^2 <= 1"]
      box: [[-300, 300], [-200, 200], [300, 500]]
  - name: ring
    implicit:
      inequalities: ["(sqrt(x^2 + y^2) - 600)^2 + z^2 <= 90^2"]
points:
  - {name: p1, at: [-500, 100, 400]}
  - {name: p2, at: [500, 100, 400]}
  - {name: p3, at: [0, -800, 0]}
  - {name: p4, at: [-100, 0, 0]}
  - {name: p5, at: [100, 0, 0]}
"""


def run_cli(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "robtest", *args], cwd=cwd, capture_output=True, text=True, timeout=120
    )


def test_robtest_graph_reports_interval_zone_stats(tmp_path):
    (tmp_path / "cell.yaml").write_text(CELL)
    done = run_cli("graph", "cell.yaml", "--json", "graph.json", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    graph = json.loads((tmp_path / "graph.json").read_text())
    blocked = {(a, b): by for a, b, by in graph["blocked"]}
    assert blocked[("p1", "p2")] == "tank"  # straight through the tank
    assert blocked[("p3", "p4")] == "ring"  # across the torus' tube
    assert blocked[("p4", "p5")] == "workspace"  # through the column
    assert ("p1", "p4") not in blocked
    for name in ("workspace", "tank", "ring"):
        assert re.search(rf"^\s*{name}\s+\d+\s+\d+\s+0\s+.*interval", done.stdout, re.M), done.stdout


def test_robtest_graph_bad_inequality_exits_2_without_output(tmp_path):
    (tmp_path / "cell.yaml").write_text(CELL.replace("((z-400)/100)^2", "((z-400)/100^2"))
    done = run_cli("graph", "cell.yaml", "--json", "graph.json", cwd=tmp_path)
    assert done.returncode == 2
    assert "cell.yaml:9: zones[0].implicit.inequalities[0]: col 40: expected ')', found '<='" in done.stderr
    assert "Traceback" not in done.stderr
    assert not (tmp_path / "graph.json").exists()


def test_docstring_examples():
    import doctest

    from robtest.scene import implicit as module

    failures, tried = doctest.testmod(module, raise_on_error=False)[:2]
    assert tried > 0 and failures == 0


def _saddle_scene(**limits):
    # x y along a -> b is -(500 - 1000 t)^2 <= 0: free, but only bisection shows it
    zone = {"inequalities": ["x*y >= 1000"], "box": [[-600, 600], [-600, 600], [-10, 10]], **limits}
    return scene_from_dict({
        "robtest": 1,
        "workspace": {"sphere": {"center": [0, 0, 0], "radius": 1000}},
        "zones": [{"name": "saddle", "implicit": zone}],
        "points": [{"name": "a", "at": [-500, 500, 0]}, {"name": "b", "at": [500, -500, 0]}],
    })


def test_scene_sets_the_refutation_limits_of_a_zone():
    from robtest.graph.build import build_graph

    default = build_graph(_saddle_scene())
    starved = build_graph(_saddle_scene(max_boxes=1))
    coarse = build_graph(_saddle_scene(precision=1e4))
    stats = {name: next(s for s in g.zone_stats if s.name == "saddle")
             for name, g in (("default", default), ("starved", starved), ("coarse", coarse))}
    assert (stats["default"].free, stats["default"].undecided) == (1, 0) and default.n_arcs == 2
    assert (stats["starved"].free, stats["starved"].undecided) == (0, 1) and starved.n_arcs == 0
    assert (stats["coarse"].free, stats["coarse"].undecided) == (0, 1)


@pytest.mark.parametrize("limits, message", [
    ({"precision": 0}, r"zones\[0\]\.implicit\.precision: must be > 0, got 0"),
    ({"max_boxes": 0}, r"zones\[0\]\.implicit\.max_boxes: must be an integer >= 1, got 0"),
    ({"max_boxes": 2.5}, r"zones\[0\]\.implicit\.max_boxes: must be an integer"),
])
def test_bad_refutation_limits_are_located(limits, message):
    with pytest.raises(SceneError, match=message):
        _saddle_scene(**limits)
