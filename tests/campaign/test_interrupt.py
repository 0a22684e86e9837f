"""Ctrl-C in the middle of a campaign leaves a consistent store, no worker behind, and resumes."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from robtest.bench.instances import random_scene, scene_yaml
from robtest.campaign import STORE_NAME, ResultStore
from robtest.cli import main

pytestmark = pytest.mark.slow

SRC = Path(__file__).resolve().parents[2] / "src"


def recorded(store_path: Path) -> dict:
    with ResultStore(store_path, read_only=True) as store:
        return store.records()


@pytest.mark.parametrize("to", ["process", "group"])
def test_ctrl_c_leaves_a_consistent_store_that_resumes(client, tmp_path, to):
    """SIGINT to the campaign's process, or to its whole group as a terminal's Ctrl-C does."""
    psutil = pytest.importorskip("psutil")
    cells = tmp_path / "cells"
    cells.mkdir()
    for k in range(10):
        (cells / f"s{k}.yaml").write_text(scene_yaml(random_scene(40, 2, seed=200 + k)))
    path = tmp_path / "campaign.yaml"
    path.write_text("""
robtest: 1
scenes: [cells/*.yaml]
run: {plan: {solver: dfs, time_limit: 2}}  # each search runs its whole time limit
results: out/
""")
    store_path = tmp_path / "out" / STORE_NAME
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    proc = subprocess.Popen([sys.executable, "-m", "robtest", "campaign", str(path), "-j", "2"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            if store_path.exists() and len(recorded(store_path)) >= 2:
                break
            time.sleep(0.1)
        assert proc.poll() is None, proc.communicate()
        workers = psutil.Process(proc.pid).children(recursive=True)
        assert workers  # the embedded cluster's processes
        if to == "group":
            os.killpg(proc.pid, signal.SIGINT)
        else:
            proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert "interrupted" in err and "resume" in err and "Traceback" not in err
    _, alive = psutil.wait_procs(workers, timeout=20)
    assert not alive, f"worker processes left behind: {alive}"

    before = recorded(store_path)
    assert 2 <= len(before) < 10
    with sqlite3.connect(store_path) as db:
        assert db.execute("PRAGMA integrity_check").fetchone() == ("ok",)
    for record in before.values():  # every row describes files that are there, whole
        for name in record.files:
            assert (tmp_path / "out" / record.folder / name).stat().st_size > 0
    from robtest.io import MANIFEST_NAME

    leftovers = [p for p in (tmp_path / "out").rglob(".*") if p.name != MANIFEST_NAME]
    assert leftovers == []  # no temporary file of a write cut short (each run folder has its manifest)

    assert main(["campaign", str(path), "--scheduler", client.scheduler.address, "-q"]) == 0
    after = recorded(store_path)
    assert len(after) == 10 and {r.status for r in after.values()} <= {"feasible", "optimal"}
    for key, record in before.items():
        assert after[key] == record  # resumed: nothing done before was done again
