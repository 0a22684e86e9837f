"""Files a command reads that are not regular files: refused at once with status 2 (issue 11:
a FIFO waited for ever, /dev/urandom and /dev/zero were read until the memory ran out)."""

from __future__ import annotations

import json
import os

import pytest

from processes import DATA, EXAMPLES, robtest

PLAN = DATA / "logs" / "plan-square.json"


@pytest.fixture(scope="module")
def fifo(tmp_path_factory):
    path = tmp_path_factory.mktemp("fifo") / "pipe"
    os.mkfifo(path)
    return path


@pytest.mark.parametrize("device", ["fifo", "/dev/urandom", "/dev/zero"])
@pytest.mark.parametrize("command", ["check plan", "check log", "simulate plan", "graph scene", "report plan"])
def test_a_pipe_or_a_device_as_input_is_refused_at_once(command, device, fifo, tmp_path):
    path = str(fifo) if device == "fifo" else device
    args = {
        "check plan": ["check", path, DATA / "logs" / "ur-rtde-record.csv"],
        "check log": ["check", PLAN, path],
        "simulate plan": ["simulate", path, "-o", tmp_path / "log.csv"],
        "graph scene": ["graph", path],
        "report plan": ["report", path, "-o", tmp_path / "r.html"],
    }[command]
    done = robtest(*args, timeout=60)
    assert done.returncode == 2, done.stderr
    assert "not a regular file" in done.stderr and "Traceback" not in done.stderr
    assert list(tmp_path.iterdir()) == []


def test_a_folder_as_a_result_file(tmp_path):
    done = robtest("simulate", tmp_path, "-o", tmp_path / "log.csv")
    assert done.returncode == 2 and f"{tmp_path}: is a folder, not a result file" in done.stderr


def test_the_examples_still_read(tmp_path):
    assert robtest("graph", EXAMPLES / "fig3.yaml", "-q").returncode == 0


@pytest.mark.parametrize("command", [["random", "-o", "{o}/s.yaml"],
                                     ["simulate", str(DATA / "logs" / "plan-square.json"), "-o", "{o}/log.csv",
                                      "--fault", "noise"],
                                     ["bench", "check", "--json", "{o}/b.json"]])
def test_a_negative_seed_is_an_argument_error(command, tmp_path):
    """Found by the fuzzer: numpy refuses a negative seed deep inside, an internal error (status 3)."""
    done = robtest(*[a.format(o=tmp_path) for a in command], "--seed", "-1")
    assert done.returncode == 2 and "argument --seed: must be >= 0, got -1" in done.stderr, done.stderr
    assert list(tmp_path.iterdir()) == []


def test_a_result_file_with_a_coordinate_beyond_any_cell_is_refused_at_it(tmp_path):
    """Found by the fuzzer: 1.2e21 mm reached the timing (ruckig's error, status 3)."""
    data = json.loads((DATA / "logs" / "plan-square.json").read_text())
    data["waypoints"][2]["at"][0] = 1180591620717411303424
    plan = tmp_path / "plan.json"
    plan.write_text(json.dumps(data, indent=2))
    done = robtest("simulate", plan, "-o", tmp_path / "log.csv")
    lines = plan.read_text().splitlines()
    line = lines.index('        1180591620717411303424,')  # 1-based: the line before it, its "at": [
    assert done.returncode == 2, done.stderr
    assert f"{plan}:{line}: waypoints[2].at: coordinates must be within ±1e+06 mm" in done.stderr, done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.json"]


def test_a_log_whose_first_time_is_far_away_is_refused_at_the_line_it_loses(tmp_path):
    """Found by the fuzzer: a first time of -1e308 made every later time the same (status 3 in the
    joint verdicts, a division by a zero period)."""
    log = tmp_path / "log.csv"
    rows = ["t,x,y,z", "-1e308,0,0,300"] + [f"{0.01 * k:.2f},0,0,300" for k in range(1, 5)]
    log.write_text("\n".join(rows) + "\n")
    done = robtest("check", PLAN, log)
    assert done.returncode == 2, done.stderr
    assert f"{log}:4: time 0.02 cannot be told from the time 0.01 on line 3" in done.stderr, done.stderr


def test_a_log_position_beyond_any_cell_is_refused_at_its_line(tmp_path):
    """Found by the fuzzer: a position of -1e308 mm gave NaN distances, and NaN no JSON report holds."""
    log = tmp_path / "log.csv"
    rows = ["t,x,y,z"] + [f"{0.01 * k:.2f},0,0,300" for k in range(5)]
    rows[3] = "0.02,-1e308,0,300"
    log.write_text("\n".join(rows) + "\n")
    done = robtest("check", PLAN, log, "--json", tmp_path / "r.json")
    assert done.returncode == 2, done.stderr
    assert f"{log}:4: position [-1e+308, 0.0, 300.0] mm is beyond ±1e+06 mm" in done.stderr, done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["log.csv"]
