"""Running (or resuming) ``bench paper``: instances, graphs, timed searches, runs.json, the report.

Contract: :func:`run_paper` builds every instance the configuration asks
for, times its graph and each method's search, and saves ``runs.json``
after every search, so that an interrupted benchmark loses at most one
search and running it again in the same folder reuses every run already
there whose :meth:`~.record.SearchRun.key` matches (what other
configurations measured in that folder is kept too). The report's files are
computed from the runs alone.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

from ...errors import BenchConfigError
from ...io import json_text, write_outputs
from ...solve import SearchOptions, get_solver
from ..machine import environment
from .record import (
    GRAPH_METHOD,
    METHODS,
    RUNS_FILE,
    GraphRun,
    PaperConfig,
    Run,
    SearchRun,
    instance_seed,
    load_runs,
    paper_figures,
    runs_document,
)
from .stats import fig7_rows, table1_rows
from .writing import paper_files

__all__ = ["PaperResult", "run_paper"]


@dataclass(frozen=True)
class PaperResult:
    """What :func:`run_paper` did: the runs used and the files written."""

    runs: tuple[Run, ...]
    new_runs: int
    files: tuple[Path, ...]


def _build_instance(size: int, seed: int):
    from ...graph.build import build_graph
    from ...scene.load import scene_from_dict
    from ..instances import paper_scene

    scene = scene_from_dict(paper_scene(size, seed), source=f"paper-{size}-{seed}")
    began = time.perf_counter()
    graph = build_graph(scene)
    return graph, time.perf_counter() - began


def _search(graph, solver: str, time_limit_s: float) -> dict:
    """One timed search with its record of improvements."""
    trace: list[tuple[float, float]] = []

    def record(progress):
        if progress.cost is not None and (not trace or progress.cost > trace[-1][1]):
            trace.append((round(progress.elapsed_s, 6), float(progress.cost)))

    options = SearchOptions(time_limit_s=time_limit_s, on_progress=record)
    began = time.perf_counter()
    solution = get_solver(solver)(graph, options)
    elapsed = time.perf_counter() - began
    if solution.cost is not None and (not trace or solution.cost > trace[-1][1]):
        trace.append((round(elapsed, 6), float(solution.cost)))
    return {
        "status": solution.status,
        "cost": solution.cost,
        "bound": solution.bound,
        "time_s": round(elapsed, 6),
        "trace": tuple(trace),
        "stats": {
            k: v for k, v in solution.stats.items()
            if isinstance(v, (bool, int, str)) or (isinstance(v, float) and math.isfinite(v))
        },
    }


def run_paper(config: PaperConfig, out_dir: str | Path, on_step=None, force: bool = False) -> PaperResult:
    """Run (or resume) the paper's benchmark and write its tables and plot.

    Parameters
    ----------
    config : PaperConfig
    out_dir : str or Path
        Folder for ``runs.json`` and the files of :func:`.writing.paper_files`.
    on_step : callable, optional
        ``on_step(done, total, label)`` before each step, for a progress bar.
    force : bool
        Replace report files in ``out_dir`` that robtest did not write.

    Returns
    -------
    PaperResult

    Raises
    ------
    BenchConfigError
        A method is unknown.
    OutputError
        ``runs.json`` in ``out_dir`` is not one this command wrote, or a file
        cannot be written.
    """
    unknown = [m for m in config.methods if m not in METHODS]
    if unknown:
        raise BenchConfigError(f"--methods: unknown {unknown[0]!r}; known: {', '.join(METHODS)}")
    out = Path(out_dir)
    runs_path = out / RUNS_FILE
    kept = {r.key(): r for r in load_runs(runs_path)}
    limit = config.time_limit_s
    wanted = [(size, k, instance_seed(size, k)) for size in config.sizes for k in range(config.runs)]
    steps = len(wanted) * (1 + len(config.methods))
    # imports and first-call set-up must not count in the first timed run
    for method in config.methods:
        get_solver(METHODS[method])
    _build_instance(min(config.sizes), 0)
    done = 0
    new = 0
    runs: dict[tuple, Run] = {}

    def save():
        # after every search, so that an interrupted run loses at most one;
        # what other configurations measured in the same folder is kept too
        merged = {**kept, **runs}
        document = runs_document(config, merged.values(), environment())
        # the runs file was read and recognised above (load_runs refuses any other)
        write_outputs({runs_path: json_text(document)}, known=[runs_path], force=force, folders=[out])

    for size, k, seed in wanted:
        graph_key = (size, seed, GRAPH_METHOD, None)
        keys = {m: (size, seed, m, limit) for m in config.methods}
        todo = [m for m, key in keys.items() if key not in kept]
        graph = None
        if graph_key in kept:
            runs[graph_key] = kept[graph_key]
        if todo or graph_key not in kept:
            if on_step:
                on_step(done, steps, f"{size} points, run {k}: graph")
            graph, graph_s = _build_instance(size, seed)
            if graph_key not in kept:
                runs[graph_key] = GraphRun(size=size, run=k, seed=seed, time_s=round(graph_s, 6),
                                           density=round(graph.density, 6), points=graph.n,
                                           arcs=graph.n_arcs)
                new += 1
        done += 1
        for method, key in keys.items():
            if key in kept:
                runs[key] = kept[key]
            else:
                if on_step:
                    on_step(done, steps, f"{size} points, run {k}: {method}")
                measured = _search(graph, METHODS[method], limit)
                runs[key] = SearchRun(size=size, run=k, seed=seed, method=method,
                                      solver=METHODS[method], time_limit_s=limit, **measured)
                new += 1
                save()
            done += 1
        save()
    if on_step:
        on_step(done, steps, "tables")
    used = tuple(runs.values())
    figures = paper_figures()
    t1 = table1_rows(used, config, figures)
    f7 = fig7_rows(used, config, figures)
    files = paper_files(t1, f7, config, figures, environment())
    written = write_outputs({out / name: content for name, content in files.items()}, force=force,
                            folders=[out])
    return PaperResult(used, new, (runs_path, *written))
