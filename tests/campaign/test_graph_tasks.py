"""A large graph built in row ranges as tasks on the cluster: the same file as in one process."""

from __future__ import annotations

import numpy as np
import pytest

from robtest.bench.instances import random_scene, scene_yaml
from robtest.campaign.engine import ordered_map
from robtest.cli import main
from robtest.graph.build import build_graph
from robtest.graph.columnar import read_columnar, write_columnar
from robtest.scene.load import load_scene, scene_from_dict

import campaign_helpers

pytestmark = pytest.mark.slow


def test_robtest_graph_in_ranges_on_the_cluster_is_the_graph_of_one_process(ready, tmp_path, capsys):
    path = tmp_path / "big.yaml"
    path.write_text(scene_yaml(random_scene(700, 8, seed=7)))
    address = ready.scheduler.address
    assert main(["graph", str(path), "--npz", str(tmp_path / "cluster.npz"), "--scheduler", address,
                 "--deterministic", "--json", str(tmp_path / "g.json")]) == 0
    assert "700 points" in capsys.readouterr().out
    assert main(["graph", str(path), "--npz", str(tmp_path / "alone.npz"), "--deterministic", "-q"]) == 0
    assert (tmp_path / "cluster.npz").read_bytes() == (tmp_path / "alone.npz").read_bytes()
    whole = build_graph(load_scene(path))
    back = read_columnar(tmp_path / "cluster.npz")
    assert np.array_equal(back.blocked_by, whole.blocked_by)
    assert np.array_equal(back.cost, whole.cost, equal_nan=True)


def test_a_range_whose_worker_dies_is_built_again(ready, tmp_path):
    scene = scene_from_dict(random_scene(200, 5, seed=2))
    job = campaign_helpers.die_once_then(str(tmp_path / "died"), lambda j: __import__(
        "robtest.graph.columnar", fromlist=["run_rows_job"]).run_rows_job(j))
    run = ordered_map(ready, retries=1)
    out = tmp_path / "g.npz"
    write_columnar(scene, out, job_pairs=2000, run=lambda fn, jobs: run(job, jobs))
    assert (tmp_path / "died").exists()
    assert np.array_equal(read_columnar(out).blocked_by, build_graph(scene).blocked_by)
