"""``robtest bench paper``'s runs as campaign tasks, so that the engine runs them on a cluster.

Contract: :func:`paper_tasks` turns every run a configuration asks for (one
graph per instance, one search per instance and method), except those
already measured, into a :class:`~robtest.campaign.tasks.Task` keyed the way
a campaign keys its runs: the instance's content hash, the run kind
``paper-<method>``, the hash of :class:`PaperRunSettings` and the robtest
version. A worker runs it with :data:`PAPER`, which measures exactly what
the serial loop measures (:mod:`robtest.bench.paper.measure`) and hands the run back as the
entry of runs.json it makes (``figures["run"]`` of its outcome, so of its
row in the store); :func:`run_of` reads it back.
"""

from __future__ import annotations

import functools
import hashlib
from dataclasses import dataclass

from .. import __version__
from ..bench.paper.measure import instance_scene, timed_graph, timed_search, warm_up
from ..bench.paper.record import (
    GRAPH_METHOD,
    METHODS,
    GraphRun,
    PaperConfig,
    Run,
    SearchRun,
    instance_seed,
    run_from_dict,
)
from .kinds import BUILT, Outcome, RunKind
from .tasks import Task, content_hash, settings_json, task_key

__all__ = ["PaperRunSettings", "PAPER", "RUNNER", "paper_tasks", "execute", "run_of"]

#: ``"module:attribute"`` of the run kind the tasks carry (a test may swap in its own).
RUNNER = "robtest.campaign.paper:PAPER"


@dataclass(frozen=True)
class PaperRunSettings:
    """One run of ``bench paper``: instance ``run`` at ``size`` points (its ``seed``), and
    ``method`` (``ccbg`` for its graph) with its ``solver`` and
    ``time_limit_s`` (None for a graph)."""

    size: int
    run: int
    seed: int
    method: str
    solver: str | None = None
    time_limit_s: float | None = None


def paper_tasks(config: PaperConfig, skip=frozenset()) -> list[Task]:
    """The tasks of ``config``'s runs whose :meth:`~robtest.bench.paper.record.SearchRun.key` is not in ``skip``.

    In the serial loop's order: for each size and run, the graph, then each method.
    """
    tasks = []
    limit = config.time_limit_s
    for size in config.sizes:
        for k in range(config.runs):
            seed = instance_seed(size, k)
            wanted = [PaperRunSettings(size, k, seed, GRAPH_METHOD)] + [
                PaperRunSettings(size, k, seed, m, METHODS[m], limit) for m in config.methods]
            todo = [s for s in wanted if (size, seed, s.method, s.time_limit_s) not in skip]
            if not todo:
                continue  # the instance is not even drawn
            scene = instance_scene(size, seed)
            scene_hash = content_hash(scene)
            label = f"paper-{size}-{seed}"
            for settings in todo:
                text = settings_json(settings)
                settings_hash = hashlib.sha256(text.encode()).hexdigest()
                kind = f"paper-{settings.method}"
                tasks.append(Task(
                    key=task_key(scene_hash, None, kind, settings_hash),
                    label=label,
                    scene_name=scene.name,
                    source=label,
                    arm=None,
                    kind=kind,
                    runner=RUNNER,
                    settings=settings,
                    settings_json=text,
                    scene_hash=scene_hash,
                    settings_hash=settings_hash,
                    version=__version__,
                    scene=scene,
                ))
    return tasks


@functools.cache
def _warm_up_this_process() -> None:
    """The imports and first-call set-up, once per worker process, before its first timed run."""
    warm_up(sorted(set(METHODS.values())), min(PaperConfig().sizes))


def execute(scene, settings: PaperRunSettings) -> Outcome:
    """Measure one run in a worker, as the serial loop does; the run is ``figures["run"]``."""
    _warm_up_this_process()
    graph, graph_s = timed_graph(scene)
    if settings.method == GRAPH_METHOD:
        run = GraphRun(size=settings.size, run=settings.run, seed=settings.seed, time_s=round(graph_s, 6),
                       density=round(graph.density, 6), points=graph.n, arcs=graph.n_arcs)
        return Outcome(status=BUILT, time_s=run.time_s, figures={"run": run.to_dict()})
    measured = timed_search(graph, settings.solver, settings.time_limit_s)
    run = SearchRun(size=settings.size, run=settings.run, seed=settings.seed, method=settings.method,
                    solver=settings.solver, time_limit_s=settings.time_limit_s, **measured)
    return Outcome(status=run.status, cost=run.cost, bound=run.bound, time_s=run.time_s,
                   figures={"run": run.to_dict()})


def _not_in_campaign_files(f):
    f.report("is made by robtest bench paper, not written in a campaign file")


#: The run kind of every ``bench paper`` task (not a ``run:`` name of campaign files).
PAPER = RunKind("paper", _not_in_campaign_files, execute)


def run_of(record) -> Run:
    """The run a store row of a ``bench paper`` task holds."""
    return run_from_dict(record.figures["run"])
