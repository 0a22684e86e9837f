"""Campaign files: read like scenes, every problem located, nothing run or written."""

from __future__ import annotations

from pathlib import Path

import pytest

from robtest.bench.instances import random_scene, scene_yaml
from robtest.campaign import arms, load_campaign
from robtest.campaign.kinds import GraphSettings, PlanSettings
from robtest.campaign.spec import RandomScene, SceneFile
from robtest.errors import SceneError


def campaign_file(tmp_path: Path, text: str, scenes: int = 2) -> Path:
    cells = tmp_path / "cells"
    cells.mkdir(exist_ok=True)
    for k in range(scenes):
        (cells / f"c{k}.yaml").write_text(scene_yaml(random_scene(5, 2, seed=k)))
    path = tmp_path / "nightly.yaml"
    path.write_text(text)
    return path


def problems(path: Path) -> list[str]:
    with pytest.raises(SceneError) as info:
        load_campaign(path)
    return info.value.problems


def test_the_contract_example_reads(tmp_path):
    path = campaign_file(tmp_path, """robtest: 1
scenes:
  - cells/*.yaml
  - random: {points: [20, 50], zones: 4, seeds: [1, 2, 3]}
run: {plan: {time_limit: 5}}
results: results/
""")
    campaign = load_campaign(path)
    assert campaign.name == "nightly" and campaign.arms == (None,) and campaign.retries == 2
    assert campaign.scenes[:2] == (SceneFile(tmp_path / "cells" / "c0.yaml", "cells/c0.yaml"),
                                   SceneFile(tmp_path / "cells" / "c1.yaml", "cells/c1.yaml"))
    assert campaign.scenes[2:] == tuple(RandomScene(p, 4, s) for p in (20, 50) for s in (1, 2, 3))
    assert [r.kind for r in campaign.runs] == ["plan"]
    assert campaign.runs[0].settings == PlanSettings(time_limit_s=5.0)
    assert campaign.results == tmp_path / "results"


def test_every_setting_and_several_run_kinds(tmp_path):
    path = campaign_file(tmp_path, """robtest: 1
name: lab
scenes: [cells/c0.yaml, cells/*.yaml, {random: {points: 6}}, {paper: {points: [10, 11], seeds: 10001}}]
run:
  plan: {time_limit: 2, solver: dfs, workers: 1, deterministic: true, start: p1, end: p2,
         min_cost: 10, max_visits: 2, targets: [rapid, urscript], trace: true}
  graph: {json: true}
retries: 0
""")
    campaign = load_campaign(path)
    assert campaign.name == "lab" and campaign.retries == 0
    # a file named twice (by name and by a glob) is one scene
    assert [s.label for s in campaign.scenes] == ["cells/c0.yaml", "cells/c1.yaml", "random-6-6-0",
                                                   "paper-10-10001", "paper-11-10001"]
    assert len(campaign.scenes[-1].load().points) == 11
    assert campaign.runs[0].settings == PlanSettings(2.0, "dfs", 1, True, "p1", "p2", 10.0, 2,
                                                     ("rapid", "urscript"), True)
    assert campaign.runs[1].settings == GraphSettings(json=True)


@pytest.mark.parametrize("text, expected", [
    ("robtest: 2\nscenes: [cells/*.yaml]\nrun: {plan: {}}\n",
     "nightly.yaml:1: robtest: unsupported format version 2"),
    ("robtest: 1\nscenes: [cells/*.yml]\nrun: {plan: {}}\n",
     "nightly.yaml:2: scenes[0]: no file matches 'cells/*.yml'"),
    ("robtest: 1\nscenes: [cells/none.yaml]\nrun: {plan: {}}\n",
     "nightly.yaml:2: scenes[0]: no such file 'cells/none.yaml'"),
    ("robtest: 1\nscenes: [cells]\nrun: {plan: {}}\n",
     "nightly.yaml:2: scenes[0]: 'cells' is a folder; name its files or a glob such as 'cells/*.yaml'"),
    ("robtest: 1\nscenes: []\nrun: {plan: {}}\n",
     "nightly.yaml:2: scenes: must be a non-empty list"),
    ("robtest: 1\nscenes:\n  - random: {points: 0, seeds: [1, x]}\nrun: {plan: {}}\n",
     "nightly.yaml:3: scenes[0].random.points: must be an integer >= 1, got 0"),
    ("robtest: 1\nscenes:\n  - random: {points: 5, seeds: [1, x]}\nrun: {plan: {}}\n",
     "nightly.yaml:3: scenes[0].random.seeds[1]: must be an integer, got 'x'"),
    ("robtest: 1\nscenes:\n  - randon: {points: 5}\nrun: {plan: {}}\n",
     "nightly.yaml:3: scenes[0].randon: unknown scene source 'randon' (did you mean 'random'?)"),
    ("robtest: 1\nscenes:\n  - paper: {points: 10, zones: 2}\nrun: {plan: {}}\n",
     "nightly.yaml:3: scenes[0].paper.zones: unknown key 'zones' (allowed: points, seeds)"),
    ("robtest: 1\nscenes: [cells/*.yaml]\nrun: {suite: {k: 3}}\n",
     "nightly.yaml:3: run.suite: unknown run kind 'suite' (allowed: plan, graph)"),
    ("robtest: 1\nscenes: [cells/*.yaml]\nrun: plan\n",
     "nightly.yaml:3: run: must be a mapping of run kinds (plan, graph) to their settings, got 'plan'"),
    ("robtest: 1\nscenes: [cells/*.yaml]\nrun:\n  plan:\n    time_limit: -1\n",
     "nightly.yaml:5: run.plan.time_limit: must be > 0, got -1"),
    ("robtest: 1\nscenes: [cells/*.yaml]\nrun:\n  plan:\n    workers: 999999999999999999999\n",
     "nightly.yaml:5: run.plan.workers: must be <= 256, got 999999999999999999999"),
    ("robtest: 1\nscenes: [cells/*.yaml]\nrun:\n  plan:\n    solver: cpstat\n",
     "nightly.yaml:5: run.plan.solver: unknown 'cpstat' (did you mean 'cpsat'?) (known: cpsat, dfs)"),
    ("robtest: 1\nscenes: [cells/*.yaml]\nrun:\n  plan:\n    targets: [rapid, kuka]\n",
     "nightly.yaml:5: run.plan.targets[1]: unknown 'kuka' (known: abb_mpe, fanuc, krl, rapid, urscript)"),
    ("robtest: 1\nscenes: [cells/*.yaml]\nrun:\n  plan:\n    deterministic: yes please\n",
     "nightly.yaml:5: run.plan.deterministic: must be true or false, got 'yes please'"),
    ("robtest: 1\nscenes: [cells/*.yaml]\nrun:\n  plan:\n    time_limt: 3\n",
     "nightly.yaml:5: run.plan.time_limt: unknown key 'time_limt' (did you mean 'time_limit'?)"),
    ("robtest: 1\nscenes: [cells/*.yaml]\nrun: {graph: {json: 1}}\n",
     "nightly.yaml:3: run.graph.json: must be true or false, got 1"),
    ("robtest: 1\nscenes: [cells/*.yaml]\nrun: {plan: {}}\nretries: -1\n",
     "nightly.yaml:4: retries: must be an integer >= 0, got -1"),
    ("robtest: 1\nscenes: [cells/*.yaml]\nrun: {plan: {}}\nresult: out/\n",
     "nightly.yaml:4: result: unknown key 'result' (did you mean 'results'?)"),
    ("robtest: 1\nrun: {plan: {}}\n", "nightly.yaml:1: scenes: required, missing"),
])
def test_a_problem_is_located(tmp_path, text, expected):
    found = problems(campaign_file(tmp_path, text))
    assert any(p.startswith(str(tmp_path / expected)) for p in found), found


def test_every_problem_is_reported_at_once(tmp_path):
    path = campaign_file(tmp_path, """robtest: 1
scenes: [cells/*.yml, {random: {points: -1}}]
run:
  plan: {time_limit: 0}
  graf: {}
retries: x
""")
    found = problems(path)
    assert len(found) == 5
    assert [p.split(":")[1] for p in found] == ["2", "2", "4", "5", "6"]


def test_arms_are_refused_while_this_robtest_cannot_plan_with_one(tmp_path, monkeypatch):
    monkeypatch.setattr(arms, "ARM_APPLY", "robtest.arm.no_such_module:apply")
    path = campaign_file(tmp_path, "robtest: 1\nscenes: [cells/*.yaml]\narms: [abb_irb2400]\nrun: {plan: {}}\n")
    assert problems(path) == [
        f"{path}:3: arms: planning with an arm is not available in this version of robtest; remove 'arms'"]


def test_arm_names_are_checked_against_the_catalog(tmp_path, monkeypatch):
    monkeypatch.setattr(arms, "arm_names", lambda: ("abb_irb2400", "ur5e"))
    path = campaign_file(tmp_path, "robtest: 1\nscenes: [cells/*.yaml]\narms: [ur5e, ur5, ur5e]\nrun: {plan: {}}\n")
    found = problems(path)
    assert found == [f"{path}:3: arms[1]: unknown arm 'ur5' (did you mean 'ur5e'?)",
                     f"{path}:3: arms[2]: arm 'ur5e' is named twice"]
    path.write_text("robtest: 1\nscenes: [cells/*.yaml]\narms: [ur5e, abb_irb2400]\nrun: {plan: {}}\n")
    assert load_campaign(path).arms == ("ur5e", "abb_irb2400")


def test_a_file_that_cannot_be_read(tmp_path):
    with pytest.raises(SceneError, match="no such file"):
        load_campaign(tmp_path / "none.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("robtest: 1\nscenes: [a\n")
    with pytest.raises(SceneError, match=r"bad.yaml:\d+: invalid YAML"):
        load_campaign(bad)
    empty = tmp_path / "empty.yaml"
    empty.write_text("")
    with pytest.raises(SceneError, match="a campaign must be a mapping"):
        load_campaign(empty)
