"""``robtest graph``: build the reachability graph of a scene and summarise it."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from .args import worker_count

DESCRIPTION = (
    "Decide every straight move between two points of SCENE (inside the workspace, "
    "farther than the clearance from every zone, with a cost) and print a summary."
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scene", metavar="SCENE", help="scene file (YAML or JSON)")
    p.add_argument("--json", metavar="FILE", help="write the graph file (points, arcs, blocked) here")
    p.add_argument("--plot", metavar="FILE",
                   help="write a PNG picture here: the density per point, the blocked moves by blocker")
    p.add_argument("--npz", metavar="FILE",
                   help="write the graph as a columnar file (numpy .npz), built in row ranges "
                        "without holding the whole graph in memory")
    where = p.add_mutually_exclusive_group()
    where.add_argument("-j", "--jobs", type=worker_count, metavar="N",
                       help="with --npz: build the ranges as tasks on an embedded dask cluster of N "
                            "processes (needs robtest[campaign])")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="with --npz: build the ranges as tasks on the dask cluster at ADDRESS")
    p.add_argument("--deterministic", action="store_true",
                   help="with --npz: zero the times in the file (same scene, same bytes)")
    p.add_argument("--force", action="store_true",
                   help="replace the files of --json, --npz and --plot even if robtest did not write them")
    p.add_argument("-q", "--quiet", action="store_true", help="no summary")


def run(args: argparse.Namespace) -> int:
    from ..errors import OutputError
    from ..graph.build import build_graph
    from ..graph.model import Graph
    from ..io import Chunks, Streamed, check_outputs, json_chunks, write_outputs
    from ..limits import require_disk
    from ..scene.load import load_scene

    if (args.jobs or args.scheduler) and not args.npz:
        raise OutputError("--jobs and --scheduler build the columnar file: give --npz FILE")
    t0 = time.perf_counter()
    scene = load_scene(args.scene)
    guard = {"force": args.force, "inputs": [args.scene]}
    check_outputs([p for p in (args.json, args.npz, args.plot) if p], **guard)  # refused before the work
    if args.json:
        require_disk(args.json, Graph.file_bytes(scene.names), f"the graph file of {len(scene.names)} points")
    t1 = time.perf_counter()
    files = {}
    built = {}  # what the columnar file's writer built: its summary, and the graph read back
    if args.npz:
        from ..campaign.engine import ClusterOptions, write_graph_file

        cluster = ClusterOptions(jobs=args.jobs, scheduler=args.scheduler) if args.jobs or args.scheduler else None

        def columnar(fh) -> None:
            built["info"] = write_graph_file(scene, fh, cluster, deterministic=args.deterministic)
            if args.json or args.plot:
                from ..graph.columnar import read_columnar

                fh.seek(0)
                built["graph"] = read_columnar(fh)

        files[args.npz] = Streamed(columnar)  # built while written: the first file written
    else:
        built["graph"] = built["info"] = build_graph(scene)
    t2 = time.perf_counter()  # the build (with --npz: the build and its file)
    if args.json:
        files[args.json] = Chunks(lambda: json_chunks(built["graph"].file_data()))
    if args.plot:
        from ..emit.graph_picture import graph_picture

        files[args.plot] = Chunks(lambda: [graph_picture(scene, built["graph"])])
    written = write_outputs(files, **guard)
    graph = built["info"]
    if args.npz:
        t2 = time.perf_counter()
    if not args.quiet:
        print(summary(scene.name, graph, load_s=t1 - t0, build_s=t2 - t1))
        for path in written:
            print(f"wrote {path}")
    return 0


def summary(name: str, graph, load_s: float, build_s: float) -> str:
    """Points, arcs, density, who blocks how many moves, per-zone work and times.

    ``graph`` may also be the :class:`~robtest.graph.columnar.ColumnarInfo` of a columnar file.
    """
    n = graph.n
    if getattr(graph, "grouped", False):
        return _grouped_summary(name, graph, load_s, build_s)
    lines = [
        f"{name}: {n} points, {graph.n_arcs} arcs of {n * (n - 1)} moves, "
        f"density Rho {graph.density:.3f}",
        f"  time      load {load_s:.3f} s, graph {build_s:.3f} s",
    ]
    counts = graph.blocked_counts()
    blocked = ", ".join(f"{k} {v}" for k, v in counts.items() if v)
    lines.append(f"  blocked   {blocked or 'none'} (ordered moves, first blocker)")
    lines += _tested(graph)
    return "\n".join(lines)


def _grouped_summary(name: str, graph, load_s: float, build_s: float) -> str:
    """A configuration graph: points and nodes, moves between points with an arc, the table of reasons."""
    import numpy as np

    n, m = graph.n_points, graph.n
    point = graph.point_of
    u, v = np.nonzero(graph.arcs)
    linked = np.zeros((n, n), dtype=bool)
    linked[point[u], point[v]] = True
    lines = [
        f"{name}: {n} points in {m} configurations (nodes), {graph.n_arcs} arcs of {m * (m - 1)} node moves, "
        f"density Rho {graph.density:.3f}",
        f"  moves     {int(linked.sum())} of {n * (n - 1)} moves between points have an arc in some configuration",
        f"  time      load {load_s:.3f} s, graph {build_s:.3f} s",
        "  blocked   ordered node moves, by first blocker:",
    ]
    counts = {k: c for k, c in graph.blocked_counts().items() if c}
    width = max([len(k) for k in counts] + [6])
    for reason, count in counts.items():
        lines.append(f"    {reason:{width}}  {count:9d}")
    lines += _tested(graph)
    return "\n".join(lines)


def _tested(graph) -> list[str]:
    """Per blocker tested (workspace, zones, the arm): how its pairs were decided."""
    lines = []
    if graph.zone_stats:
        width = max(len(s.name) for s in graph.zone_stats)
        head = f"{'free':>8} {'blocked':>8} {'undecided':>9} {'ms':>8}  method"
        lines.append(f"  {'tested':{width}}  {head}")
        for s in graph.zone_stats:
            lines.append(
                f"  {s.name:{width}}  {s.free:8d} {s.blocked:8d} {s.undecided:9d} "
                f"{s.time_s * 1e3:8.1f}  {s.method}"
            )
        lines.append("  (segments still free when tested; undecided ones count as blocked)")
        if any(s.name == "arm" for s in graph.zone_stats):
            lines.append("  (arm: pairs of points x branches with a configuration at both ends; free: the path "
                         "is proved, the joint limits then decided per node)")
    return lines
