"""Tasks: keys from the content of their inputs, and what a worker runs."""

from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np
import pytest

from robtest.bench.instances import random_scene, scene_yaml
from robtest.campaign import campaign_from_dict, campaign_tasks, execute_task
from robtest.campaign import tasks as tasks_module
from robtest.campaign.tasks import content_hash
from robtest.graph.build import build_graph
from robtest.graph.columnar import read_columnar
from robtest.plan import plan_scene, search_spec_with
from robtest.scene.load import load_scene, scene_from_dict


def one_campaign(folder: Path, run: dict, scenes=("a.yaml",)) -> list:
    return campaign_tasks(campaign_from_dict({"robtest": 1, "scenes": list(scenes), "run": run}, folder))


def test_the_key_follows_the_content_not_the_file_name(tmp_path):
    data = random_scene(6, 2, seed=3)
    (tmp_path / "a.yaml").write_text(scene_yaml(data))
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "b.json").write_text(json.dumps(data))
    run = {"plan": {"time_limit": 2}}
    (a,) = one_campaign(tmp_path, run)
    (b,) = one_campaign(tmp_path, run, ["sub/b.json"])
    assert a.scene_hash == b.scene_hash and a.key == b.key  # same content, YAML or JSON, any folder
    assert a.folder != b.folder  # each has its own run folder name
    (c,) = one_campaign(tmp_path, {"plan": {"time_limit": 3}})
    assert c.scene_hash == a.scene_hash and c.key != a.key
    (d,) = one_campaign(tmp_path, {"graph": {}})
    assert d.key != a.key
    data["points"][0]["at"][0] += 0.1
    (tmp_path / "a.yaml").write_text(scene_yaml(data))
    (e,) = one_campaign(tmp_path, run)
    assert e.scene_hash != a.scene_hash and e.key != a.key


def test_a_table_the_scene_reads_is_part_of_its_content(tmp_path):
    data = random_scene(3, 0, seed=1)
    data["cost"] = {"table": "costs.csv"}
    (tmp_path / "a.yaml").write_text(scene_yaml(data))
    (tmp_path / "costs.csv").write_text("from,to,cost\np1,p2,5\np2,p3,7\n")
    (first,) = one_campaign(tmp_path, {"plan": {}})
    (tmp_path / "costs.csv").write_text("from,to,cost\np1,p2,5\np2,p3,8\n")
    (second,) = one_campaign(tmp_path, {"plan": {}})
    assert first.key != second.key


def test_content_hash_tells_values_and_types_apart():
    assert content_hash(np.zeros(3)) != content_hash(np.zeros(3, dtype=np.float32))
    assert content_hash(np.zeros((2, 3))) != content_hash(np.zeros((3, 2)))
    assert content_hash([1, 2]) != content_hash((1, 2))
    assert content_hash(0.1 + 0.2) != content_hash(0.3)
    assert content_hash({"a": 1, "b": 2}) == content_hash({"b": 2, "a": 1})


def test_a_plan_task_gives_what_plan_scene_gives(tmp_path):
    (tmp_path / "a.yaml").write_text(scene_yaml(random_scene(9, 3, seed=5)))
    (task,) = one_campaign(tmp_path, {"plan": {"time_limit": 5, "deterministic": True,
                                               "targets": ["rapid", "urscript"], "trace": True}})
    outcome = execute_task(task)
    scene = load_scene(tmp_path / "a.yaml")
    plan, _ = plan_scene(scene, search_spec_with(scene.search, time_limit_s=5.0), deterministic=True)
    assert (outcome.status, outcome.cost, outcome.bound) == (plan.status, plan.cost, plan.bound)
    assert sorted(outcome.files) == ["plan.json", "robtest_trajectory.mod", "robtest_trajectory.script"]
    assert json.loads(outcome.files["plan.json"])["path"] == list(plan.path)
    trace = outcome.figures["trace"]
    assert trace and trace[-1][1] == pytest.approx(outcome.cost)
    assert outcome.worker and outcome.finished >= outcome.started


def test_a_graph_task_writes_the_graph_as_a_columnar_file(tmp_path):
    (tmp_path / "a.yaml").write_text(scene_yaml(random_scene(25, 4, seed=2)))
    (task,) = one_campaign(tmp_path, {"graph": {"json": True}})
    outcome = execute_task(task)
    graph = build_graph(load_scene(tmp_path / "a.yaml"))
    back = read_columnar(io.BytesIO(outcome.files["graph.npz"]))
    assert np.array_equal(back.blocked_by, graph.blocked_by)
    assert json.loads(outcome.files["graph.json"]) == json.loads(json.dumps(graph.to_dict()))
    assert outcome.status == "built" and outcome.figures["arcs"] == graph.n_arcs


def test_a_bad_input_is_a_failed_outcome_not_a_crash(tmp_path):
    (tmp_path / "a.yaml").write_text(scene_yaml(random_scene(5, 2, seed=1)))
    (task,) = one_campaign(tmp_path, {"plan": {"start": "nowhere"}})
    outcome = execute_task(task)
    assert outcome.status == "failed" and "search.start: no point named 'nowhere'" in outcome.error


def test_a_scene_that_does_not_load_gives_tasks_that_carry_its_error(tmp_path):
    (tmp_path / "a.yaml").write_text("robtest: 1\nworkspace: {sphere: {center: [0, 0, 0], radius: -1}}\n")
    tasks = one_campaign(tmp_path, {"plan": {}, "graph": {}})
    assert [t.scene for t in tasks] == [None, None]
    assert tasks[0].scene_hash.startswith("unloadable:") and tasks[0].key != tasks[1].key
    outcome = execute_task(tasks[0])
    assert outcome.status == "failed" and "workspace.sphere.radius: must be > 0" in outcome.error


def test_a_task_runs_its_scene_with_its_arm(tmp_path, monkeypatch):
    (tmp_path / "a.yaml").write_text(scene_yaml(random_scene(6, 2, seed=1)))
    (task,) = one_campaign(tmp_path, {"plan": {"time_limit": 2}})
    seen = []

    def with_arm(scene, name):
        seen.append(name)
        return scene_from_dict(random_scene(7, 2, seed=1))

    monkeypatch.setattr(tasks_module, "apply_arm", with_arm)
    outcome = execute_task(task.__class__(**{**task.__dict__, "arm": "ur5e"}))
    assert seen == ["ur5e"] and outcome.figures["points"] == 7
