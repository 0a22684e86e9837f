"""What one ``bench paper`` run measures: an instance's graph build, or one method's timed search.

Contract: plain functions of their arguments, used by the serial loop
(:mod:`.running`) and by the tasks a cluster runs (:mod:`.tasks`) alike, so
that both measure the same thing: the graph's build time excludes reading
the scene, a search's time is the solver call alone, and :func:`warm_up`
pays the imports and first-call set-up before anything is timed.
"""

from __future__ import annotations

import math
import time

from ...solve import SearchOptions, get_solver

__all__ = ["instance_scene", "timed_graph", "build_instance", "timed_search", "warm_up"]


def instance_scene(size: int, seed: int):
    """The paper's instance of ``size`` points drawn with ``seed`` (a validated Scene)."""
    from ...scene.load import scene_from_dict
    from ..instances import paper_scene

    return scene_from_dict(paper_scene(size, seed), source=f"paper-{size}-{seed}")


def timed_graph(scene):
    """``(graph, seconds)``: ``scene``'s graph and the time its build took."""
    from ...graph.build import build_graph

    began = time.perf_counter()
    graph = build_graph(scene)
    return graph, time.perf_counter() - began


def build_instance(size: int, seed: int):
    """``(graph, seconds)`` of the instance ``(size, seed)``."""
    return timed_graph(instance_scene(size, seed))


def timed_search(graph, solver: str, time_limit_s: float) -> dict:
    """One timed search with its record of improvements (the fields of a SearchRun it measures)."""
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


def warm_up(solvers, size: int) -> None:
    """Import ``solvers`` and build one graph of ``size`` points, so that no timed run pays for it."""
    for solver in solvers:
        get_solver(solver)
    build_instance(size, 0)
