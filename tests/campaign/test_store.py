"""The results store: one transaction per result, readable while written, refusing what is not its own."""

from __future__ import annotations

import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

from robtest.bench.instances import random_scene, scene_yaml
from robtest.campaign import ResultStore, campaign_from_dict, campaign_tasks
from robtest.campaign.kinds import Outcome
from robtest.errors import CampaignError

SRC = Path(__file__).resolve().parents[2] / "src"


@pytest.fixture
def task(tmp_path):
    (tmp_path / "a.yaml").write_text(scene_yaml(random_scene(5, 2, seed=1)))
    campaign = campaign_from_dict({"robtest": 1, "scenes": ["a.yaml"], "run": {"plan": {}}}, tmp_path)
    return campaign_tasks(campaign)[0]


def test_a_result_reads_back_as_recorded(tmp_path, task):
    outcome = Outcome(status="optimal", cost=10.5, bound=10.5, gap=0.0, time_s=0.25,
                      times={"solve_s": 0.2}, figures={"trace": [[0.1, 10.5]]}, worker="h:1",
                      started=100.0, finished=100.25)
    with ResultStore(tmp_path / "s.sqlite") as store:
        store.record(task, outcome, attempts=2, files=["plan.json"], campaign="c")
        store.record_attempt(task.key, 1, "RuntimeError: boom", "Traceback ...")
    with ResultStore(tmp_path / "s.sqlite", read_only=True) as store:
        record = store.records()[task.key]
        assert store.attempts(task.key)[0]["error"] == "RuntimeError: boom"
        assert store.attempt_count(task.key) == 1
    assert (record.status, record.cost, record.attempts, record.files) == ("optimal", 10.5, 2, ["plan.json"])
    assert record.figures == {"trace": [[0.1, 10.5]]} and record.folder == task.folder
    assert record.scene_hash == task.scene_hash and record.robtest == task.version
    with sqlite3.connect(tmp_path / "s.sqlite") as db:
        assert db.execute("PRAGMA journal_mode").fetchone() == ("wal",)


def test_a_read_only_store_that_does_not_exist_is_empty_and_is_not_created(tmp_path):
    with ResultStore(tmp_path / "none" / "s.sqlite", read_only=True) as store:
        assert store.records() == {} and store.attempts("k") == []
        with pytest.raises(CampaignError, match="read-only"):
            store.record_attempt("k", 1, "x")
    assert not (tmp_path / "none").exists()


def test_a_file_that_is_not_a_store_is_refused(tmp_path):
    text = tmp_path / "text.sqlite"
    text.write_text("not a database, just some text that is long enough to be read" * 10)
    with pytest.raises(CampaignError, match="not a robtest results store"):
        ResultStore(text)
    other = tmp_path / "other.sqlite"
    with sqlite3.connect(other) as db:
        db.execute("CREATE TABLE mine (x)")
    with pytest.raises(CampaignError, match="not a robtest results store"):
        ResultStore(other)
    with sqlite3.connect(other) as db:  # the user's tables are left as they were
        assert [r[0] for r in db.execute("SELECT name FROM sqlite_master")] == ["mine"]


def test_a_store_of_a_newer_robtest_is_refused(tmp_path):
    with ResultStore(tmp_path / "s.sqlite"):
        pass
    with sqlite3.connect(tmp_path / "s.sqlite") as db:
        db.execute("UPDATE meta SET value = '99' WHERE key = 'schema'")
    with pytest.raises(CampaignError, match="newer robtest"):
        ResultStore(tmp_path / "s.sqlite")


def test_a_process_killed_inside_a_transaction_leaves_nothing_of_it(tmp_path, task):
    path = tmp_path / "s.sqlite"
    with ResultStore(path) as store:
        store.record(task, Outcome(status="optimal", cost=1.0), 1, [])
    # a writer killed between its row and its commit, by the hardest signal there is
    script = f"""
import os, signal, sys
sys.path.insert(0, {str(SRC)!r})
from robtest.campaign.store import ResultStore
store = ResultStore({str(path)!r})
store._db.execute("BEGIN IMMEDIATE")
store._db.execute("UPDATE runs SET status = 'half-written', cost = 2")
os.kill(os.getpid(), signal.SIGKILL)
"""
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True)
    assert proc.returncode == -9
    with ResultStore(path, read_only=True) as store:
        record = store.records()[task.key]
    assert (record.status, record.cost) == ("optimal", 1.0)
