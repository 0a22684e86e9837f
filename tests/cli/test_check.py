"""``robtest check``: verdicts and their exit status, reports, log options, bad input."""

import json
import re
from pathlib import Path

import numpy as np
import pytest
import xmlschema
from PIL import Image

from robtest.cli import main

DATA = Path(__file__).resolve().parents[1] / "data"
PLAN = str(DATA / "logs" / "plan-square.json")
SCHEMA = xmlschema.XMLSchema(str(DATA / "junit-jenkins.xsd"))


def simulate_log(tmp_path, *faults, name="log.csv", seed=0):
    out = tmp_path / name
    args = ["simulate", PLAN, "-o", str(out), "--seed", str(seed)]
    for fault in faults:
        args += ["--fault", fault]
    assert main(args) == 0
    return out


def test_check_fails_with_exit_1_and_names_the_move(tmp_path, capsys):
    log = simulate_log(tmp_path, "miss:2")
    capsys.readouterr()
    assert main(["check", PLAN, str(log)]) == 1
    out = capsys.readouterr().out
    assert "move 2 (p20 -> p30): point p30 never reached" in out
    assert "FAIL: 2 of 4 moves failed (position 2)" in out
    # The defaults are printed: none follows another.
    assert "reach radius 10 mm, arrival margin 0.5 mm" in out
    assert "timing: each move from its own departure (--timing move)" in out


def test_the_old_behaviours_are_options(tmp_path, capsys):
    log = simulate_log(tmp_path, "lag:0.3")
    assert main(["check", PLAN, str(log)]) == 0  # a wait before the start is no delay
    assert main(["check", PLAN, str(log), "--align", "start", "--timing", "cumulative"]) == 1
    assert "FAIL: 4 of 4 moves failed (time 4)" in capsys.readouterr().out


def test_each_threshold_has_its_own_option(tmp_path, capsys):
    log = simulate_log(tmp_path, "offset:3")
    capsys.readouterr()
    assert main(["check", PLAN, str(log), "--max-deviation", "5"]) == 0
    out = capsys.readouterr().out
    assert "deviation 5 mm, delay 0.1 s, reach radius 10 mm" in out  # not 50 mm
    assert main(["check", PLAN, str(log), "--max-deviation", "5", "--reach-radius", "0.5"]) == 1
    assert "never reached" in capsys.readouterr().out


def test_thresholds_from_the_plan_and_from_the_command_line(tmp_path, capsys):
    log = simulate_log(tmp_path, "offset:3")
    loose = json.loads(Path(PLAN).read_text())
    loose["check"] = {"max_deviation": 5.0, "max_delay": 0.2}
    loose_plan = tmp_path / "loose.json"
    loose_plan.write_text(json.dumps(loose))
    assert main(["check", str(loose_plan), str(log)]) == 0
    assert main(["check", str(loose_plan), str(log), "--max-deviation", "1"]) == 1
    assert "deviation 1 mm, delay 0.2 s" in capsys.readouterr().out


def test_junit_validates_against_the_jenkins_schema(tmp_path):
    log = simulate_log(tmp_path, "overshoot:3")
    junit = tmp_path / "report.xml"
    assert main(["check", PLAN, str(log), "--junit", str(junit)]) == 1
    SCHEMA.validate(str(junit))
    first = junit.read_bytes()
    assert main(["check", PLAN, str(log), "--junit", str(junit)]) == 1
    assert junit.read_bytes() == first  # no timestamp, no host: the same bytes
    root = SCHEMA.to_dict(str(junit))
    suite = root["testsuite"][0]
    assert suite["@tests"] == "4" and suite["@failures"] == "3"
    cases = suite["testcase"]
    assert [c["@name"] for c in cases] == [
        "move 1: p10 -> p20", "move 2: p20 -> p30", "move 3: p30 -> p40", "move 4: p40 -> p50"]
    assert "failure" not in cases[0]
    assert cases[1]["failure"][0]["@message"].startswith("deviation 3.000 mm")
    assert cases[1]["failure"][0]["@type"] == "deviation"
    assert cases[1]["failure"][0]["$"].endswith("failed verdicts: position")


def test_junit_of_a_passing_run_is_valid_and_has_no_failure(tmp_path):
    junit = tmp_path / "ok.xml"
    assert main(["check", PLAN, str(simulate_log(tmp_path)), "--junit", str(junit)]) == 0
    SCHEMA.validate(str(junit))
    assert "<failure" not in junit.read_text()


def test_the_schema_rejects_what_jenkins_would():
    assert not SCHEMA.is_valid('<testsuites><testsuite name="s" tests="1"/></testsuites>')
    assert not SCHEMA.is_valid('<testsuites><testsuite name="s" tests="1" failures="0" '
                               'errors="0"><testcase classname="c"/></testsuite></testsuites>')


def test_plot_is_deterministic_and_shows_both_paths(tmp_path):
    log = simulate_log(tmp_path, "miss:2")
    first, second = tmp_path / "a.png", tmp_path / "b.png"
    assert main(["check", PLAN, str(log), "--plot", str(first)]) == 1
    assert main(["check", PLAN, str(log), "--plot", str(second)]) == 1
    assert first.read_bytes() == second.read_bytes()
    image = np.asarray(Image.open(first).convert("RGB")).reshape(-1, 3).astype(int)
    assert Image.open(first).size == (1200, 950)

    def share(rgb):
        return np.mean(np.abs(image - rgb).sum(axis=1) < 40)

    assert share((31, 119, 180)) > 0.0005  # tab:blue, the ideal path (failed moves are drawn red over it)
    assert share((255, 127, 14)) > 0.001   # tab:orange, the observed path and deviation


def test_json_report(tmp_path):
    out, again = tmp_path / "report.json", tmp_path / "again.json"
    log = str(simulate_log(tmp_path, "stop:0.3"))
    assert main(["check", PLAN, log, "--json", str(out)]) == 1
    assert main(["check", PLAN, log, "--json", str(again)]) == 1
    assert out.read_bytes() == again.read_bytes()
    data = json.loads(out.read_text())
    assert data["passed"] is False
    # The cumulative delay of each point, as always, and each move's own.
    assert [p["delay_s"] > 0.25 for p in data["points"]] == [False, False, True, True, True]
    assert [m["duration_delay_s"] > 0.25 for m in data["moves"]] == [False, True, False, False]
    assert data["log_units"]["how"] == ["times in s: robtest's own log",
                                        "lengths in mm: robtest's own log"]


def test_generic_csv_options_read_what_rtde_reads(tmp_path):
    generic, rtde = tmp_path / "generic.json", tmp_path / "rtde.json"
    args = ["check", PLAN, str(DATA / "logs" / "generic-semicolon-m-ms.csv"),
            "--time-column", "time_ms", "--columns", "X_m,Y_m,Z_m", "--length-unit", "m",
            "--time-unit", "ms", "--delimiter", ";", "--json", str(generic)]
    # Both files hold the same excerpt of the first move: later points are never reached.
    assert main(args) == 1
    assert main(["check", PLAN, str(DATA / "logs" / "ur-rtde-record.csv"),
                 "--json", str(rtde)]) == 1
    a, b = json.loads(generic.read_text()), json.loads(rtde.read_text())
    assert a.pop("log").endswith("generic-semicolon-m-ms.csv")
    assert b.pop("log").endswith("ur-rtde-record.csv")
    # The same samples; the RTDE file also has joints, and says how its units were known.
    assert a.pop("log_units")["how"][1] == "lengths in m: declared"
    assert "SI" in b.pop("log_units")["how"][1]
    assert a.pop("not_judged") != b.pop("not_judged")
    assert a == b
    assert [p["reached"] for p in a["points"]] == [True, False, False, False, False]


@pytest.mark.parametrize("log_text, message", [
    ("t,x,y\n0,0,0\n", r"log.csv:1: missing column\(s\) z"),
    ("t,x,y,z\n0,0,0,0\n0.01,zz,0,0\n", "log.csv:3: column x: not a number: 'zz'"),
    ("t,x,y,z\n0.02,0,0,0\n0.01,0,0,0\n", "log.csv:3: time 0.01 is not after 0.02"),
])
def test_bad_log_exits_2_with_the_line_and_writes_nothing(tmp_path, capsys, log_text, message):
    log = tmp_path / "log.csv"
    log.write_text(log_text)
    junit, report = tmp_path / "j.xml", tmp_path / "r.json"
    code = main(["check", PLAN, str(log), "--junit", str(junit), "--json", str(report)])
    err = capsys.readouterr().err
    assert code == 2
    assert re.search(message, err)
    assert "Traceback" not in err
    assert not junit.exists() and not report.exists()


def test_bad_plan_file_exits_2(tmp_path, capsys):
    bad = tmp_path / "plan.json"
    bad.write_text('{"robtest": 1, "status": "optimal", "waypoints": [{"name": "a"}]}')
    log = simulate_log(tmp_path)
    assert main(["check", str(bad), str(log)]) == 2
    assert "plan.json:1: waypoints[0].at: required, missing" in capsys.readouterr().err
    assert main(["simulate", str(tmp_path / "none.json"), "-o", str(tmp_path / "x.csv")]) == 2
    assert "none.json: no such file" in capsys.readouterr().err
    assert not (tmp_path / "x.csv").exists()


def test_bad_plot_type_exits_2_before_reading(tmp_path, capsys):
    assert main(["check", PLAN, str(simulate_log(tmp_path)), "--plot",
                 str(tmp_path / "p.gif")]) == 2
    assert "unknown picture type 'gif'" in capsys.readouterr().err


def test_a_gap_is_a_warning_not_an_error(tmp_path, capsys):
    lines = simulate_log(tmp_path).read_text().splitlines()
    gapped = tmp_path / "gapped.csv"
    gapped.write_text("\n".join(lines[:51] + lines[71:]) + "\n")  # 0.2 s lost after t = 0.49 s
    capsys.readouterr()
    assert main(["check", PLAN, str(gapped)]) == 0
    captured = capsys.readouterr()
    assert f"warning: {gapped}:52: gap of 0.210 s after t = 0.490 s" in captured.err
    assert "PASS" in captured.out


def test_units_option_and_a_refusal_that_asks_for_it(tmp_path, capsys):
    log = tmp_path / "m.csv"
    rows = ["0,0,0,0.3", "0.128,0.016384,0,0.3", "0.256,0.0655,0,0.3"]
    log.write_text("time,X,Y,Z\n" + "\n".join(rows) + "\n")
    capsys.readouterr()
    assert main(["check", PLAN, str(log)]) == 1  # metres, detected: a part of move 1
    assert "units: times in s: detected" in capsys.readouterr().out
    ambiguous = tmp_path / "a.csv"
    ambiguous.write_text("time,X,Y,Z\n0,10,0,30\n0.01,11,0,30\n")
    assert main(["check", PLAN, str(ambiguous)]) == 2
    assert "--units mm or --units m" in capsys.readouterr().err
    with pytest.raises(SystemExit) as usage:  # argparse's own usage error
        main(["check", PLAN, str(ambiguous), "--units", "cm"])
    assert usage.value.code == 2 and "unknown unit 'cm'" in capsys.readouterr().err


def test_a_joint_log_without_an_arm_exits_2(tmp_path, capsys):
    assert main(["check", PLAN, str(DATA / "logs" / "abb-joints-only.txt")]) == 2
    assert "forward kinematics" in capsys.readouterr().err


def test_a_joint_log_goes_through_the_forward_kinematics_of_the_plans_arm(tmp_path, capsys):
    import numpy as np

    from robtest.check.readers import read_log

    from arm_plans import arm_plan_file

    plan = arm_plan_file(tmp_path)
    full = tmp_path / "full.csv"
    assert main(["simulate", plan, "-o", str(full)]) == 0
    trace = read_log(full)
    joints = tmp_path / "joints.csv"  # a generic log of time and joints, in radians
    rows = [",".join(f"{v:.9f}" for v in [t, *np.radians(q)])
            for t, q in zip(trace.times_s, trace.joints_deg)]
    joints.write_text("time,J1,J2,J3,J4,J5,J6\n" + "\n".join(rows) + "\n")
    capsys.readouterr()
    assert main(["check", plan, str(joints), "--joint-columns", "J1,J2,J3,J4,J5,J6",
                 "--units", "rad"]) == 0
    out = capsys.readouterr().out
    assert "PASS: all 3 moves within the thresholds" in out
    assert "ideal motion: abb_irb2400's, at the programmed pace everywhere" in out
