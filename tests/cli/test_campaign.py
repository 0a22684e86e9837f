"""robtest campaign on the command line: exit statuses, messages, no dask where none is needed."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from robtest.bench.instances import random_scene, scene_yaml
from robtest.cli import main

SRC = Path(__file__).resolve().parents[2] / "src"
EXAMPLES = SRC / "robtest" / "examples"


def campaign(tmp_path: Path, run: str = "{plan: {time_limit: 2}}") -> Path:
    (tmp_path / "cells").mkdir(exist_ok=True)
    for k in range(2):
        (tmp_path / "cells" / f"c{k}.yaml").write_text(scene_yaml(random_scene(5, 2, seed=k)))
    path = tmp_path / "campaign.yaml"
    path.write_text(f"robtest: 1\nscenes: [cells/*.yaml]\nrun: {run}\nresults: out/\n")
    return path


def test_a_bad_campaign_file_exits_2_with_located_problems_and_runs_nothing(tmp_path, capsys):
    path = campaign(tmp_path, "{plan: {time_limit: -3}, graf: {}}")
    assert main(["campaign", str(path), "--json", str(tmp_path / "s.json")]) == 2
    err = capsys.readouterr().err
    assert f"{path}:3: run.plan.time_limit: must be > 0, got -3" in err
    assert f"{path}:3: run.graf: unknown run kind 'graf' (did you mean 'graph'?)" in err
    assert "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["campaign.yaml", "cells"]  # nothing written


def test_without_dask_it_says_how_to_install_it(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # as if not installed
    path = campaign(tmp_path)
    assert main(["campaign", str(path)]) == 2
    err = capsys.readouterr().err
    assert "needs dask.distributed" in err and "pip install 'robtest[campaign]'" in err
    # reading what is there needs no dask
    assert main(["campaign", str(path), "--summary", "--json", str(tmp_path / "s.json")]) == 0
    summary = json.loads((tmp_path / "s.json").read_text())
    assert [r["status"] for r in summary["runs"]] == ["pending", "pending"]
    assert {"scene", "status", "cost", "bound", "time_s"} <= set(summary["runs"][0])
    assert not (tmp_path / "out").exists()  # a summary writes nothing but its file


def test_other_commands_and_the_summary_never_import_dask(tmp_path):
    path = campaign(tmp_path)
    script = f"""
import sys
sys.path.insert(0, {str(SRC)!r})
from robtest.cli import main
assert main(["plan", {str(EXAMPLES / 'fig3.yaml')!r}, "-q"]) == 0
assert main(["graph", {str(EXAMPLES / 'cell.yaml')!r}, "--npz", {str(tmp_path / 'g.npz')!r}, "-q"]) == 0
assert main(["campaign", {str(path)!r}, "--summary", "-q"]) == 0
print(sorted(m for m in sys.modules if m.split(".")[0] in ("dask", "distributed")))
"""
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[]"


def test_jobs_and_scheduler_exclude_each_other(tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        main(["campaign", str(campaign(tmp_path)), "-j", "2", "--scheduler", "tcp://127.0.0.1:1"])
    assert info.value.code == 2
    assert "not allowed with argument" in capsys.readouterr().err


@pytest.mark.slow
def test_an_unreachable_scheduler_is_a_clear_error(tmp_path, capsys):
    pytest.importorskip("distributed")
    assert main(["campaign", str(campaign(tmp_path)), "--scheduler", "tcp://127.0.0.1:9", "-q"]) == 2
    err = capsys.readouterr().err
    assert "--scheduler tcp://127.0.0.1:9: cannot connect" in err and "Traceback" not in err
