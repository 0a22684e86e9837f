"""The columnar graph file: built in row ranges, it reads back into the graph build_graph gives."""

from __future__ import annotations

import io
import zipfile

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from robtest.bench.instances import random_scene
from robtest.errors import GraphFileError
from robtest.graph.build import build_graph, build_rows
from robtest.graph.columnar import (
    columnar_info,
    iter_columnar,
    read_columnar,
    row_ranges,
    write_columnar,
    write_graph_columnar,
)
from robtest.scene.load import scene_from_dict


def same_graph(a, b) -> None:
    assert a.names == b.names and a.blockers == b.blockers
    assert np.array_equal(a.positions, b.positions)
    assert np.array_equal(a.cost, b.cost, equal_nan=True)
    assert np.array_equal(a.blocked_by, b.blocked_by)
    counts = lambda g: [(s.name, s.free, s.blocked, s.undecided, s.method) for s in g.zone_stats]
    assert counts(a) == counts(b)


@settings(max_examples=25, deadline=None)
@given(
    points=st.integers(1, 40),
    zones=st.integers(0, 7),
    seed=st.integers(0, 10_000),
    job_pairs=st.integers(1, 300),
    block_pairs=st.integers(1, 100),
)
def test_built_in_row_ranges_it_reads_back_as_the_whole_graph(points, zones, seed, job_pairs, block_pairs):
    scene = scene_from_dict(random_scene(points, zones, seed))
    whole = build_graph(scene)
    buffer = io.BytesIO()
    info = write_columnar(scene, buffer, job_pairs=job_pairs, block_pairs=block_pairs, deterministic=True)
    same_graph(read_columnar(io.BytesIO(buffer.getvalue())), whole)
    assert info.n_arcs == whole.n_arcs and info.blocked_counts() == whole.blocked_counts()
    assert info.blocks == len(row_ranges(points, job_pairs))
    # the same graph cut the same way is the same bytes, built in ranges or from the whole graph
    again = io.BytesIO()
    write_graph_columnar(whole, again, job_pairs=job_pairs, deterministic=True)
    assert again.getvalue() == buffer.getvalue()


def test_row_ranges_cover_every_pair_once():
    n = 57
    seen = []
    for start, end in row_ranges(n, job_pairs=100):
        assert end > start
        seen.extend(range(start, end))
    assert seen == list(range(n - 1))


def test_build_rows_gives_the_verdicts_of_the_whole_build():
    scene = scene_from_dict(random_scene(60, 6, seed=4))
    whole = build_graph(scene)
    rows = build_rows(scene.workspace, scene.zones, scene.clearance, scene.positions, 10, 25)
    assert set(rows.i.tolist()) == set(range(10, 25)) and (rows.j > rows.i).all()
    geometry = whole.blocked_by[rows.i, rows.j]
    # the cost is not a geometric blocker: a free segment is -1 in the rows
    expected = np.where(geometry == len(whole.blockers) - 1, -1, geometry)
    assert np.array_equal(rows.first, expected)


def test_a_directed_cost_gives_each_direction_its_own_verdict():
    data = {
        "robtest": 1,
        "workspace": {"sphere": {"center": [0, 0, 0], "radius": 1000}},
        "points": [{"name": f"p{k}", "at": [100.0 * k, 0, 0]} for k in range(4)],
        "cost": {"matrix": [[None, 1, None, 3], [5, None, 2, None], [1, 1, None, 1], [None, None, 4, None]]},
    }
    scene = scene_from_dict(data)
    buffer = io.BytesIO()
    write_columnar(scene, buffer, job_pairs=2)
    graph = read_columnar(io.BytesIO(buffer.getvalue()))
    same_graph(graph, build_graph(scene))
    assert graph.blockers[graph.blocked_by[0, 2]] == "cost" and graph.cost[2, 0] == 1


def test_written_to_a_path_it_is_all_or_nothing(tmp_path):
    scene = scene_from_dict(random_scene(30, 3, seed=1))
    target = tmp_path / "g.npz"

    def failing(fn, jobs):
        for k, job in enumerate(jobs):
            if k == 2:
                raise RuntimeError("worker lost")
            yield fn(job)

    with pytest.raises(RuntimeError):
        write_columnar(scene, target, job_pairs=50, run=failing)
    assert list(tmp_path.iterdir()) == []
    write_columnar(scene, target, job_pairs=50)
    assert [p.name for p in tmp_path.iterdir()] == ["g.npz"]
    assert sum(b.moves for b in iter_columnar(target)) == 30 * 29
    with np.load(target, allow_pickle=False) as z:  # plain numpy reads it
        assert list(z["points"][:2]) == ["p1", "p2"]


def test_a_file_that_is_not_a_columnar_graph_is_refused(tmp_path):
    with pytest.raises(GraphFileError, match="no such file"):
        read_columnar(tmp_path / "none.npz")
    text = tmp_path / "text.npz"
    text.write_text("hello")
    with pytest.raises(GraphFileError, match="not a columnar graph file"):
        read_columnar(text)
    other = tmp_path / "other.npz"
    np.savez(other, a=np.zeros(3))
    with pytest.raises(GraphFileError, match="no 'format' array"):
        columnar_info(other)


def test_a_damaged_file_is_refused_with_what_is_wrong(tmp_path):
    scene = scene_from_dict(random_scene(12, 2, seed=3))
    good = tmp_path / "g.npz"
    write_columnar(scene, good, job_pairs=20)

    def rewrite(name, change):
        out = tmp_path / name
        with zipfile.ZipFile(good) as src, zipfile.ZipFile(out, "w") as dst:
            for info in src.infolist():
                if info.filename == change[0]:
                    if change[1] is not None:
                        buffer = io.BytesIO()
                        np.save(buffer, change[1])
                        dst.writestr(info, buffer.getvalue())
                else:
                    dst.writestr(info, src.read(info))
        return out

    missing = rewrite("missing.npz", ("b000001_arc_cost.npy", None))
    with pytest.raises(GraphFileError, match="b000001_arc_cost' is missing"):
        read_columnar(missing)
    with np.load(good) as z:
        arcs = len(z["b000000_arc_to"])
    beyond = rewrite("beyond.npz", ("b000000_arc_to.npy", np.full(arcs, 99, dtype=np.int32)))
    with pytest.raises(GraphFileError, match="point index beyond 12"):
        read_columnar(beyond)
    version = rewrite("version.npz", ("format.npy", np.array("robtest graph columnar 9")))
    with pytest.raises(GraphFileError, match="columnar 9"):
        read_columnar(version)
    short = rewrite("short.npz", ("b000000_arc_cost.npy", np.zeros(1)))
    with pytest.raises(GraphFileError, match="differ in length"):
        read_columnar(short)
