"""Campaigns on a LocalCluster of 2 processes: same results as robtest plan, resume, retries, lost workers."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
from pathlib import Path

import pytest

from robtest.bench.instances import random_scene, scene_yaml
from robtest.campaign import STORE_NAME, ResultStore, campaign_summary, campaign_tasks, load_campaign, run_campaign
from robtest.campaign import kinds
from robtest.cli import main

import campaign_helpers

pytestmark = pytest.mark.slow


def write_scenes(folder: Path, sizes, zones: int = 3) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for k, n in enumerate(sizes):
        path = folder / f"s{k:02d}.yaml"
        path.write_text(scene_yaml(random_scene(n, zones, seed=100 + k)))
        paths.append(path)
    return paths


def write_campaign(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "campaign.yaml"
    path.write_text(text)
    return path


def rows(results: Path) -> dict:
    with ResultStore(results / STORE_NAME, read_only=True) as store:
        return store.records()


def test_twenty_scenes_give_what_robtest_plan_gives_each(ready, tmp_path, capsys):
    scenes = write_scenes(tmp_path / "cells", [6 + k % 7 for k in range(20)])
    path = write_campaign(tmp_path, """
robtest: 1
scenes: [cells/*.yaml]
run: {plan: {time_limit: 5, deterministic: true}}
results: out/
""")
    campaign = load_campaign(path)
    report = run_campaign(campaign, client=ready)
    assert (report.done, report.failed, report.skipped) == (20, 0, 0)
    tasks = campaign_tasks(campaign)
    with ResultStore(tmp_path / "out" / STORE_NAME, read_only=True) as store:
        summary = campaign_summary(campaign, tasks, store)
    by_source = {r["source"]: r for r in summary["runs"]}
    for scene in scenes:
        alone = tmp_path / f"{scene.stem}.json"
        assert main(["plan", str(scene), "--deterministic", "--time-limit", "5", "--json", str(alone), "-q"]) == 0
        expected = json.loads(alone.read_text())
        run = by_source[f"cells/{scene.name}"]
        assert (run["status"], run["cost"], run["bound"]) == (expected["status"], expected["cost"], expected["bound"])
        # the run's own result file is the very file robtest plan writes
        assert (tmp_path / "out" / run["folder"] / "plan.json").read_bytes() == alone.read_bytes()

    # running again does no new work, and needs no cluster at all
    before = rows(tmp_path / "out")
    again = run_campaign(load_campaign(path), client=object())
    assert (again.done, again.failed, again.skipped) == (0, 0, 20)
    assert rows(tmp_path / "out") == before


def test_a_failing_scene_is_recorded_with_its_error_and_the_rest_complete(ready, tmp_path, monkeypatch):
    for name, entry in campaign_helpers.KINDS.items():
        monkeypatch.setitem(kinds.RUN_KINDS, name, entry)
    write_scenes(tmp_path / "cells", [6, 7, 8])
    bad = random_scene(5, 2, seed=1)
    bad["zones"][1]["sphere"]["radius"] = -5
    (tmp_path / "cells" / "bad.yaml").write_text(scene_yaml(bad))
    path = write_campaign(tmp_path, f"""
robtest: 1
scenes: [cells/*.yaml]
run:
  plan: {{time_limit: 5}}
  crash: {{times: 99, folder: {tmp_path / 'markers'}}}
results: out/
retries: 1
""")
    status = main(["campaign", str(path), "--scheduler", ready.scheduler.address,
                   "--json", str(tmp_path / "summary.json"), "-q"])
    assert status == 1  # some runs failed
    summary = json.loads((tmp_path / "summary.json").read_text())
    runs = {(r["source"], r["kind"]): r for r in summary["runs"]}
    assert len(runs) == 8
    for name in ("s00", "s01", "s02"):
        assert runs[(f"cells/{name}.yaml", "plan")]["status"] == "optimal"
        crashed = runs[(f"cells/{name}.yaml", "crash")]
        assert crashed["status"] == "failed" and crashed["attempts"] == 2
        assert "RuntimeError: crash of" in crashed["error"]
    for kind in ("plan", "crash"):
        failed = runs[("cells/bad.yaml", kind)]
        assert failed["status"] == "failed" and failed["attempts"] == 1  # a bad input is not retried
        assert "bad.yaml:" in failed["error"] and "radius: must be > 0, got -5" in failed["error"]
    with ResultStore(tmp_path / "out" / STORE_NAME, read_only=True) as store:
        history = store.attempts(runs[("cells/s00.yaml", "crash")]["key"])
    assert [a["attempt"] for a in history] == [1, 2]
    assert "Traceback" in history[0]["detail"] and "crash of" in history[0]["detail"]
    # a rerun does no new work: failed runs stay failed unless asked
    assert main(["campaign", str(path), "--scheduler", ready.scheduler.address, "-q"]) == 1
    assert len(list((tmp_path / "markers").iterdir())) == 3 * 2  # 3 scenes, 2 attempts each


def test_a_run_that_crashes_or_kills_its_worker_once_completes_by_retry(ready, tmp_path, monkeypatch):
    for name, entry in campaign_helpers.KINDS.items():
        monkeypatch.setitem(kinds.RUN_KINDS, name, entry)
    write_scenes(tmp_path / "cells", [5, 6, 7, 8])
    path = write_campaign(tmp_path, f"""
robtest: 1
scenes: [cells/*.yaml]
run:
  crash: {{times: 1, folder: {tmp_path / 'crash'}}}
  die: {{times: 1, folder: {tmp_path / 'die'}}}
results: out/
retries: 1
""")
    report = run_campaign(load_campaign(path), client=ready)
    assert (report.done, report.failed, report.retried) == (8, 0, 8)
    records = rows(tmp_path / "out")
    assert {r.status for r in records.values()} == {"built"}
    assert all(r.attempts == 2 for r in records.values())
    with ResultStore(tmp_path / "out" / STORE_NAME, read_only=True) as store:
        errors = {r.kind: store.attempts(r.key)[0]["error"] for r in records.values()}
    assert errors["crash"].startswith("RuntimeError: crash of")
    assert "worker running it died" in errors["die"]
    for r in records.values():
        assert (tmp_path / "out" / r.folder / "done.txt").read_text() == f"{r.scene}\n"


def test_a_worker_killed_mid_campaign_loses_no_finished_result(ready, tmp_path):
    # searches that run their whole time limit (a depth-first search cannot finish 40 points)
    write_scenes(tmp_path / "cells", [40] * 12, zones=2)
    path = write_campaign(tmp_path, """
robtest: 1
scenes: [cells/*.yaml]
run: {plan: {solver: dfs, time_limit: 1.5}}
results: out/
""")
    campaign = load_campaign(path)
    pids = ready.run(os.getpid)
    seen = {}

    most = []

    def on_progress(p):
        most.append(max(len(keys) for keys in ready.processing().values()))
        if p.done >= 2 and not seen:
            seen.update(rows(tmp_path / "out"))
            busy = [w for w, keys in ready.processing().items() if keys]
            os.kill(pids[busy[0]], signal.SIGKILL)

    report = run_campaign(campaign, client=ready, on_progress=on_progress)
    assert seen, "the campaign ended before a worker could be killed"
    # tasks wait on the scheduler: a worker never holds more than the one it runs
    assert max(most) == 1
    assert (report.done, report.failed) == (12, 0) and report.retried >= 1
    after = rows(tmp_path / "out")
    assert len(after) == 12 and {r.status for r in after.values()} <= {"feasible", "optimal"}
    for key, record in seen.items():
        assert after[key] == record  # recorded before the kill, untouched since
    retried = [r for r in after.values() if r.attempts > 1]
    assert retried and all(r.key not in seen for r in retried)
    with ResultStore(tmp_path / "out" / STORE_NAME, read_only=True) as store:
        assert "worker running it died" in store.attempts(retried[0].key)[0]["error"]
    # the run done again is whole: its result file says what the store says
    result = json.loads((tmp_path / "out" / retried[0].folder / "plan.json").read_text())
    assert (result["status"], result["cost"]) == (retried[0].status, round(retried[0].cost, 6))
    with sqlite3.connect(tmp_path / "out" / STORE_NAME) as db:
        assert db.execute("PRAGMA integrity_check").fetchone() == ("ok",)
