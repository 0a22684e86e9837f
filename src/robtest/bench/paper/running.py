"""Running (or resuming) ``bench paper``: instances, graphs, timed searches, runs.json, the report.

Contract: :func:`run_paper` builds every instance the configuration asks
for, times its graph and each method's search, and saves ``runs.json``
after every search, so that an interrupted benchmark loses at most one
search and running it again in the same folder reuses every run already
there whose :meth:`~.record.SearchRun.key` matches (what other
configurations measured in that folder is kept too). The report's files are
computed from the runs alone.

Given a cluster (or a dask client), the runs not in ``runs.json`` become
campaign tasks (:mod:`robtest.campaign.paper`) run by the campaign engine
(:func:`robtest.campaign.engine.run_campaign`): each result is recorded at
once in the folder's ``campaign.sqlite``, a run that crashed or lost its
worker is retried and then recorded as failed, a rerun skips what the store
holds, and Ctrl-C leaves the store as it was after its last result.
``runs.json`` and the report are then written from the runs, as in the
serial loop, also after Ctrl-C (with the runs recorded so far).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ...errors import BenchConfigError
from ...io import json_text, write_outputs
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
from .measure import build_instance as _build_instance
from .measure import timed_search as _search
from .measure import warm_up
from .stats import fig7_rows, table1_rows
from .writing import paper_files

__all__ = ["PaperResult", "run_paper"]


@dataclass(frozen=True)
class PaperResult:
    """What :func:`run_paper` did: the runs used, how many were measured this time, the
    files written, and the runs recorded as failed on a cluster ``(label, error)``."""

    runs: tuple[Run, ...]
    new_runs: int
    files: tuple[Path, ...]
    failures: tuple[tuple[str, str], ...] = field(default=())


def run_paper(config: PaperConfig, out_dir: str | Path, on_step=None, *, cluster=None, client=None,
              retry_failed: bool = False, on_progress=None, on_cluster=None, force: bool = False) -> PaperResult:
    """Run (or resume) the paper's benchmark and write its tables and plot.

    Parameters
    ----------
    config : PaperConfig
    out_dir : str or Path
        Folder for ``runs.json`` and the files of :func:`.writing.paper_files`
        (and ``campaign.sqlite`` when runs go to a cluster).
    on_step : callable, optional
        ``on_step(done, total, label)`` before each step of the serial loop, for a progress bar.
    cluster : robtest.campaign.ClusterOptions, optional
        Run the runs not in ``runs.json`` as campaign tasks on this cluster
        (an embedded LocalCluster or an existing scheduler) instead of one after the other.
    client : distributed.Client, optional
        As ``cluster``, on this open client (left open).
    retry_failed : bool
        On a cluster: run again the runs the store holds as failed.
    on_progress : callable, optional
        On a cluster: called with each :class:`~robtest.campaign.engine.CampaignProgress`.
    on_cluster : callable, optional
        On a cluster: called with one line saying where the tasks run.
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
    CampaignError
        On a cluster: dask is not installed, the scheduler cannot be reached,
        or the folder's store is not one robtest wrote.
    KeyboardInterrupt
        After saving ``runs.json`` with every run measured so far.
    """
    unknown = [m for m in config.methods if m not in METHODS]
    if unknown:
        raise BenchConfigError(f"--methods: unknown {unknown[0]!r}; known: {', '.join(METHODS)}")
    out = Path(out_dir)
    runs_path = out / RUNS_FILE
    kept = {r.key(): r for r in load_runs(runs_path)}

    def save(runs: dict) -> None:
        # what other configurations measured in the same folder is kept too
        merged = {**kept, **runs}
        document = runs_document(config, merged.values(), environment())
        write_outputs({runs_path: json_text(document)}, known=[runs_path], force=force, folders=[out])

    failures: tuple = ()
    if cluster is None and client is None:
        runs, new = _measure_serially(config, kept, save, on_step)
    else:
        runs, new, failures = _measure_on_cluster(config, out, kept, save, cluster, client,
                                                  retry_failed, on_progress, on_cluster)
    if on_step:
        on_step(len(runs), len(runs), "tables")
    used = tuple(runs.values())
    figures = paper_figures()
    t1 = table1_rows(used, config, figures)
    f7 = fig7_rows(used, config, figures)
    files = paper_files(t1, f7, config, figures, environment())
    written = write_outputs({out / name: content for name, content in files.items()}, force=force,
                            folders=[out])
    return PaperResult(used, new, (runs_path, *written), failures)


def _wanted(config: PaperConfig) -> list[tuple[int, int, int]]:
    """``(size, run, seed)`` of every instance, in the order the runs are made and listed."""
    return [(size, k, instance_seed(size, k)) for size in config.sizes for k in range(config.runs)]


def _measure_serially(config: PaperConfig, kept: dict, save, on_step) -> tuple[dict, int]:
    """The runs of ``config`` one after the other in this process (those in ``kept`` reused)."""
    limit = config.time_limit_s
    wanted = _wanted(config)
    steps = len(wanted) * (1 + len(config.methods))
    # imports and first-call set-up must not count in the first timed run
    warm_up([METHODS[m] for m in config.methods], min(config.sizes))
    done = 0
    new = 0
    runs: dict[tuple, Run] = {}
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
                save(runs)  # after every search, so that an interrupted run loses at most one
            done += 1
        save(runs)
    return runs, new


def _measure_on_cluster(config: PaperConfig, out: Path, kept: dict, save, cluster, client,
                        retry_failed: bool, on_progress, on_cluster) -> tuple[dict, int, tuple]:
    """The runs of ``config`` not in ``kept`` as campaign tasks; every run, and the failed ones."""
    from ...campaign.engine import ClusterOptions, run_campaign
    from ...campaign.kinds import FAILED
    from ...campaign.spec import DEFAULT_RETRIES, Campaign
    from ...campaign.store import STORE_NAME, ResultStore
    from ...campaign.paper import paper_tasks, run_of

    tasks = paper_tasks(config, skip=kept)
    report = None
    measured: dict[tuple, Run] = {}
    failures = []
    try:
        if tasks:
            campaign = Campaign(name="bench paper", source=None, scenes=(), arms=(None,), runs=(),
                                results=out, retries=DEFAULT_RETRIES)
            report = run_campaign(campaign, cluster or ClusterOptions(), client=client,
                                  retry_failed=retry_failed, on_progress=on_progress, tasks=tasks,
                                  on_cluster=on_cluster)
    finally:
        # also after Ctrl-C: runs.json gets every run the store holds, as the serial loop's would
        path = out / STORE_NAME
        # opened for writing when it exists, so that closing it folds its log back into the file
        with ResultStore(path, read_only=not path.exists()) as store:
            records = store.records(t.key for t in tasks)
        for task in tasks:
            record = records.get(task.key)
            if record is None:
                continue
            if record.status == FAILED:
                failures.append((f"{task.label} {task.settings.method}", record.error or ""))
            else:
                run = run_of(record)
                measured[run.key()] = run
        if measured:
            save(measured)
    limit = config.time_limit_s
    runs: dict[tuple, Run] = {}
    for size, _k, seed in _wanted(config):
        for method, time_limit in [(GRAPH_METHOD, None)] + [(m, limit) for m in config.methods]:
            key = (size, seed, method, time_limit)
            if key in kept or key in measured:
                runs[key] = kept.get(key) or measured[key]
    return runs, report.done if report else 0, tuple(failures)
