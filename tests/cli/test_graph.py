"""``robtest graph``: the graph file of the contract, and nothing written for a bad scene."""

from __future__ import annotations

import json
import re
from pathlib import Path

from robtest.cli import main
from robtest.graph.build import build_graph
from robtest.scene.load import load_scene

EXAMPLES = Path(__file__).resolve().parents[2] / "src" / "robtest" / "examples"


def test_graph_command_writes_the_contract_file(tmp_path, capsys):
    out = tmp_path / "g.json"
    assert main(["graph", f"{EXAMPLES}/cell.yaml", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "density Rho" in text and "robot" in text and f"wrote {out}" in text
    data = json.loads(out.read_text())
    want = build_graph(load_scene(f"{EXAMPLES}/cell.yaml")).to_dict()
    assert data == json.loads(json.dumps(want))
    n = len(data["points"])
    assert len(data["arcs"]) + len(data["blocked"]) == n * (n - 1)
    zones = {"robot", "table", "cabinet", "lamp", "pipe"}
    assert {b[2] for b in data["blocked"]} <= zones | {"workspace", "cost"}


def test_graph_command_on_a_bad_scene_writes_nothing(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "robtest: 1\nworkspace: {sphere: {center: [0, 0, 0], radius: 100}}\n"
        "zones:\n  - name: z\n    sphere: {center: [0, 0, 0], radius: -5}\n"
        "points:\n  - {name: a, at: [0, 0, 50]}\n"
    )
    out = tmp_path / "g.json"
    assert main(["graph", str(bad), "--json", str(out)]) == 2
    err = capsys.readouterr().err
    assert "zones[0]" in err and "radius" in err and "Traceback" not in err
    assert not out.exists()


def test_the_graph_of_an_arm_scene_lists_its_nodes_and_reasons(tmp_path, capsys):
    out = tmp_path / "graph.json"
    assert main(["graph", str(EXAMPLES / "cell_irb2400.yaml"), "--json", str(out)]) == 0
    text = capsys.readouterr().out
    data = json.loads(out.read_text())
    assert text.startswith(f"cell_irb2400: 14 points in {len(data['nodes'])} configurations (nodes), "
                           f"{len(data['arcs'])} arcs")
    counts = {}
    for _, _, reason in data["blocked"]:
        counts[reason] = counts.get(reason, 0) + 1
    for reason, count in counts.items():  # the table: each reason and its count of node moves
        assert re.search(rf"^    {re.escape(reason)} +{count}$", text, re.M), reason
    assert re.search(r"^  arm +\d+ +\d+ +0 +[\d.]+  certified MoveL", text, re.M)


def test_an_arm_scene_has_no_columnar_file_yet(tmp_path, capsys):
    assert main(["graph", str(EXAMPLES / "cell_irb2400.yaml"), "--npz", str(tmp_path / "g.npz")]) == 2
    assert "a scene with an arm has a configuration graph" in capsys.readouterr().err
    assert not (tmp_path / "g.npz").exists()
