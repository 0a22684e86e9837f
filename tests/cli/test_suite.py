"""``robtest suite`` and ``robtest check SUITE LOG...``: the output folder, the same bytes with
--deterministic, one JUnit testsuite per trajectory, and bad input (status 2, located, nothing
written)."""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import xmlschema

from processes import EXAMPLES
from robtest.cli import main
from robtest.emit.outputs import MANIFEST_NAME

FIG3 = str(EXAMPLES / "fig3.yaml")
DATA = Path(__file__).resolve().parents[1] / "data"
SCHEMA = xmlschema.XMLSchema(str(DATA / "junit-jenkins.xsd"))
MODULE = "trajectories_test"


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    out = tmp_path_factory.mktemp("suite") / "out"
    assert main(["suite", FIG3, "-k", "3", "--time-limit", "5", "-o", str(out), "--deterministic", "-q"]) == 0
    return out


def test_the_folder_holds_the_suite_and_a_program_per_trajectory(folder):
    names = {p.name for p in folder.iterdir()}
    expected = {"suite.json", "graph.json", MANIFEST_NAME, f"{MODULE}_suite.mod"}
    expected |= {f"trajectory-{k}.json" for k in (1, 2, 3)}
    expected |= {f"{MODULE}_{k}{s}" for k in (1, 2, 3) for s in (".mod", ".script")}
    assert names == expected
    data = json.loads((folder / "suite.json").read_text())
    assert len(data["trajectories"]) == 3 and data["coverage"]["moves"] <= data["coverage"]["bound"]


def test_deterministic_runs_give_the_same_bytes(folder, tmp_path):
    again = tmp_path / "again"
    assert main(["suite", FIG3, "-k", "3", "--time-limit", "5", "-o", str(again), "--deterministic", "-q"]) == 0
    assert {p.name: p.read_bytes() for p in again.iterdir()} == {p.name: p.read_bytes() for p in folder.iterdir()}
    one, two = tmp_path / "1.json", tmp_path / "2.json"
    for path in (one, two):
        assert main(["suite", FIG3, "--until-covered", "--json", str(path), "--deterministic", "-q"]) == 0
    assert one.read_bytes() == two.read_bytes()
    assert json.loads(one.read_text())["until_covered"]["reached"] is True


def test_the_summary_says_what_each_trajectory_adds(capsys, tmp_path):
    assert main(["suite", FIG3, "-k", "2", "--time-limit", "3", "--deterministic",
                 "--json", str(tmp_path / "s.json")]) == 0
    out = capsys.readouterr().out
    data = json.loads((tmp_path / "s.json").read_text())
    c = data["coverage"]
    assert f"coverage  {c['moves']} of {c['reachable']} moves" in out
    for added in data["added"]:
        assert re.search(rf"\n\s+{added['trajectory']}  cost [\d,.]+ \([\d.]+%\), adds {added['moves']} move", out)
    assert "diversity largest share" in out and f"wrote {tmp_path / 's.json'}" in out


def _simulate(folder, tmp_path, k, *faults):
    log = tmp_path / f"log-{k}.csv"
    args = ["simulate", str(folder / f"trajectory-{k}.json"), "-o", str(log)]
    for fault in faults:
        args += ["--fault", fault]
    assert main(args) == 0
    return str(log)


def test_check_of_a_suite_gives_one_junit_testsuite_per_trajectory(folder, tmp_path, capsys):
    logs = [_simulate(folder, tmp_path, k) for k in (1, 2, 3)]
    junit, report = tmp_path / "junit.xml", tmp_path / "report.json"
    capsys.readouterr()
    assert main(["check", str(folder / "suite.json"), *logs, "--junit", str(junit), "--json", str(report)]) == 0
    assert "3 trajectories: PASS" in capsys.readouterr().out
    SCHEMA.validate(str(junit))
    root = ET.parse(junit).getroot()
    suites = root.findall("testsuite")
    assert [s.get("name") for s in suites] == [f"robtest check fig3 trajectory {k}" for k in (1, 2, 3)]
    assert int(root.get("tests")) == sum(int(s.get("tests")) for s in suites) > 0
    assert root.get("failures") == "0"
    plans = json.loads((folder / "suite.json").read_text())["trajectories"]
    for k, (s, plan) in enumerate(zip(suites, plans), start=1):
        cases = s.findall("testcase")
        assert {c.get("classname") for c in cases} == {f"robtest.check.fig3.trajectory{k}"}
        # a testcase per move of that trajectory, at least
        assert len(cases) >= len(plan["path"]) - 1
    data = json.loads(report.read_text())
    assert data["passed"] is True and len(data["trajectories"]) == 3


def test_a_fault_in_one_trajectory_fails_that_one_only(folder, tmp_path, capsys):
    logs = [_simulate(folder, tmp_path, 1), _simulate(folder, tmp_path, 2, "miss:2"), _simulate(folder, tmp_path, 3)]
    junit = tmp_path / "junit.xml"
    capsys.readouterr()
    assert main(["check", str(folder / "suite.json"), *logs, "--junit", str(junit)]) == 1
    assert "FAIL (trajectories 2)" in capsys.readouterr().out
    SCHEMA.validate(str(junit))
    suites = ET.parse(junit).getroot().findall("testsuite")
    assert [int(s.get("failures")) > 0 for s in suites] == [False, True, False]


def test_the_wrong_number_of_logs_exits_2_and_writes_nothing(folder, tmp_path, capsys):
    logs = [_simulate(folder, tmp_path, k) for k in (1, 2)]
    junit = tmp_path / "junit.xml"
    capsys.readouterr()
    assert main(["check", str(folder / "suite.json"), *logs, "--junit", str(junit)]) == 2
    err = capsys.readouterr().err
    assert "has 3 trajectories: give 3 logs" in err and "Traceback" not in err
    assert not junit.exists()
    # a result file takes one log
    assert main(["check", str(folder / "trajectory-1.json"), *logs]) == 2
    assert "give one LOG" in capsys.readouterr().err


def test_a_damaged_suite_file_exits_2_located(folder, tmp_path, capsys):
    data = json.loads((folder / "suite.json").read_text())
    data["trajectories"][0]["waypoints"][0].pop("at")
    bad = tmp_path / "suite.json"
    bad.write_text(json.dumps(data, indent=2))
    log = _simulate(folder, tmp_path, 1)
    capsys.readouterr()
    assert main(["check", str(bad), log, log, log]) == 2
    err = capsys.readouterr().err
    assert re.search(rf"{re.escape(str(bad))}:\d+: trajectories\[0\]: waypoints\[0\]\.at: required", err)


def _status(args) -> int:
    """The exit status of ``robtest`` with ``args`` (argparse's refusals exit 2 themselves)."""
    try:
        return main(args)
    except SystemExit as exc:
        return exc.code


@pytest.mark.parametrize("args, message", [
    (["-k", "0"], "argument -k/--trajectories: must be >= 1, got 0"),
    (["-k", "10001"], "argument -k/--trajectories: must be <= 10000, got 10001"),
    (["-k", "2", "--until-covered"], "not allowed with argument"),
    (["--until-covered", "1.5"], "must be a share in (0, 1], got 1.5"),
    (["--min-quality", "2"], "must be a share in [0, 1], got 2"),
    (["--cover", "lines"], "invalid choice: 'lines'"),
    (["--start", "p99"], "search.start: no point named 'p99'"),
    (["--time-limit", "-1"], "argument --time-limit: must be > 0, got -1"),
    # found by the fuzzer: CP-SAT's parameters refused it with a TypeError (status 3)
    (["--workers", "999999999999999999999"], "argument --workers: must be <= 256, got 999999999999999999999"),
])
def test_bad_options_exit_2_with_nothing_written(tmp_path, capsys, args, message):
    out, js = tmp_path / "out", tmp_path / "s.json"
    assert _status(["suite", FIG3, *args, "--json", str(js), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not out.exists() and not js.exists()


def test_a_bad_scene_section_exits_2_with_the_line(tmp_path, capsys):
    scene = tmp_path / "cell.yaml"
    scene.write_text(Path(FIG3).read_text() + "suite:\n  trajectories: 3\n  cover: zone\n")
    js = tmp_path / "s.json"
    assert main(["suite", str(scene), "--json", str(js)]) == 2
    err = capsys.readouterr().err
    line = len(Path(FIG3).read_text().splitlines()) + 3
    assert f"cell.yaml:{line}: suite.cover: unknown coverage 'zone' (did you mean 'zones'?)" in err
    assert not js.exists()


def test_zones_asked_of_a_scene_without_zones_exit_2(tmp_path, capsys):
    scene = tmp_path / "bare.yaml"
    scene.write_text("robtest: 1\nworkspace: {sphere: {center: [0, 0, 0], radius: 500}}\n"
                     "points:\n  - {name: a, at: [0, 0, 0]}\n  - {name: b, at: [100, 0, 0]}\n")
    assert main(["suite", str(scene), "--cover", "zones", "-q"]) == 2
    assert "--cover zones needs zones in the scene" in capsys.readouterr().err


def test_an_occupied_output_folder_is_refused_before_searching(tmp_path, capsys, monkeypatch):
    def no_search(*args, **kwargs):
        raise AssertionError("searched although the output folder was refused")

    monkeypatch.setattr("robtest.suite.suite_scene", no_search)
    (tmp_path / "suite.json").write_text("{}")
    assert main(["suite", FIG3, "-o", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "suite.json" in err and "--force" in err
    assert [p.name for p in tmp_path.iterdir()] == ["suite.json"]


def test_a_proved_infeasible_suite_exits_1(tmp_path, capsys):
    js = tmp_path / "s.json"
    assert main(["suite", FIG3, "-k", "2", "--min-cost", "1e9", "--json", str(js), "--deterministic", "-q"]) == 1
    assert "infeasible" in capsys.readouterr().err
    assert json.loads(js.read_text())["status"] == "infeasible"


@pytest.mark.slow
def test_an_arm_cell_suite_carries_the_arm_and_its_logs_pass(tmp_path, capsys):
    out = tmp_path / "out"
    cell = str(EXAMPLES / "cell_irb2400.yaml")
    assert main(["suite", cell, "-k", "2", "--time-limit", "10", "--deterministic", "-q", "-o", str(out)]) == 0
    data = json.loads((out / "suite.json").read_text())
    for result in data["trajectories"]:
        assert result["arm"] == result["arm_setup"]["arm"]
        assert all(len(w["joints"]) == 6 for w in result["waypoints"])
    logs = [_simulate(out, tmp_path, k) for k in (1, 2)]
    capsys.readouterr()
    assert main(["check", str(out / "suite.json"), *logs]) == 0
    assert "2 trajectories: PASS" in capsys.readouterr().out
