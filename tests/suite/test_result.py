"""The suite file: written, read back trajectory by trajectory, each trajectory a result file of
its own, and every damage told where."""

from __future__ import annotations

import json
from importlib.resources import files

import pytest

from robtest.errors import PlanFileError
from robtest.io import json_text
from robtest.plan import read_plan
from robtest.scene.load import load_scene
from robtest.scene.model import SuiteSpec
from robtest.suite import read_suite, suite_scene
from robtest.suite.result import is_suite_file, suite_from_dict


@pytest.fixture(scope="module")
def suite_dict():
    scene = load_scene(files("robtest") / "examples" / "fig3.yaml")
    suite, _ = suite_scene(scene, SuiteSpec(trajectories=3, time_limit_s=5), deterministic=True)
    return suite, suite.to_dict(deterministic=True)


def test_the_contract_fields_are_there(suite_dict):
    suite, data = suite_dict
    assert data["robtest"] == 1 and data["scene"] == "fig3"
    assert len(data["trajectories"]) == len(suite.trajectories) == 3
    c = data["coverage"]
    assert (c["moves"], c["reachable"], c["bound"]) == (suite.coverage.moves, suite.coverage.reachable,
                                                         suite.coverage.bound)
    assert c["moves"] <= c["bound"] <= c["reachable"]
    assert [a["trajectory"] for a in data["added"]] == [1, 2, 3]
    assert sum(a["moves"] for a in data["added"]) == c["moves"]
    assert data["quality"]["reference"] == "optimum" and data["suite"]["trajectories"] == 3


def test_written_and_read_back(tmp_path, suite_dict):
    suite, data = suite_dict
    path = tmp_path / "suite.json"
    path.write_text(json_text(data))
    assert is_suite_file(path)
    back = read_suite(path)
    assert back.scene == "fig3" and back.status == suite.status
    assert [p.path for p in back.trajectories] == [p.path for p in suite.trajectories]
    assert [p.cost for p in back.trajectories] == pytest.approx([p.cost for p in suite.trajectories])
    assert [p.program.module for p in back.trajectories] == [p.program.module for p in suite.trajectories]
    # each trajectory alone is a result file robtest check and simulate take
    for k, result in enumerate(data["trajectories"]):
        one = tmp_path / f"trajectory-{k + 1}.json"
        one.write_text(json_text(result))
        assert not is_suite_file(one)
        assert read_plan(one).path == suite.trajectories[k].path


def _line_of_element(text: str, k: int) -> int:
    """The line where trajectories[k] opens, found by counting the objects at its depth."""
    depth, seen, started = 0, -1, False
    for number, line in enumerate(text.splitlines(), start=1):
        if '"trajectories": [' in line and depth == 1:
            started = True
            depth += 1
            continue
        if started and depth == 2 and line.strip() == "{":
            seen += 1
            if seen == k:
                return number
        depth += line.count("{") + line.count("[") - line.count("}") - line.count("]")
    raise AssertionError("no such trajectory")


def test_a_damaged_trajectory_is_told_by_file_line_and_index(tmp_path, suite_dict):
    _, data = suite_dict
    damaged = json.loads(json.dumps(data))
    damaged["trajectories"][1]["status"] = "done"
    damaged["trajectories"][2]["waypoints"][0]["at"] = [0, 0]
    text = json_text(damaged)
    path = tmp_path / "suite.json"
    path.write_text(text)
    with pytest.raises(PlanFileError) as caught:
        read_suite(path)
    problems = caught.value.problems
    assert len(problems) == 2
    assert problems[0].startswith(f"{path}:{_line_of_element(text, 1)}: trajectories[1]")
    assert "status: must be one of optimal, feasible, infeasible, unknown, got 'done'" in problems[0]
    assert problems[1].startswith(f"{path}:{_line_of_element(text, 2)}: trajectories[2]")
    assert "waypoints[0].at" in problems[1]


@pytest.mark.parametrize("data, message", [
    ([], "not a robtest suite file"),
    ({"robtest": 2, "trajectories": []}, "robtest: unsupported suite file version 2"),
    ({"robtest": 1, "trajectories": {"a": 1}}, "trajectories: must be a list of result files"),
])
def test_what_is_not_a_suite_file_is_refused(data, message):
    with pytest.raises(PlanFileError, match=message):
        suite_from_dict(data, "s.json")


def test_unreadable_files_are_told(tmp_path):
    with pytest.raises(PlanFileError, match="no such file"):
        read_suite(tmp_path / "none.json")
    with pytest.raises(PlanFileError, match="is a folder"):
        read_suite(tmp_path)
    broken = tmp_path / "broken.json"
    broken.write_text('{"robtest": 1,\n "trajectories": [\n')
    with pytest.raises(PlanFileError, match=r"broken.json:\d+"):
        read_suite(broken)
    assert not is_suite_file(broken) and not is_suite_file(tmp_path / "none.json")
