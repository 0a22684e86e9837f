"""``robtest bench campaign``: what the cluster buys, against the serial loop of the same run.

Contract: two measurements, each against its baseline measured in the same run.

Tasks. ``scenes`` small random cells (:func:`robtest.bench.instances.random_scene`,
sizes cycling through ``points``, seeds 0, 1, ...) are planned (CP-SAT,
``solver_workers`` threads each, deterministic, so both sides do the same
work) once by the serial loop (:func:`robtest.campaign.execute_task` on each
task in this process) and once as a campaign on an embedded cluster of
``workers`` processes (:func:`robtest.campaign.run_tasks`, results written to
a store and run folders in a temporary folder, as a campaign does). Reported:
both walls, the speed-up, the cluster's start, and the overhead per task:
``(wall x workers - time spent inside the tasks) / tasks``, the time a worker
is not running a task (submitting, transfer, writing the result, recording
it). The results of both sides must agree (status, cost, bound). The cores
each side used on average (CPU seconds over the wall) say how much of the
machine the run had: a speed-up cannot exceed what the workers got.

Both sides start with OR-Tools imported (the serial loop in this process,
the campaign in each worker), so the figures are those of a running campaign.

Graph. The graph of one ``graph_points``-point cell is built into a columnar
file in row ranges (:mod:`robtest.graph.columnar`) as tasks on the cluster,
and, as baselines in fresh processes, in row ranges in one process and whole
(:func:`robtest.graph.build.build_graph`, the dense graph in memory). Reported:
each wall and peak memory (Linux's peak resident set ``VmHWM``, counted from
just before the build, with the memory in use then), and whether both files
are the same bytes.
"""

from __future__ import annotations

import hashlib
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path


__all__ = ["CampaignBenchConfig", "QUICK", "measure_tasks", "measure_graph", "bench_campaign",
           "report_markdown", "add_arguments", "run"]


@dataclass(frozen=True)
class CampaignBenchConfig:
    """What ``robtest bench campaign`` measures (see the module's contract)."""

    scenes: int = 100
    points: tuple[int, ...] = (8, 9, 10, 11, 12, 13, 14)
    zones: int = 4
    workers: int = 2
    solver_workers: int = 1
    time_limit_s: float = 5.0
    graph_points: int = 10_000
    graph_zones: int = 6
    graph_seed: int = 1
    job_pairs: int = 1_000_000


#: ``--quick``: 20 scenes and a 2,000-point graph, well under a minute.
QUICK = CampaignBenchConfig(scenes=20, graph_points=2_000, job_pairs=200_000)


def _status_mb(field: str) -> float | None:
    """``VmHWM`` (peak) or ``VmRSS`` (now) of this process from /proc, MB; None elsewhere."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith(field + ":"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


def peak_memory_mb() -> float:
    """This process's peak resident set since it started or since :func:`reset_peak_memory`, MB.

    Linux's ``VmHWM``: unlike ``ru_maxrss`` it does not inherit the peak of
    the process a worker was forked from.
    """
    peak = _status_mb("VmHWM")
    return peak if peak is not None else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def reset_peak_memory() -> float:
    """Start counting the peak again from the memory in use now (Linux); that memory, MB."""
    try:
        Path("/proc/self/clear_refs").write_text("5")
    except OSError:
        pass
    now = _status_mb("VmRSS")
    return now if now is not None else peak_memory_mb()


def _cpu_s() -> float:
    """CPU seconds this process has used (user + system)."""
    t = os.times()
    return t.user + t.system


def _cores(client, cpu_before: dict, wall_s: float) -> float:
    """Cores the workers got on average since ``cpu_before`` (their CPU seconds over the wall)."""
    after = client.run(_cpu_s)
    return sum(after[w] - cpu_before[w] for w in after if w in cpu_before) / wall_s if wall_s > 0 else 0.0


def _warm_plan() -> float:
    """In a worker: import what a plan needs (OR-Tools), so no task pays for it."""
    from ..solve import get_solver

    get_solver("cpsat")
    return peak_memory_mb()


def _warm_rows() -> float:
    """In a worker: import what a range job needs, then count its peak memory from here."""
    import robtest.graph.columnar  # noqa: F401  (the import is the point)

    return reset_peak_memory()


def measure_tasks(config: CampaignBenchConfig, folder: Path) -> dict:
    """The serial loop and the campaign over the same tasks."""
    from ..campaign import Campaign, ResultStore, campaign_tasks, execute_task, run_tasks
    from ..campaign.engine import distributed, local_cluster
    from ..campaign.kinds import PlanSettings
    from ..campaign.spec import RandomScene, RunSpec

    scenes = tuple(RandomScene(config.points[k % len(config.points)], config.zones, k)
                   for k in range(config.scenes))
    settings = PlanSettings(time_limit_s=config.time_limit_s, workers=config.solver_workers,
                            deterministic=True)
    campaign = Campaign("bench", None, scenes, (None,), (RunSpec("plan", settings),), folder / "results", 0)
    tasks = campaign_tasks(campaign)

    _warm_plan()  # both sides start with OR-Tools loaded
    began, cpu = time.perf_counter(), _cpu_s()
    serial = [execute_task(task) for task in tasks]
    serial_s = time.perf_counter() - began
    serial_cores = (_cpu_s() - cpu) / serial_s

    client_class = distributed().Client
    began = time.perf_counter()
    with local_cluster(config.workers) as cluster, client_class(cluster) as client:
        client.wait_for_workers(config.workers)
        start_s = time.perf_counter() - began
        client.run(_warm_plan)
        with ResultStore(folder / "results" / "campaign.sqlite") as store:
            cpu = client.run(_cpu_s)
            began = time.perf_counter()
            report = run_tasks(tasks, store, client, folder / "results", retries=0)
            cluster_s = time.perf_counter() - began
            cluster_cores = _cores(client, cpu, cluster_s)
            records = store.records(t.key for t in tasks)
    inside_s = sum(r.time_s for r in records.values())
    agree = sum(
        (o.status, o.cost, o.bound) == (records[t.key].status, records[t.key].cost, records[t.key].bound)
        for t, o in zip(tasks, serial) if t.key in records
    )
    n = len(tasks)
    return {
        "tasks": n,
        "recorded": report.done + report.failed,
        "failed": report.failed,
        "agree": agree,
        "statuses": sorted({o.status for o in serial}),
        "serial_s": serial_s,
        "serial_inside_s": sum(o.time_s for o in serial),
        "cluster_start_s": start_s,
        "cluster_s": cluster_s,
        "cluster_inside_s": inside_s,
        "speedup": serial_s / cluster_s if cluster_s > 0 else None,
        "serial_cores": serial_cores,
        "cluster_cores": cluster_cores,
        "serial_cpu_per_task_ms": 1e3 * serial_cores * serial_s / n,
        "worker_cpu_per_task_ms": 1e3 * cluster_cores * cluster_s / n,
        "overhead_per_task_ms": 1e3 * (cluster_s * config.workers - inside_s) / n,
        "serial_overhead_per_task_ms": 1e3 * (serial_s - sum(o.time_s for o in serial)) / n,
    }


_ONE_PROCESS = r"""
import json, sys, time
from robtest.bench.campaign import peak_memory_mb, reset_peak_memory
from robtest.bench.instances import random_scene
from robtest.scene.load import scene_from_dict
n, zones, seed, how, target, job_pairs = sys.argv[1:7]
scene = scene_from_dict(random_scene(int(n), int(zones), int(seed)))
before = reset_peak_memory()
began = time.perf_counter()
if how == "whole":
    from robtest.graph.build import build_graph
    arcs = build_graph(scene).n_arcs
else:
    from robtest.graph.columnar import write_columnar
    arcs = write_columnar(scene, target, job_pairs=int(job_pairs), deterministic=True).n_arcs
wall = time.perf_counter() - began
print(json.dumps({"wall_s": wall, "arcs": arcs, "scene_mb": before, "peak_mb": peak_memory_mb()}))
"""


def _one_process(config: CampaignBenchConfig, how: str, target: Path) -> dict:
    """Build the graph in a fresh process (``whole`` or in ``ranges``); its wall and peak memory."""
    src = str(Path(__file__).resolve().parents[2])
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([src, os.environ.get("PYTHONPATH", "")])}
    args = [str(v) for v in (config.graph_points, config.graph_zones, config.graph_seed, how, target,
                             config.job_pairs)]
    proc = subprocess.run([sys.executable, "-c", _ONE_PROCESS, *args], capture_output=True, text=True,
                          env=env, check=True)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 22), b""):
            h.update(chunk)
    return h.hexdigest()


def measure_graph(config: CampaignBenchConfig, folder: Path) -> dict:
    """One large graph: in ranges on the cluster, in ranges in one process, whole in one process."""
    from ..bench.instances import random_scene
    from ..campaign.engine import distributed, local_cluster, ordered_map
    from ..graph.columnar import row_ranges, write_columnar
    from ..scene.load import scene_from_dict

    on_cluster = folder / "cluster.npz"
    client_class = distributed().Client
    with local_cluster(config.workers) as cluster, client_class(cluster) as client:
        client.wait_for_workers(config.workers)
        began = time.perf_counter()
        scene = scene_from_dict(random_scene(config.graph_points, config.graph_zones, config.graph_seed))
        load_s = time.perf_counter() - began
        client_ready = reset_peak_memory()
        ready = client.run(_warm_rows)
        cpu = client.run(_cpu_s)
        began = time.perf_counter()
        info = write_columnar(scene, on_cluster, job_pairs=config.job_pairs, run=ordered_map(client),
                              deterministic=True)
        cluster_s = time.perf_counter() - began
        cluster_cores = _cores(client, cpu, cluster_s)
        peaks = client.run(peak_memory_mb)
        client_peak = peak_memory_mb()
    del scene
    ranges = _one_process(config, "ranges", folder / "alone.npz")
    whole = _one_process(config, "whole", folder / "unused.npz")
    n = config.graph_points
    return {
        "points": n,
        "zones": config.graph_zones,
        "ordered_moves": n * (n - 1),
        "arcs": info.n_arcs,
        "density": info.density,
        "ranges": len(row_ranges(n, config.job_pairs)),
        "job_pairs": config.job_pairs,
        "file_mb": on_cluster.stat().st_size / 2**20,
        "scene_load_s": load_s,
        "cluster_s": cluster_s,
        "cluster_cores": cluster_cores,
        "worker_peak_mb": [peaks[w] for w in sorted(peaks)],
        "worker_ready_mb": [ready[w] for w in sorted(ready)],
        "client_scene_mb": client_ready,
        "client_peak_mb": client_peak,
        "ranges_one_process": ranges,
        "whole_one_process": whole,
        "speedup_over_ranges": ranges["wall_s"] / cluster_s,
        "same_file": _sha256(on_cluster) == _sha256(folder / "alone.npz"),
        "same_arcs": info.n_arcs == ranges["arcs"] == whole["arcs"],
    }


def bench_campaign(config: CampaignBenchConfig, graph: bool = True) -> dict:
    """Both measurements (the graph one unless ``graph`` is False), with the machine's load."""
    with tempfile.TemporaryDirectory(prefix="robtest-bench-campaign-") as tmp:
        figures = {"config": asdict(config), "load_before": os.getloadavg()}
        figures["tasks"] = measure_tasks(config, Path(tmp) / "tasks")
        if graph:
            (Path(tmp) / "graph").mkdir()
            figures["graph"] = measure_graph(config, Path(tmp) / "graph")
        figures["load_after"] = os.getloadavg()
    return figures


def report_markdown(figures: dict) -> str:
    """The figures as two Markdown tables."""
    c, t = figures["config"], figures["tasks"]
    load = ", ".join(f"{v:.1f}" for v in figures["load_before"]) + " before, " + \
        ", ".join(f"{v:.1f}" for v in figures["load_after"]) + " after"
    lines = [
        f"Load average (1, 5, 15 min): {load}.",
        "",
        f"| {t['tasks']} small cells ({min(c['points'])}-{max(c['points'])} points, {c['zones']} zones), "
        f"plan, {c['solver_workers']} CP-SAT thread(s) each | figure |",
        "|---|---|",
        f"| serial loop in one process | {t['serial_s']:.2f} s |",
        f"| campaign on {c['workers']} worker processes | {t['cluster_s']:.2f} s |",
        f"| speed-up, same run | {t['speedup']:.2f}x |",
        f"| cores used on average: serial / the {c['workers']} workers | {t['serial_cores']:.2f} / "
        f"{t['cluster_cores']:.2f} |",
        f"| CPU per task: serial loop / in a worker (dask's own work included) | "
        f"{t['serial_cpu_per_task_ms']:.1f} ms / {t['worker_cpu_per_task_ms']:.1f} ms |",
        f"| embedded cluster start | {t['cluster_start_s']:.2f} s |",
        f"| overhead per task (worker time outside the task) | {t['overhead_per_task_ms']:.1f} ms |",
        f"| time inside the tasks: serial / campaign | {t['serial_inside_s']:.2f} s / {t['cluster_inside_s']:.2f} s |",
        f"| results agreeing (status, cost, bound) | {t['agree']}/{t['tasks']} ({', '.join(t['statuses'])}) |",
    ]
    if "graph" in figures:
        g = figures["graph"]
        workers = ", ".join(f"{p:.0f}" for p in g["worker_peak_mb"])
        ready = ", ".join(f"{p:.0f}" for p in g["worker_ready_mb"])
        lines += [
            "",
            f"| graph of {g['points']:,} points, {g['zones']} zones: {g['ordered_moves']:,} ordered moves, "
            f"{g['arcs']:,} arcs | figure |",
            "|---|---|",
            f"| in {g['ranges']} row ranges as tasks on {c['workers']} workers | {g['cluster_s']:.1f} s |",
            f"| in row ranges in one process | {g['ranges_one_process']['wall_s']:.1f} s |",
            f"| whole (build_graph) in one process | {g['whole_one_process']['wall_s']:.1f} s |",
            f"| speed-up of the tasks over one process, same run | {g['speedup_over_ranges']:.2f}x |",
            f"| cores the {c['workers']} workers used on average | {g['cluster_cores']:.2f} |",
            f"| peak memory per worker during the build (in use before it) | {workers} MB ({ready} MB) |",
            f"| peak memory of the client, writing the file (holding the scene) | {g['client_peak_mb']:.0f} MB "
            f"({g['client_scene_mb']:.0f} MB) |",
            f"| peak memory, one process in ranges (holding the scene) | {g['ranges_one_process']['peak_mb']:.0f} MB "
            f"({g['ranges_one_process']['scene_mb']:.0f} MB) |",
            f"| peak memory, one process whole (holding the scene) | {g['whole_one_process']['peak_mb']:.0f} MB "
            f"({g['whole_one_process']['scene_mb']:.0f} MB) |",
            f"| columnar file | {g['file_mb']:.0f} MB, same bytes both ways: {g['same_file']} |",
        ]
    return "\n".join(lines) + "\n"
