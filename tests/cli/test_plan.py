"""``robtest plan``: the summary, the output folder, the targets, and a proved infeasibility."""

from __future__ import annotations

import argparse
import json

import pytest

from processes import EXAMPLES
from robtest.bench.instances import random_scene, scene_yaml
from robtest.cli import main
from robtest.cli.plan import targets
from robtest.emit.outputs import MANIFEST_NAME

FIG3 = str(EXAMPLES / "fig3.yaml")


def test_plan_summary_shortens_a_long_path_but_counts_every_move(capsys, tmp_path):
    scene = tmp_path / "cell.yaml"
    scene.write_text(scene_yaml(random_scene(40, 2, seed=1)))
    assert main(["plan", str(scene), "--time-limit", "2", "--json", str(tmp_path / "p.json")]) == 0
    line = next(l for l in capsys.readouterr().out.splitlines() if l.startswith("  path"))
    path = json.loads((tmp_path / "p.json").read_text())["path"]
    assert len(path) > 16
    assert f"... {len(path) - 16} more ..." in line and line.endswith(f"({len(path) - 1} moves)")
    assert line.split()[1] == path[0] and path[-1] in line


@pytest.mark.slow
def test_plan_command_writes_the_folder(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["plan", FIG3, "-o", str(out), "--solver", "dfs", "--deterministic"]) == 0
    printed = capsys.readouterr().out
    names = {"plan.json", "graph.json", "trajectories_test.mod", "trajectories_test.script", "plan.png"}
    assert {p.name for p in out.iterdir()} == names | {MANIFEST_NAME}
    assert all(f"wrote {out / n}" in printed for n in names) and MANIFEST_NAME not in printed
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert main(["plan", FIG3, "-o", str(out), "--solver", "dfs", "--deterministic", "-q"]) == 0
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


def test_plan_command_target_choice(tmp_path):
    assert main(["plan", FIG3, "-o", str(tmp_path), "--solver", "dfs", "-q", "--target", "urscript"]) == 0
    assert {p.suffix for p in tmp_path.iterdir()} == {".json", ".script", ".png"}


def test_plan_command_refuses_before_searching(tmp_path, capsys, monkeypatch):
    def no_search(*args, **kwargs):
        raise AssertionError("searched although the output folder was refused")

    monkeypatch.setattr("robtest.plan.plan_scene", no_search)
    (tmp_path / "plan.json").write_text("{}")
    assert main(["plan", FIG3, "-o", str(tmp_path), "--solver", "dfs"]) == 2
    err = capsys.readouterr().err
    assert "plan.json" in err and "--force" in err and "Traceback" not in err
    assert [p.name for p in tmp_path.iterdir()] == ["plan.json"]


def test_plan_command_rejects_an_unknown_target(capsys):
    with pytest.raises(SystemExit) as info:
        main(["plan", FIG3, "-o", "unused", "--target", "rapid,kuka"])
    assert info.value.code == 2
    assert "unknown target 'kuka'" in capsys.readouterr().err


def test_targets_keep_the_order_given_and_drop_repeats():
    assert targets("rapid") == ("rapid",)
    assert targets(" urscript,rapid,urscript ") == ("urscript", "rapid")
    with pytest.raises(argparse.ArgumentTypeError, match="unknown target 'kuka'"):
        targets("rapid,kuka")
    with pytest.raises(argparse.ArgumentTypeError, match="no target"):
        targets(" , ")


def test_a_proved_infeasibility_is_status_1_with_its_reason_and_the_result_file(tmp_path, capsys):
    out = tmp_path / "plan.json"
    status = main(["plan", FIG3, "--solver", "dfs", "--min-cost", "100000", "--start", "p10",
                   "--max-visits", "2", "--json", str(out), "-q"])
    assert status == 1
    err = capsys.readouterr().err
    assert err.startswith("robtest plan: infeasible: no trajectory of 'fig3' starts at 'p10', "
                          "costs at least 100000, visits no point more than 2 times; "
                          "the dfs search proved it")
    assert json.loads(out.read_text())["status"] == "infeasible"


@pytest.mark.slow
def test_deterministic_plans_of_300_points_are_the_same_bytes(tmp_path):
    """Issue 15: two ``--deterministic`` runs at 300 points once gave different bounds."""
    scene = tmp_path / "cell.yaml"
    scene.write_text(scene_yaml(random_scene(300, 6, seed=5)))
    outputs = []
    for k in range(2):
        out = tmp_path / f"plan{k}.json"
        assert main(["plan", str(scene), "--deterministic", "--time-limit", "2", "-q", "--json", str(out)]) == 0
        outputs.append(out.read_bytes())
    assert outputs[0] == outputs[1]
    assert json.loads(outputs[0])["status"] in ("feasible", "optimal")


def test_a_plan_with_an_arm_says_so_and_a_point_out_of_its_reach_is_status_2(tmp_path, capsys):
    cell = EXAMPLES / "cell_irb2400.yaml"
    out = tmp_path / "plan.json"
    assert main(["plan", str(cell), "--deterministic", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "  arm    abb_irb2400: joints at every waypoint, each move re-checked; axis 1 from " in text
    data = json.loads(out.read_text())
    assert data["arm"] == "abb_irb2400" and all(len(w["joints"]) == 6 for w in data["waypoints"])
    far = tmp_path / "far.yaml"
    lines = cell.read_text().replace("  - {name: p140, at: [700, 100, 1100]}",
                                     "  - {name: p140, at: [700, 100, 1100]}\n  - {name: far, at: [1700, 0, 600]}")
    far.write_text(lines)
    line = next(k for k, text in enumerate(lines.splitlines(), 1) if "name: far" in text)
    assert main(["plan", str(far), "--json", str(tmp_path / "far.json")]) == 2
    err = capsys.readouterr().err
    assert f"{far}:{line}: points[14]: point 'far' is unreachable by abb_irb2400 (" in err
    assert "Traceback" not in err and not (tmp_path / "far.json").exists()


def test_a_target_that_needs_an_arm_is_refused_before_searching_and_located(tmp_path, capsys, monkeypatch):
    def no_search(*args, **kwargs):
        raise AssertionError("searched although a target cannot write the scene")

    monkeypatch.setattr("robtest.plan.plan_scene", no_search)
    scene = tmp_path / "cell.yaml"
    scene.write_text(open(FIG3).read().replace("zone: fine", "zone: z10"))
    out = tmp_path / "out"
    assert main(["plan", str(scene), "-o", str(out), "--target", "rapid,krl,fanuc"]) == 2
    err = capsys.readouterr().err
    assert "arm: target krl needs the scene's arm" in err
    assert "arm: target fanuc needs the scene's arm" in err
    assert "program.zone: FANUC's CNTn is not a corner radius" in err and f"{scene}:" in err
    assert "Traceback" not in err and not out.exists()


def test_every_target_the_scene_allows_is_written(tmp_path):
    assert main(["plan", FIG3, "-o", str(tmp_path), "--solver", "dfs", "-q", "--target", "rapid,urscript,abb_mpe"]) == 0
    names = {p.name for p in tmp_path.iterdir()}
    assert {"trajectories_test.mod", "trajectories_test.script", "trajectories_test_abb_mpe.py"} <= names


def test_an_arm_scene_writes_its_vendors_language_by_default(tmp_path):
    out = tmp_path / "out"
    assert main(["plan", str(EXAMPLES / "cell_irb2400.yaml"), "-o", str(out), "-q", "--time-limit", "5"]) == 0
    programs = {p.suffix for p in out.iterdir()} & {".mod", ".script", ".src", ".ls"}
    assert programs == {".mod"}  # ABB's RAPID only: URScript is refused for an ABB arm
