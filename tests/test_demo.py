"""``robtest demo``: the bundled cell end to end, its files, reruns and refusals, its check step."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from robtest.cli import main
from robtest.demo import DEMO_CHECK_FILES, DEMO_FAULTS, STEPS, DemoRun, check_simulated_executions, run_demo
from robtest.emit.outputs import MANIFEST_NAME
from robtest.io import read_json
from robtest.plan import plan_from_dict
from robtest.scene.rapid import read_robtargets
from robtest.solve import SearchOptions
from robtest.solve.validate import check_path

from program_readers import rapid_moves, rapid_structure

EXPECTED_FILES = {"plan.json", "graph.json", "cell_stress.mod", "cell_stress.script", "plan.png",
                  "execution-miss.csv", "check-miss.png", "check-miss.xml"}


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo") / "robtest-demo"
    lines: list[str] = []
    run = run_demo(out, echo=lines.append)
    return run, out, lines


def test_demo_writes_every_file_and_says_so(demo):
    run, out, lines = demo
    assert {p.name for p in out.iterdir()} == EXPECTED_FILES | {MANIFEST_NAME}
    wrote = [line.split()[-1] for line in lines if line.startswith("wrote")]
    assert {p.split("/")[-1] for p in wrote} == EXPECTED_FILES
    assert lines[0].startswith("scene      cell: 14 points, 5 zones")


def test_demo_trajectory_is_valid_in_its_graph(demo):
    run, out, _ = demo
    plan = plan_from_dict(json.loads((out / "plan.json").read_text()))
    assert plan.status in ("optimal", "feasible") and len(plan.path) >= 2
    graph = run.graph
    path = [graph.index(n) for n in plan.path]
    options = SearchOptions(start=graph.index(run.scene.search.start))
    assert check_path(graph, path, options) == pytest.approx(plan.cost, abs=1e-3 * len(path))


def test_demo_programs_follow_the_trajectory(demo):
    run, out, _ = demo
    module = (out / "cell_stress.mod").read_text()
    assert rapid_structure(module) == []
    assert [target for _, target, _, _ in rapid_moves(module)] == list(run.plan.path)
    assert [t.name for t in read_robtargets(out / "cell_stress.mod")] == list(dict.fromkeys(run.plan.path))
    script = (out / "cell_stress.script").read_text()
    assert script.count("movej(") == 1 and script.count("movel(") == len(run.plan.path) - 1


def test_demo_reruns_over_its_own_files(demo, tmp_path):
    _, out, _ = demo
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert main(["demo", "-o", str(out)]) == 0
    after = {p.name: p.read_bytes() for p in out.iterdir()}
    assert after.keys() == before.keys()
    # deterministic search and zeroed timings: the same bytes, picture included
    assert after == before


def test_demo_refuses_a_users_file(tmp_path, capsys):
    out = tmp_path / "robtest-demo"
    out.mkdir()
    (out / "cell_stress.mod").write_text("MODULE mine\nENDMODULE\n")
    assert main(["demo", "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "cell_stress.mod" in err and "--force" in err and "Traceback" not in err
    assert [p.name for p in out.iterdir()] == ["cell_stress.mod"]
    assert main(["demo", "-o", str(out), "--force"]) == 0
    assert (out / "cell_stress.mod").read_text().startswith("MODULE cell_stress")


def test_steps_are_a_plain_list_others_can_extend():
    assert [what for what, _ in STEPS] == [
        "load the bundled cell",
        "check the output folder",
        "build the reachability graph",
        "search the trajectory of maximum cost",
        "simulate executions and check them",
        "write programs, graph, pictures and checks",
    ]
    assert all(callable(step) for _, step in STEPS)


# -- the check step ---------------------------------------------------------------------

PLAN_FILE = Path(__file__).parent / "data" / "logs" / "plan-square.json"


def test_check_step_comes_before_the_files_it_adds_to():
    names = [what for what, _ in STEPS]
    assert names.index("simulate executions and check them") < \
        names.index("write programs, graph, pictures and checks")


def test_check_step_shows_the_failing_moves():
    run = DemoRun(out_dir=Path("out"))
    run.plan = plan_from_dict(read_json(PLAN_FILE))
    lines = check_simulated_executions(run)
    assert lines[0].startswith("check      simulated execution: PASS, 391 samples, "
                               "max deviation 0.000 mm")
    assert DEMO_FAULTS == ("miss",)  # the middle point, p30 of five
    assert lines[1] == ("check      with fault miss: FAIL, 2 of 4 moves failed; "
                        "never reached: p30")
    assert lines[2].startswith("           move 2 (p20 -> p30): point p30 never reached")
    assert lines[-1] == (f"           the picture: {Path('out') / 'check-miss.png'}; again: robtest check "
                         f"{Path('out') / 'plan.json'} {Path('out') / 'execution-miss.csv'} --plot check.png")
    assert set(run.files) == set(DEMO_CHECK_FILES)
    log, picture, junit = (run.files[name] for name in DEMO_CHECK_FILES)
    assert log.startswith("t,x,y,z\n") and picture[:8] == b"\x89PNG\r\n\x1a\n"
    assert 'failures="2"' in junit


def test_the_readmes_worked_example_is_what_the_demo_says(demo):
    import re

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    block = next(m.group(1) for m in re.finditer(r"```text\n(.*?)```", readme, re.S)
                 if m.group(1).startswith("scene      cell:"))

    def untimed(text: str) -> str:  # the search's time varies
        return re.sub(r"in \d+\.\d+ s", "in T s", text)

    said = [untimed(line) for line in demo[2]]
    for line in block.splitlines():
        assert untimed(line) in said, line
