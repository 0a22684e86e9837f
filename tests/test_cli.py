"""The command line as a whole: help, version, exit statuses, closed pipes."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from robtest import __version__
from robtest.cli import COMMANDS, main

EXAMPLES = Path(__file__).resolve().parents[1] / "src" / "robtest" / "examples"


def test_help_lists_every_command(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--help"])
    assert exit_info.value.code == 0
    out = capsys.readouterr().out
    for name in COMMANDS:
        assert name in out


def test_version(capsys):
    with pytest.raises(SystemExit):
        main(["--version"])
    assert __version__ in capsys.readouterr().out


def test_no_command_prints_help_and_exits_2(capsys):
    assert main([]) == 2
    assert "COMMAND" in capsys.readouterr().out


def test_bad_option_value_exits_2_without_traceback(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["plan", str(EXAMPLES / "fig3.yaml"), "--time-limit", "-1"])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert "--time-limit: must be > 0, got -1" in err and "Traceback" not in err


def test_a_reader_that_leaves_early_gets_no_traceback():
    proc = subprocess.Popen(
        [sys.executable, "-m", "robtest", "graph", str(EXAMPLES / "cell.yaml")],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    proc.stdout.readline()
    proc.stdout.close()  # like `| head -1`
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == 0
    assert "Traceback" not in err


def test_plan_summary_shortens_a_long_path_but_counts_every_move(capsys, tmp_path):
    from robtest.bench.instances import random_scene, scene_yaml

    scene = tmp_path / "cell.yaml"
    scene.write_text(scene_yaml(random_scene(40, 2, seed=1)))
    assert main(["plan", str(scene), "--time-limit", "2", "--json", str(tmp_path / "p.json")]) == 0
    line = next(l for l in capsys.readouterr().out.splitlines() if l.startswith("  path"))
    import json

    path = json.loads((tmp_path / "p.json").read_text())["path"]
    assert len(path) > 16
    assert f"... {len(path) - 16} more ..." in line and line.endswith(f"({len(path) - 1} moves)")
    assert line.split()[1] == path[0] and path[-1] in line
