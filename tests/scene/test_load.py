"""Loading scenes: the bundled examples, every cost kind, every problem located, within limits."""

from __future__ import annotations

import json
import math
import os
import re
from importlib.resources import files
from pathlib import Path

import numpy as np
import pytest
import yaml

from robtest.errors import SceneError
from robtest.scene import Box, Capsule, Cylinder, Sphere, load_scene, scene_from_dict
from robtest.scene.limits import ReadLimits, format_bytes, machine_memory_bytes
from robtest.scene.model import DEFAULT_ORIENTATION

from scene_cases import BASE, DATA, DELETE, edited, problems_of, robtest, scene_summary

EXAMPLES = files("robtest") / "examples"


@pytest.mark.parametrize("example", ["fig3.yaml", "cell.yaml"])
def test_example_round_trips_through_json_and_dict(example, tmp_path):
    path = Path(str(EXAMPLES / example))
    scene = load_scene(path)
    data = yaml.safe_load(path.read_text())
    as_json = tmp_path / (path.stem + ".json")
    as_json.write_text(json.dumps(data, indent=1))
    assert scene_summary(load_scene(as_json)) == scene_summary(scene)
    assert scene_summary(scene_from_dict(data, source=str(path))) == {
        **scene_summary(scene),
        "name": data["name"],
    }
    assert scene.source == str(path)


def test_fig3_matches_the_file():
    scene = load_scene(Path(str(EXAMPLES / "fig3.yaml")))
    assert scene.names == ("p10", "p20", "p30", "p40", "p50", "p60")
    assert scene.positions[1].tolist() == [-200, 438, 300]
    (robot,) = scene.zones
    assert robot.name == "robot" and isinstance(robot.shape, Cylinder)
    assert robot.shape.start.tolist() == [0, 0, -600] and robot.shape.radius == 120
    assert isinstance(scene.workspace, Sphere) and scene.workspace.radius == 600
    assert scene.clearance == 0.0
    assert scene.cost_kind == "distance"
    assert scene.search.time_limit_s == 5 and scene.search.max_visits == 1
    assert (scene.program.module, scene.program.speed, scene.program.zone) == (
        "trajectories_test", "v500", "fine",
    )
    assert scene.program.orientation == DEFAULT_ORIENTATION


def test_distance_cost_is_euclidean_with_nan_diagonal():
    scene = load_scene(Path(str(EXAMPLES / "cell.yaml")))
    p = scene.positions
    n = len(p)
    assert scene.cost.shape == (n, n)
    assert np.isnan(np.diag(scene.cost)).all()
    for i in range(n):
        for j in range(n):
            if i != j:
                assert scene.cost[i, j] == pytest.approx(math.dist(p[i], p[j]), rel=1e-12)
    assert scene.symmetric_cost


def test_cell_zone_kinds_and_oriented_box():
    scene = load_scene(Path(str(EXAMPLES / "cell.yaml")))
    kinds = {z.name: type(z.shape) for z in scene.zones}
    assert kinds == {"robot": Cylinder, "table": Box, "cabinet": Box, "lamp": Sphere, "pipe": Capsule}
    table = scene.zones[1].shape
    assert table.center.tolist() == [625, 0, -10] and table.half_size.tolist() == [275, 400, 90]
    assert np.array_equal(table.rotation, np.eye(3))
    cabinet = scene.zones[2].shape
    assert cabinet.half_size.tolist() == [125, 175, 250]
    # 45 degrees about z: the box's x axis points along (1, 1, 0) / sqrt 2
    assert cabinet.rotation[:, 0] == pytest.approx([math.sqrt(0.5), math.sqrt(0.5), 0], abs=1e-4)
    assert cabinet.rotation[:, 2] == pytest.approx([0, 0, 1], abs=1e-12)
    assert cabinet.rotation.T @ cabinet.rotation == pytest.approx(np.eye(3), abs=1e-12)


def test_csv_points_table_cost_and_every_section():
    scene = load_scene(DATA / "square.yaml")
    assert scene.names == ("a", "b", "c", "d")
    assert scene.positions.tolist() == [[300, 0, 300], [0, 300, 300], [-300, 0, 300], [0, -300, 300]]
    assert all(p.orientation is None for p in scene.points)
    assert scene.cost_kind == "table"
    expected = np.full((4, 4), np.nan)
    for (i, j), c in {(0, 1): 10, (1, 0): 12.5, (1, 2): 0, (2, 3): 7, (3, 0): 3}.items():
        expected[i, j] = c
    np.testing.assert_array_equal(scene.cost, expected)
    assert not scene.symmetric_cost
    s = scene.search
    assert (s.start, s.end, s.max_visits, s.time_limit_s, s.min_cost) == ("a", None, 2, 2.5, 5)
    p = scene.program
    assert (p.module, p.speed, p.zone, p.tool, p.wobj) == ("square_test", 250.0, "z10", "gripper", "wobj0")
    assert p.orientation == (0, 0, 1, 0) and p.acceleration_mm_s2 == 1500
    assert (scene.check.max_deviation_mm, scene.check.max_delay_s) == (0.5, 0.2)


def test_json_with_tabs_matrix_cost_and_oriented_csv_points():
    scene = load_scene(DATA / "square.json")
    assert scene.name == "square-json"
    assert scene.workspace.radius == 800  # 8e2: an exponent without a dot is a number
    by_name = {p.name: p for p in scene.points}
    assert by_name["a"].at.tolist() == [300, 0, 300]  # columns in any order
    assert by_name["a"].orientation == (0, 1, 0, 0)
    # within 1e-3 of norm 1, then normalised
    assert np.linalg.norm(by_name["b"].orientation) == pytest.approx(1, abs=1e-15)
    assert by_name["c"].orientation is None
    assert scene.cost_kind == "matrix"
    assert np.isnan(np.diag(scene.cost)).all()  # 0 on the diagonal is no arc either
    assert scene.cost[0, 1] == 1 and scene.cost[3, 2] == 3.5
    assert np.isnan(scene.cost[1, 2]) and scene.cost[2, 1] == 8


def test_rapid_points():
    scene = load_scene(DATA / "rapid.yaml")
    assert scene.names == ("ta", "tb")
    assert scene.points[1].at.tolist() == [0, 300, 300]
    assert scene.points[1].orientation == (0, 0, 1, 0)


def test_relative_files_resolve_against_base_dir_for_dicts():
    data = yaml.safe_load((DATA / "square.yaml").read_text())
    scene = scene_from_dict(data, base_dir=DATA, source="square")
    assert scene.names == ("a", "b", "c", "d") and scene.cost[1, 0] == 12.5
    assert scene.source == "square"


def test_defaults():
    scene = scene_from_dict(
        {
            "robtest": 1,
            "workspace": {"sphere": {"center": [0, 0, 0], "radius": 10}},
            "points": [{"name": "a", "at": [0, 0, 0]}],
            "zones": None,
        }
    )
    assert scene.name == "scene" and scene.zones == () and scene.clearance == 0
    assert scene.search.max_visits == 1 and scene.search.start is None
    assert scene.program.speed == "v1000" and scene.program.zone == "fine"
    assert scene.check.max_deviation_mm is None
    assert scene.cost.shape == (1, 1) and np.isnan(scene.cost[0, 0])


def test_point_on_the_workspace_boundary_and_just_beyond_clearance_is_accepted():
    scene = scene_from_dict(
        {
            "robtest": 1,
            "workspace": {"sphere": {"center": [0, 0, 0], "radius": 100}},
            "zones": [{"name": "ball", "sphere": {"center": [50, 0, 0], "radius": 10}}],
            "clearance": 5,
            "points": [{"name": "edge", "at": [0, 100, 0]}, {"name": "near", "at": [65.001, 0, 0]}],
        }
    )
    assert scene.names == ("edge", "near")


@pytest.mark.parametrize("seed", range(4))
def test_random_scenes_are_valid_scene_files(seed, tmp_path):
    from robtest.bench.instances import random_scene, scene_yaml

    data = random_scene(300, 11, seed)
    path = tmp_path / "random.yaml"
    path.write_text(scene_yaml(data))
    scene = load_scene(path)
    assert scene.names == tuple(p["name"] for p in data["points"])
    # exact reading is test_numbers_are_read_exactly's job (it needs a fresh process)
    np.testing.assert_allclose(scene.positions, [p["at"] for p in data["points"]], rtol=1e-15)
    assert [z.name for z in scene.zones] == [z["name"] for z in data["zones"]]


EXACT = """
import sys
from robtest.scene import load_scene
scene = load_scene(sys.argv[1])
print(" ".join(float(v).hex() for v in scene.positions[:, 0]), float(scene.cost[0, 1]).hex())
"""


def _numbers_read_in_a_fresh_process(path: Path) -> list[str]:
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, "-c", EXACT, str(path)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout.split()


DIGITS = {
    "988.8000000000001": "0x1.ee66666666667p+9",
    "-453.40000000000003": "-0x1.c566666666667p+8",
    "0.30000000000000004": "0x1.3333333333334p-2",
    "123.45678901234567": "0x1.edd3c07fb4c98p+6",
}


@pytest.mark.parametrize(
    "zones",
    [
        "[]",
        # importing codac once left the rounding upward for the whole process
        "[{name: blob, implicit: {inequalities: ['x^2 + y^2 + z^2 <= 10^2']}}]",
    ],
    ids=["closed-form zones", "implicit zone"],
)
def test_numbers_are_read_exactly(zones, tmp_path):
    # inline points, then CSV files read after the zones (after codac is imported, if it is)
    path = tmp_path / "s.yaml"
    path.write_text(
        "robtest: 1\nworkspace: {sphere: {center: [0, 0, 0], radius: 2000}}\n"
        f"zones: {zones}\npoints: {{csv: pts.csv}}\ncost: {{table: costs.csv}}\n"
    )
    rows = "".join(f"q{i},{d},0,500\n" for i, d in enumerate(DIGITS))
    (tmp_path / "pts.csv").write_text("name,x,y,z\n" + rows)
    (tmp_path / "costs.csv").write_text("from,to,cost\nq0,q1,988.8000000000001\n")
    assert _numbers_read_in_a_fresh_process(path) == [*DIGITS.values(), DIGITS["988.8000000000001"]]
    path.write_text(path.read_text().replace("{csv: pts.csv}", "[" + ", ".join(
        f"{{name: q{i}, at: [{d}, 0, 500]}}" for i, d in enumerate(DIGITS)) + "]"))
    assert _numbers_read_in_a_fresh_process(path) == [*DIGITS.values(), DIGITS["988.8000000000001"]]


def test_distance_cost_in_blocks_matches_pairwise_norms():
    from robtest.scene.costs import distance_cost

    p = np.random.default_rng(7).uniform(-1000, 1000, (300, 3))  # several row blocks
    cost = distance_cost(p)
    i, j = np.triu_indices(300, 1)
    np.testing.assert_allclose(cost[i, j], np.linalg.norm(p[i] - p[j], axis=1), rtol=1e-14)
    np.testing.assert_array_equal(cost, cost.T)  # symmetric, exactly
    assert np.isnan(np.diag(cost)).all()


# --- bad scenes: every problem at once, each located ------------------------------


CASES = {
    # name: (changes, regex that one problem must match)
    "version missing": ({"robtest": DELETE}, r"robtest: required, missing"),
    "version unsupported": ({"robtest": 2}, r"robtest: unsupported format version 2"),
    "unknown top key": ({"clearence": 5}, r"clearence: unknown key 'clearence' \(did you mean 'clearance'\?\)"),
    "unknown zone key": (
        {"zones__2__sphere": {"center": [0, 500, 500], "radius": 50, "radus": 3}},
        r"zones\[2\]\.sphere\.radus: unknown key 'radus' \(did you mean 'radius'\?\)",
    ),
    "unknown zone kind": (
        {"zones__0": {"name": "robot", "cylindre": {"from": [0, 0, 0], "to": [0, 0, 1], "radius": 1}}},
        r"zones\[0\]\.cylindre: unknown key 'cylindre' \(did you mean 'cylinder'\?\)",
    ),
    "zone without kind": ({"zones__0": {"name": "robot"}}, r"zones\[0\]: must have a zone kind: one of sphere"),
    "zone with two kinds": (
        {"zones__2__capsule": {"from": [0, 0, 0], "to": [1, 0, 0], "radius": 1}},
        r"zones\[2\]: must have exactly one zone kind, got sphere, capsule",
    ),
    "zone name missing": ({"zones__1__name": DELETE}, r"zones\[1\]\.name: required, missing"),
    "zone name duplicate": ({"zones__2__name": "robot"}, r"zones\[2\]\.name: duplicate zone name 'robot' \(first at zones\[0\]\)"),
    "zone name reserved": ({"zones__2__name": "workspace"}, r"zones\[2\]\.name: 'workspace' is reserved"),
    "radius negative": ({"zones__2__sphere__radius": -5}, r"zones\[2\]\.sphere\.radius: must be > 0, got -5"),
    "radius zero": ({"zones__0__cylinder__radius": 0}, r"zones\[0\]\.cylinder\.radius: must be > 0, got 0"),
    "radius bool": ({"zones__2__sphere__radius": True}, r"zones\[2\]\.sphere\.radius: must be a number, got true"),
    "radius string": ({"zones__2__sphere__radius": "big"}, r"zones\[2\]\.sphere\.radius: must be a number, got 'big'"),
    "radius infinite": ({"zones__2__sphere__radius": float("inf")}, r"zones\[2\]\.sphere\.radius: must be a finite number, got inf"),
    "center nan": ({"zones__2__sphere__center": [0, float("nan"), 1]}, r"zones\[2\]\.sphere\.center\[1\]: must be a finite number, got nan"),
    "center too short": ({"zones__2__sphere__center": [0, 1]}, r"zones\[2\]\.sphere\.center: must be a list of 3 numbers, got a list of 2"),
    "center missing": ({"zones__2__sphere__center": DELETE}, r"zones\[2\]\.sphere\.center: required, missing"),
    "box min >= max": (
        {"zones__1__box__max": [500, -100, 100]},
        r"zones\[1\]\.box\.max\[1\]: must be > min\[1\] \(-100\), got -100: the box is empty",
    ),
    "box size zero": (
        {"zones__1__box": {"center": [400, 0, 50], "size": [10, 0, 10]}},
        r"zones\[1\]\.box\.size\[1\]: must be > 0, got 0",
    ),
    "box quaternion norm": (
        {"zones__1__box": {"center": [400, 0, 50], "size": [10, 10, 10], "orientation": [1, 0, 0, 0.1]}},
        r"zones\[1\]\.box\.orientation: quaternion \[w, x, y, z\] must have norm 1 .*got norm 1\.00499",
    ),
    "box min and center mixed": (
        {"zones__1__box": {"min": [0, 0, 0], "max": [1, 1, 1], "center": [0, 0, 0]}},
        r"zones\[1\]\.box\.center: unknown key 'center'",
    ),
    "cylinder zero axis": (
        {"zones__0__cylinder__to": [0, 0, -100]},
        r"zones\[0\]\.cylinder\.to: must differ from 'from': the cylinder's axis has length 0",
    ),
    "capsule zero axis": (
        {"zones__2": {"name": "pipe", "capsule": {"from": [1, 2, 3], "to": [1, 2, 3], "radius": 5}}},
        r"zones\[2\]\.capsule\.to: must differ from 'from': the capsule's axis has length 0",
    ),
    "zones not a list": ({"zones": {"name": "x"}}, r"zones: must be a list of zones, got a mapping"),
    "workspace missing": ({"workspace": DELETE}, r"workspace: required, missing"),
    "workspace kind unknown": ({"workspace": {"box": {"min": [0, 0, 0], "max": [1, 1, 1]}}}, r"workspace\.box: unknown key 'box'"),
    "clearance negative": ({"clearance": -1}, r"clearance: must be >= 0, got -1"),
    "points missing": ({"points": DELETE}, r"points: required, missing"),
    "points empty": ({"points": []}, r"points: no points: at least one is required"),
    "point name duplicate": (
        {"points__2__name": "p1"},
        r"points\[2\]: duplicate point name 'p1' \(first at points\[0\]\)",
    ),
    "point name a number": ({"points__0__name": 10}, r"points\[0\]\.name: must be a string, got 10 \(quote it\)"),
    "point at missing": ({"points__1__at": DELETE}, r"points\[1\]\.at: required, missing"),
    "point unknown key": ({"points__1__orientaton": [1, 0, 0, 0]}, r"points\[1\]\.orientaton: unknown key .*did you mean 'orientation'"),
    "point quaternion norm": ({"points__1__orientation": [2, 0, 0, 0]}, r"points\[1\]\.orientation: quaternion .* got norm 2"),
    "point outside workspace": ({"points__1__at": [0, -1200, 0]}, r"points\[1\]: point 'p2' is outside the workspace \(200 mm beyond it\)"),
    "point inside zone": ({"points__1__at": [400, 0, 50]}, r"points\[1\]: point 'p2' is inside zone 'table'"),
    "point within clearance": (
        {"points__1__at": [0, 500, 445]},
        r"points\[1\]: point 'p2' is 5 mm from zone 'lamp', within the clearance 10 mm",
    ),
    "point touching clearance": (
        {"points__1__at": [0, 500, 440]},
        r"points\[1\]: point 'p2' is 10 mm from zone 'lamp', within the clearance 10 mm",
    ),
    "points source unknown": ({"points": {"cvs": "x.csv"}}, r"points\.cvs: unknown key 'cvs' \(did you mean 'csv'\?\)"),
    "points wrong type": ({"points": "p1 p2"}, r"points: must be a list of \{name, at\} or a mapping"),
    "points file missing": ({"points": {"csv": "nowhere.csv"}}, r"points\.csv: no such file: .*nowhere\.csv"),
    "start unknown": ({"search__start": "p4"}, r"search\.start: unknown point 'p4'"),
    "end unknown close": ({"search__end": "p22"}, r"search\.end: unknown point 'p22' \(did you mean 'p2'\?\)"),
    "max_visits zero": ({"search__max_visits": 0}, r"search\.max_visits: must be an integer >= 1, got 0"),
    "max_visits fraction": ({"search__max_visits": 1.5}, r"search\.max_visits: must be an integer, got 1\.5"),
    "time_limit zero": ({"search__time_limit": 0}, r"search\.time_limit: must be > 0, got 0"),
    "min_cost negative": ({"search__min_cost": -3}, r"search\.min_cost: must be >= 0, got -3"),
    "search unknown key": ({"search__timelimit": 3}, r"search\.timelimit: unknown key .*did you mean 'time_limit'"),
    "speed unknown name": ({"program__speed": "v550"}, r"program\.speed: must be a speeddata name .*got 'v550'"),
    "speed negative": ({"program__speed": -5}, r"program\.speed: must be > 0, got -5"),
    "zone unknown": ({"program__zone": "z25"}, r"program\.zone: must be a zonedata, got 'z25'"),
    "tool not identifier": ({"program__tool": "my tool"}, r"program\.tool: must be an identifier .*got 'my tool'"),
    "module too long": ({"program__module": "m" * 33}, r"program\.module: must be an identifier"),
    "acceleration zero": ({"program__acceleration": 0}, r"program\.acceleration: must be > 0, got 0"),
    "program orientation": ({"program__orientation": [0, 0, 0, 0]}, r"program\.orientation: quaternion .* got norm 0"),
    "check negative": ({"check": {"max_deviation": -1}}, r"check\.max_deviation: must be >= 0, got -1"),
    "check unknown": ({"check": {"max_deviaton": 1}}, r"check\.max_deviaton: unknown key .*did you mean 'max_deviation'"),
    "cost unknown word": ({"cost": "distanse"}, r"cost: must be 'distance', .* got 'distanse' \(did you mean 'distance'\?\)"),
    "cost unknown kind": ({"cost": {"tabel": "c.csv"}}, r"cost\.tabel: unknown key 'tabel' \(did you mean 'table'\?\)"),
    "cost file missing": ({"cost": {"table": "missing.csv"}}, r"cost\.table: no such file: .*missing\.csv"),
    "matrix wrong rows": ({"cost": {"matrix": [[None, 1, 2], [1, None, 2]]}}, r"cost\.matrix: must be a list of 3 rows"),
    "matrix wrong row": (
        {"cost": {"matrix": [[None, 1, 2], [1, None], [1, 2, None]]}},
        r"cost\.matrix\[1\]: must be a list of 3 costs",
    ),
    "matrix negative": (
        {"cost": {"matrix": [[None, 1, 2], [1, None, -2], [1, 2, None]]}},
        r"cost\.matrix\[1\]\[2\]: must be >= 0, got -2",
    ),
    "matrix text": (
        {"cost": {"matrix": [[None, 1, 2], [1, None, "x"], [1, 2, None]]}},
        r"cost\.matrix\[1\]\[2\]: must be a number, got 'x'",
    ),
    "matrix diagonal": (
        {"cost": {"matrix": [[None, 1, 2], [1, 5, 2], [1, 2, None]]}},
        r"cost\.matrix\[1\]\[1\]: the diagonal .* must be null or 0, got 5",
    ),
    "name not text": ({"name": ["a"]}, r"name: must be a string, got a list of 1"),
}


@pytest.mark.parametrize("case", list(CASES), ids=list(CASES))
def test_bad_scene_is_reported_with_its_location(case, tmp_path):
    changes, pattern = CASES[case]
    problems = problems_of(edited(**changes), tmp_path=tmp_path)
    assert any(re.search(pattern, p) for p in problems), problems
    # every problem names the file and a line of it
    assert all(re.match(rf"{re.escape(str(tmp_path / 'scene.yaml'))}:\d+: ", p) for p in problems), problems


def test_the_base_scene_is_valid(tmp_path):
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump(BASE, sort_keys=False))
    assert load_scene(path).names == ("p1", "p2", "p3")


def test_every_problem_is_reported_at_once(tmp_path):
    data = edited(
        clearence=3,
        zones__2__sphere__radius=-5,
        points__2__name="p1",
        search__max_visits=0,
        program__zone="z7",
    )
    problems = problems_of(data, tmp_path=tmp_path)
    assert len(problems) == 5, problems
    lines = [int(re.match(r".*scene\.yaml:(\d+): ", p)[1]) for p in problems]
    assert lines == sorted(lines), problems  # in reading order
    with pytest.raises(SceneError, match=r"5 problems\n  .*zones\[2\]\.sphere\.radius.*\n(.*\n){3}.*clearence"):
        load_scene(tmp_path / "scene.yaml")


LINES = """\
robtest: 1
workspace:
  sphere: {center: [0, 0, 0], radius: 1000}
zones:
  - name: robot
    cylinder:
      from: [0, 0, 0]
      to: [0, 0, 300]
      radius: -5
  - name: lamp
    sphere: {center: [0, 500, 500], radius: 50, radius: 60}
points:
  - {name: a, at: [400, 0, 0]}
  - {name: a, at: [-400, 0, 0]}
search:
  max_visits: 0
"""


def test_problems_carry_the_line_of_the_value(tmp_path):
    problems = problems_of(text=LINES, tmp_path=tmp_path)
    file = str(tmp_path / "scene.yaml")
    assert f"{file}:9: zones[0].cylinder.radius: must be > 0, got -5" in problems
    assert f"{file}:11: zones[1].sphere.radius: duplicate key (first on line 11)" in problems
    assert any(p.startswith(f"{file}:14: points[1]: duplicate point name 'a'") for p in problems)
    assert f"{file}:16: search.max_visits: must be an integer >= 1, got 0" in problems
    assert len(problems) == 4, problems


def test_not_a_mapping(tmp_path):
    problems = problems_of(text="- 1\n- 2\n", tmp_path=tmp_path)
    assert problems == [f"{tmp_path / 'scene.yaml'}:1: (scene): a scene must be a mapping "
                        "(robtest: 1, workspace, points, ...), got a list of 2"]


def test_missing_scene_file(tmp_path):
    with pytest.raises(SceneError, match=r"nope\.yaml: no such file"):
        load_scene(tmp_path / "nope.yaml")


def test_scene_from_dict_locates_by_path_only():
    data = edited(zones__2__sphere__radius=-5)
    with pytest.raises(SceneError, match=r"^mycell: zones\[2\]\.sphere\.radius: must be > 0, got -5$"):
        scene_from_dict(data, source="mycell")


def test_a_point_with_a_bad_position_is_still_known_by_name(tmp_path):
    (tmp_path / "costs.csv").write_text("from,to,cost\np1,p2,1\np2,p3,1\n")
    data = edited(points__1__at=[0, "x", 0], search__end="p2", cost={"table": "costs.csv"})
    problems = problems_of(data, tmp_path=tmp_path)
    assert len(problems) == 1 and re.search(r"points\[1\]\.at\[1\]: must be a number, got 'x'", problems[0])


def test_unreadable_scene_file(tmp_path):
    (tmp_path / "bin.yaml").write_bytes(b"robtest: 1\n\xff\n")
    with pytest.raises(SceneError, match=r"bin\.yaml: not a UTF-8 text file"):
        load_scene(tmp_path / "bin.yaml")
    with pytest.raises(SceneError, match=r"is a folder, not a scene file"):
        load_scene(tmp_path)


def test_no_points_is_reported_alongside_other_problems(tmp_path):
    problems = problems_of(edited(points=[], clearance=-1), tmp_path=tmp_path)
    assert len(problems) == 2 and "points: no points" in problems[1], problems


@pytest.mark.parametrize("text", ["", "# only a comment\n"])
def test_empty_scene_file(text, tmp_path):
    problems = problems_of(text=text, tmp_path=tmp_path)
    assert problems == [f"{tmp_path / 'scene.yaml'}: (scene): a scene must be a mapping "
                        "(robtest: 1, workspace, points, ...), got nothing (an empty file?)"]


# --- limits: what reading a scene may cost ---------------------------------------------


def test_a_scene_too_large_for_the_memory_limit_is_refused_before_its_costs(tmp_path, monkeypatch):
    import robtest.scene.load as load

    def no_costs(*args, **kwargs):
        raise AssertionError("the costs were computed although the scene was refused")

    monkeypatch.setattr(load, "parse_cost", no_costs)
    limits = ReadLimits(max_memory_bytes=3 * 3 * 32 - 1)
    problems = problems_of(edited(), tmp_path=tmp_path, limits=limits)
    assert problems == [
        f"{tmp_path / 'scene.yaml'}:{_line_of(tmp_path, 'points:')}: points: 3 points need about 288 bytes for the "
        "costs and the graph (32 bytes for each of the 3x3 pairs), beyond the memory limit 287 bytes: "
        "use fewer points, or raise the limit (--max-memory)"
    ]


def _line_of(tmp_path, text: str) -> int:
    lines = (tmp_path / "scene.yaml").read_text().splitlines()
    return next(k for k, line in enumerate(lines, 1) if line.startswith(text))


def test_the_default_memory_limit_is_half_of_this_machine():
    limit, named = ReadLimits().memory_limit()
    assert limit == int(machine_memory_bytes() * 0.5)
    assert named.startswith(f"the memory limit {format_bytes(limit)} (50% of this machine's ")


def test_a_scene_at_the_memory_limit_loads():
    assert len(scene_from_dict(edited(), limits=ReadLimits(max_memory_bytes=3 * 3 * 32)).points) == 3


@pytest.mark.slow
def test_a_hundred_thousand_points_are_refused_in_a_real_process(tmp_path):
    rows = "".join(f"q{i},{i % 1000 - 500},{i // 1000 - 50},400\n" for i in range(100_000))
    (tmp_path / "pts.csv").write_text("name,x,y,z\n" + rows)
    (tmp_path / "s.yaml").write_text(
        "robtest: 1\nworkspace: {sphere: {center: [0, 0, 0], radius: 1000}}\npoints: {csv: pts.csv}\n"
    )
    proc = robtest("graph", tmp_path / "s.yaml", timeout=300)
    assert proc.returncode == 2, proc.stderr
    assert re.fullmatch(
        r"robtest graph: .*s\.yaml:3: points: 100000 points need about 298\.0 GiB for the costs and the graph "
        r"\(32 bytes for each of the 100000x100000 pairs\), beyond the memory limit .* GiB \(50% of this "
        r"machine's .*\): use fewer points, or raise the limit \(--max-memory\)\n", proc.stderr), proc.stderr


@pytest.mark.parametrize("source", ["/dev/zero", "FIFO"])
def test_a_scene_that_is_no_file_is_refused_at_once(source, tmp_path):
    if source == "FIFO":
        source = tmp_path / "scene.yaml"
        os.mkfifo(source)
    with pytest.raises(SceneError, match=rf"^{re.escape(str(source))}: is a (character device|FIFO \(a named pipe\)), "
                                         "not a regular file$"):
        load_scene(source)


def test_a_scene_beyond_the_size_limit_is_refused(tmp_path):
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(BASE))
    size = (tmp_path / "s.yaml").stat().st_size
    assert load_scene(tmp_path / "s.yaml", limits=ReadLimits(max_file_bytes=size)).names == ("p1", "p2", "p3")
    with pytest.raises(SceneError, match=rf"s\.yaml: is larger than the limit of {size - 1} bytes$"):
        load_scene(tmp_path / "s.yaml", limits=ReadLimits(max_file_bytes=size - 1))


def test_min_cost_is_bounded_like_costs(tmp_path):
    problems = problems_of(edited(search__min_cost=1e200), tmp_path=tmp_path)
    assert len(problems) == 1 and problems[0].endswith("search.min_cost: must be <= 10000000000000, got 1e+200")


def test_the_scene_keeps_the_lines_of_its_values(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(BASE, sort_keys=False))
    scene = load_scene(path)
    lines = path.read_text().splitlines()
    assert lines[scene.lines[("program", "speed")] - 1].strip() == "speed: v500"
    assert scene_from_dict(BASE).lines == {}


BAD_IN_A_REAL_PROCESS = {
    "octal-looking point": ("points: [{name: a, at: [0250, 1:30, 0]}]\n",
                            "s.yaml:3: points[0].at[1]: must be a number, got '1:30'"),
    "degenerate cylinder": ("zones: [{name: w, cylinder: {from: [0, 0, 0], to: [0, 0, 1e-163], radius: 9}}]\n"
                            "points: [{name: a, at: [500, 0, 0]}]\n",
                            "s.yaml:3: zones[0].cylinder.to: is 1e-163 mm from 'from': the cylinder's axis must be at least 0.001 mm long"),
    "far point": ("points: [{name: a, at: [1e308, 0, 0]}]\n",
                  "s.yaml:3: points[0]: point 'a': coordinates must be within ±1000000 mm (1 km)"),
}


@pytest.mark.parametrize("case", list(BAD_IN_A_REAL_PROCESS))
def test_bad_input_exits_2_with_the_location_in_a_real_process(case, tmp_path):
    body, message = BAD_IN_A_REAL_PROCESS[case]
    (tmp_path / "s.yaml").write_text("robtest: 1\nworkspace: {sphere: {center: [0, 0, 0], radius: 1000}}\n" + body)
    proc = robtest("plan", "s.yaml", "--json", "out.json", cwd=tmp_path)
    assert proc.returncode == 2 and message in proc.stderr, proc.stderr
    assert "Traceback" not in proc.stderr and not (tmp_path / "out.json").exists()


def test_a_text_file_given_as_a_scene_is_not_printed(tmp_path):
    (tmp_path / "netrc").write_text("machine example.com login me password hunter2\n")
    with pytest.raises(SceneError) as info:
        load_scene(tmp_path / "netrc")
    assert info.value.problems == [f"{tmp_path / 'netrc'}:1: (scene): a scene must be a mapping "
                                   "(robtest: 1, workspace, points, ...), got a text of 45 characters"]


def test_a_scene_at_the_bounds_plans_into_a_json_result():
    from robtest.plan import plan_scene

    data = edited(workspace={"sphere": {"center": [0, 0, 0], "radius": 1e6}}, zones=[], clearance=0,
                  points=[{"name": "far", "at": [1e6, 0, 0]}, {"name": "near", "at": [-1e6, 0, 0]}],
                  search={"time_limit": 2})
    plan, _ = plan_scene(scene_from_dict(data))
    text = json.dumps(plan.to_dict(), allow_nan=False)  # strict JSON: no inf, no nan
    assert json.loads(text)["cost"] == 2e6
