"""``robtest simulate``: the log ``check`` reads, deterministic faults, bad faults."""

import subprocess
import sys
from pathlib import Path

from arm_plans import arm_plan_file
from robtest.cli import main

DATA = Path(__file__).resolve().parents[1] / "data"
PLAN = str(DATA / "logs" / "plan-square.json")


def simulate_log(tmp_path, *faults, name="log.csv", seed=0):
    out = tmp_path / name
    args = ["simulate", PLAN, "-o", str(out), "--seed", str(seed)]
    for fault in faults:
        args += ["--fault", fault]
    assert main(args) == 0
    return out


def test_simulate_writes_the_log_check_reads_without_options(tmp_path, capsys):
    log = simulate_log(tmp_path)
    assert log.read_text().splitlines()[0] == "t,x,y,z"
    assert "391 samples over 3.900 s (faults: none; seed 0)" in capsys.readouterr().out
    assert main(["check", PLAN, str(log)]) == 0
    out = capsys.readouterr().out
    assert "PASS: all 4 moves within the thresholds" in out


def test_simulate_is_deterministic(tmp_path):
    a = simulate_log(tmp_path, "noise:0.3", "lag:0.1", name="a.csv", seed=4)
    b = simulate_log(tmp_path, "lag:0.1", "noise:0.3", name="b.csv", seed=4)
    assert a.read_bytes() == b.read_bytes()  # the order of --fault does not matter


def test_bad_fault_and_exit_status_through_the_real_command(tmp_path):
    robtest = [sys.executable, "-m", "robtest"]
    bad = subprocess.run(robtest + ["simulate", PLAN, "-o", str(tmp_path / "x.csv"),
                                    "--fault", "wobble"], capture_output=True, text=True)
    assert bad.returncode == 2
    assert "unknown kind 'wobble'" in bad.stderr and "Traceback" not in bad.stderr
    log = simulate_log(tmp_path, "slow:0.8")
    judged = subprocess.run(robtest + ["check", PLAN, str(log)], capture_output=True, text=True)
    assert judged.returncode == 1 and "late" in judged.stdout


def test_with_an_arm_the_log_has_joints_and_the_output_says_where_it_slows(tmp_path, capsys):
    import json

    plan = arm_plan_file(tmp_path, speed="v3000", acceleration=8000.0)
    log, report = tmp_path / "log.csv", tmp_path / "sim.json"
    assert main(["simulate", plan, "-o", str(log), "--json", str(report),
                 "--fault", "joint-offset:2:3"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("arm abb_irb2400: joint accelerations model: each joint reaches")
    assert "the arm limits the speed on" in out and "holds the TCP to" in out
    assert "(faults: joint-offset:2:3; seed 0)" in out and f"wrote {report}" in out
    assert log.read_text().splitlines()[0] == "t,x,y,z,qw,qx,qy,qz,j1,j2,j3,j4,j5,j6"
    data = json.loads(report.read_text())
    assert data["faults"] == ["joint-offset:2:3"] and data["arm"]["slowed_moves"]
    assert main(["check", plan, str(log)]) == 1
    assert "FAIL: 3 of 3 moves failed (joint_position 3)" in capsys.readouterr().out
