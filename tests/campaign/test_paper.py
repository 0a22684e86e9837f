"""``bench paper`` on the campaign engine: the same runs as the serial loop, resumed, retried, recorded.

The independent check is the serial loop itself (:func:`run_paper` without a
cluster) on the same configuration: every run's non-timing figures (status,
cost, bound, the graph's density, points and arcs) and the tables' non-timing
columns must match.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

import paper_faults
from robtest.bench import paper
from robtest.campaign import paper as paper_tasks_module
from robtest.campaign.paper import PaperRunSettings, paper_tasks, run_of
from robtest.campaign import STORE_NAME, ResultStore

pytestmark = pytest.mark.slow

SRC = Path(__file__).resolve().parents[2] / "src"

#: Small enough that every search proves its optimum well within its time limit.
CONFIG = paper.PaperConfig(sizes=(10, 11), runs=2, timeout_s=2.0, cutoffs_s=(0.5, 2.0))
RUNS = len(CONFIG.sizes) * CONFIG.runs * (1 + len(CONFIG.methods))


@pytest.fixture(scope="module")
def faults(tmp_path_factory):
    return tmp_path_factory.mktemp("faults")


@pytest.fixture(scope="module")
def client(faults):
    """A LocalCluster of 2 processes whose workers know where the test's faults are written."""
    distributed = pytest.importorskip("distributed")
    from robtest.campaign.engine import local_cluster

    previous = os.environ.get(paper_faults.FOLDER_VARIABLE)
    os.environ[paper_faults.FOLDER_VARIABLE] = str(faults)  # before the workers start: they inherit it
    paper_faults.set_faults(faults, "none", {})
    try:
        with local_cluster(2) as cluster:
            with distributed.Client(cluster) as c:
                yield c
    finally:
        if previous is None:
            os.environ.pop(paper_faults.FOLDER_VARIABLE, None)
        else:
            os.environ[paper_faults.FOLDER_VARIABLE] = previous


@pytest.fixture
def ready(client):
    client.wait_for_workers(2, timeout=60)
    return client


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    return out, paper.run_paper(CONFIG, out)


def non_timing(runs) -> dict:
    """Each run's figures that do not depend on the clock, by key."""
    return {r.key(): {k: v for k, v in dataclasses.asdict(r).items() if k not in ("time_s", "trace", "stats")}
            for r in runs}


def read_csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


#: Columns of table1.csv that are not times (or ratios of times).
TABLE1_FIXED = ("size", "runs", "rho_mean", "rho_std", "dfs_timeouts", "tco_timeouts",
                "paper_ccbg_s", "paper_dfs_s", "paper_tco_s", "paper_rho")


def store_rows(folder):
    with ResultStore(folder / STORE_NAME, read_only=True) as store:
        return store.records()


def test_on_two_workers_the_runs_and_tables_are_the_serial_ones(ready, serial, tmp_path):
    serial_out, expected = serial
    result = paper.run_paper(CONFIG, tmp_path, client=ready)
    assert result.new_runs == RUNS == expected.new_runs and result.failures == ()
    assert non_timing(result.runs) == non_timing(expected.runs)
    assert [r.key() for r in result.runs] == [r.key() for r in expected.runs]  # the serial order too
    assert {r.status for r in result.runs if isinstance(r, paper.SearchRun)} == {"optimal"}
    # runs.json holds the same runs, each with its record of improvements
    saved = paper.load_runs(tmp_path / "runs.json")
    assert non_timing(saved) == non_timing(expected.runs)
    for run in saved:
        if isinstance(run, paper.SearchRun):
            assert run.trace and run.trace[-1][1] == pytest.approx(run.cost) and run.time_s > 0
    # the tables: the same rows and columns, the same figures where they are not times
    for name in ("table1.csv", "fig7.csv"):
        mine, theirs = read_csv(tmp_path / name), read_csv(serial_out / name)
        assert [list(r) for r in mine] == [list(r) for r in theirs]
        for a, b in zip(mine, theirs):
            fixed = TABLE1_FIXED if name == "table1.csv" else ("size", "method", "reference", "ratio_2s",
                                                              "best_over_bound")
            assert {k: a[k] for k in fixed} == {k: b[k] for k in fixed}
            assert {k for k in a if a[k] == ""} == {k for k in b if b[k] == ""}
    for name in ("table1.md", "fig7.md", "paper.md"):
        mine, theirs = (tmp_path / name).read_text(), (serial_out / name).read_text()
        assert [line.split("|")[:2] for line in mine.splitlines()] == \
            [line.split("|")[:2] for line in theirs.splitlines()], name
    assert (tmp_path / "fig7.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # every run is a row of the store, as a campaign's runs are
    rows = store_rows(tmp_path)
    assert len(rows) == RUNS
    assert {r.campaign for r in rows.values()} == {"bench paper"}
    assert {r.kind for r in rows.values()} == {"paper-ccbg", "paper-dfs", "paper-tco"}
    assert non_timing(run_of(r) for r in rows.values()) == non_timing(expected.runs)


def test_a_rerun_does_no_new_work_even_without_runs_json(ready, tmp_path):
    first = paper.run_paper(CONFIG, tmp_path, client=ready)
    before = store_rows(tmp_path)
    again = paper.run_paper(CONFIG, tmp_path, client=ready)
    assert again.new_runs == 0 and non_timing(again.runs) == non_timing(first.runs)
    # runs.json lost: the store still has every run, and gives them back as they were measured
    runs_json = json.loads((tmp_path / "runs.json").read_text())["runs"]
    (tmp_path / "runs.json").unlink()
    resumed = paper.run_paper(CONFIG, tmp_path, client=ready)
    assert resumed.new_runs == 0
    assert store_rows(tmp_path) == before  # not a row written again
    assert json.loads((tmp_path / "runs.json").read_text())["runs"] == runs_json


def test_runs_in_runs_json_are_not_tasks(tmp_path, serial):
    serial_out, expected = serial
    assert paper_tasks(CONFIG, skip={r.key() for r in expected.runs}) == []
    one_more = dataclasses.replace(CONFIG, runs=3)
    left = paper_tasks(one_more, skip={r.key() for r in expected.runs})
    assert [t.settings for t in left] == [
        PaperRunSettings(size, 2, paper.instance_seed(size, 2), method,
                         paper.METHODS.get(method), None if method == "ccbg" else one_more.time_limit_s)
        for size in CONFIG.sizes for method in ("ccbg", "dfs", "tco")]
    # the key is a campaign key: the same inputs give the same key, another time limit another
    again = paper_tasks(one_more, skip={r.key() for r in expected.runs})
    assert [t.key for t in again] == [t.key for t in left]
    longer = paper_tasks(dataclasses.replace(one_more, timeout_s=3.0), skip={r.key() for r in expected.runs})
    assert [t.key for t in longer if t.kind == "paper-ccbg"] == [t.key for t in left if t.kind == "paper-ccbg"]
    assert not {t.key for t in longer if t.kind != "paper-ccbg"} & {t.key for t in left}


def test_a_crashed_or_killed_run_is_retried_and_one_that_keeps_failing_is_recorded(
        ready, tmp_path, faults, monkeypatch, serial):
    _, expected = serial
    monkeypatch.setattr(paper_tasks_module, "RUNNER", paper_faults.RUNNER)
    s10, s11 = paper.instance_seed(10, 0), paper.instance_seed(11, 1)
    paper_faults.set_faults(faults, tmp_path.name, {
        f"10-{s10}-tco": ["crash", 1],    # once: the retry completes it
        f"10-{s10}-dfs": ["die", 1],      # its worker killed once: likewise
        f"11-{s11}-dfs": ["crash", 99],   # always: failed after 1 + 2 attempts
    })
    result = paper.run_paper(CONFIG, tmp_path, client=ready)
    assert result.new_runs == RUNS - 1
    assert result.failures == ((f"paper-11-{s11} dfs", f"RuntimeError: crash of 11-{s11}-dfs (3 attempts)"),)
    lost = (11, s11, "dfs", CONFIG.time_limit_s)
    assert non_timing(result.runs) == {k: v for k, v in non_timing(expected.runs).items() if k != lost}
    rows = {(r.label, r.kind): r for r in store_rows(tmp_path).values()}
    assert rows[f"paper-10-{s10}", "paper-tco"].attempts == 2
    assert rows[f"paper-10-{s10}", "paper-dfs"].attempts == 2
    failed = rows[f"paper-11-{s11}", "paper-dfs"]
    assert (failed.status, failed.attempts) == ("failed", 3)
    with ResultStore(tmp_path / STORE_NAME, read_only=True) as store:
        assert store.attempts(rows[f"paper-10-{s10}", "paper-tco"].key)[0]["error"].startswith("RuntimeError")
        assert "worker running it died" in store.attempts(rows[f"paper-10-{s10}", "paper-dfs"].key)[0]["error"]
        assert len(store.attempts(failed.key)) == 3
    # runs.json and the tables are written from the runs that were measured
    saved = paper.load_runs(tmp_path / "runs.json")
    assert len(saved) == RUNS - 1 and lost not in {r.key() for r in saved}
    assert read_csv(tmp_path / "table1.csv")[1]["dfs_timeouts"] == "0"  # one run fewer, not a time-out
    # a rerun does no new work: the failed run stays failed, as in a campaign ...
    again = paper.run_paper(CONFIG, tmp_path, client=ready)
    assert again.new_runs == 0 and len(again.failures) == 1
    # ... unless asked, with a fresh count of attempts
    paper_faults.set_faults(faults, tmp_path.name + "-fixed", {})
    fixed = paper.run_paper(CONFIG, tmp_path, client=ready, retry_failed=True)
    assert fixed.new_runs == 1 and fixed.failures == ()
    assert non_timing(fixed.runs) == non_timing(expected.runs)
    with sqlite3.connect(tmp_path / STORE_NAME) as db:
        assert db.execute("PRAGMA integrity_check").fetchone() == ("ok",)


def test_ctrl_c_leaves_a_consistent_store_and_runs_json_and_resumes(tmp_path):
    """SIGINT to the whole process group, as a terminal's Ctrl-C does, then the same command again."""
    psutil = pytest.importorskip("psutil")
    pytest.importorskip("distributed")
    out = tmp_path / "out"
    # a depth-first search cannot finish 30 points: each runs its whole 2 s
    argv = [sys.executable, "-m", "robtest", "bench", "paper", "--sizes", "30", "--runs", "4",
            "--methods", "dfs", "--timeout", "2", "--cutoffs", "2", "-j", "2", "-o", str(out)]
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            if (out / STORE_NAME).exists() and len(store_rows(out)) >= 2:
                break
            time.sleep(0.05)
        assert proc.poll() is None, proc.communicate()
        workers = psutil.Process(proc.pid).children(recursive=True)
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert "interrupted" in err and "resume" in err and "Traceback" not in err
    _, alive = psutil.wait_procs(workers, timeout=20)
    assert not alive, f"worker processes left behind: {alive}"
    with sqlite3.connect(out / STORE_NAME) as db:
        assert db.execute("PRAGMA integrity_check").fetchone() == ("ok",)
    rows = store_rows(out)
    assert 2 <= len(rows) < 8
    # runs.json holds exactly what the store recorded, so the serial loop resumes from it as well
    saved = paper.load_runs(out / "runs.json")
    assert non_timing(saved) == non_timing(run_of(r) for r in rows.values())
    again = subprocess.run(argv, capture_output=True, text=True, env=env, timeout=180)
    assert again.returncode == 0, again.stderr
    assert f"{8 - len(rows)} new runs, {len(rows)} reused" in again.stdout
    assert len(store_rows(out)) == 8
