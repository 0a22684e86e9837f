"""``robtest bench suite``: test suites on the paper's kind of instance.

Contract: two measurements on :func:`robtest.bench.instances.paper_scene`
cells (points uniform in a sphere around the robot's cylinder, distance
costs, free ends), every trajectory checked by the solver-agnostic
validator and every figure recomputed here from the paths:

- **K trajectories**: ``points`` points, K = ``k``, ``time_limit_s`` for
  the suite's search (the graph built before). Coverage is the segments
  covered as a share of what K loop-free paths can cover at most, K (n - 1),
  and each path's cost as a share of the optimum, proved by a separate
  CP-SAT run (or of its bound when not proved). Methods: ``ours``
  (:func:`robtest.suite.search.search_suite`, every lever), ``greedy``
  (the greedy steps alone: no re-optimisation, no CP-SAT coverage model)
  and ``repeat``, the baseline: ``robtest plan`` run K times with seeds
  1..K, each with a K-th of the time, which is what a suite is without
  robtest suite. Ratios are against ``repeat``, measured in the same run.
- **Until covered**: ``cover_points`` points, every reachable segment
  covered within ``cover_time_limit_s``: the count against its proved lower
  bound (:func:`robtest.suite.bounds.count_lower_bound`).

Timings on a shared machine are noisy; the load average is recorded before
and after.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass

import numpy as np

__all__ = ["SuiteBenchConfig", "QUICK", "measure", "report", "COVERAGE_TARGET", "QUALITY_TARGET",
           "COUNT_TARGET"]

#: The issue's targets: covered share of K (n - 1), each path's share of the optimum, count / lower bound.
COVERAGE_TARGET = 0.95
QUALITY_TARGET = 0.90
COUNT_TARGET = 1.10


@dataclass(frozen=True)
class SuiteBenchConfig:
    """Sizes, K, time limits and the seed of the two measurements."""

    points: int = 100
    k: int = 5
    time_limit_s: float = 30.0
    cover_points: int = 300
    cover_time_limit_s: float = 300.0
    seed: int = 1
    optimum_time_limit_s: float = 60.0


#: ``--quick``: about a minute and a half.
QUICK = SuiteBenchConfig(points=50, k=5, time_limit_s=10.0, cover_points=100, cover_time_limit_s=30.0,
                         optimum_time_limit_s=20.0)


def _graph(points: int, seed: int):
    from ..graph.build import build_graph
    from ..scene.load import scene_from_dict
    from .instances import paper_scene

    return build_graph(scene_from_dict(paper_scene(points, seed), source=f"paper-{points}-{seed}"))


def _figures(graph, cover, paths, k: int, optimum: float, wall_s: float) -> dict:
    """Coverage and quality of ``paths``, recomputed and validated."""
    from ..solve import SearchOptions
    from ..solve.validate import check_path

    costs = [check_path(graph, p, SearchOptions()) for p in paths]
    covered = np.zeros(cover.size, dtype=bool)
    for p in paths:
        covered |= cover.mask_of(p)
    most = k * (graph.n_points - 1)
    return {
        "trajectories": len(paths),
        "covered": int(covered.sum()),
        "coverage": round(int(covered.sum()) / most, 6),
        "qualities": [round(c / optimum, 6) for c in costs],
        "min_quality": round(min(costs) / optimum, 6) if costs else None,
        "moves": [len(p) - 1 for p in paths],
        "wall_s": round(wall_s, 3),
    }


def _k_case(config: SuiteBenchConfig) -> dict:
    from ..solve import SearchOptions
    from ..solve.cpsat import solve_cpsat
    from ..suite.coverage import coverage_of
    from ..suite.search import SuiteRequest, search_suite

    graph = _graph(config.points, config.seed)
    cover = coverage_of("moves", graph)
    began = time.perf_counter()
    best = solve_cpsat(graph, SearchOptions(time_limit_s=config.optimum_time_limit_s))
    optimum_s = time.perf_counter() - began
    optimum = best.cost if best.status == "optimal" else best.bound
    out = {"points": graph.n_points, "arcs": graph.n_arcs, "density": round(graph.density, 4),
           "k": config.k, "time_limit_s": config.time_limit_s, "reachable": cover.size,
           "most": config.k * (graph.n_points - 1),
           "optimum": {"status": best.status, "cost": best.cost, "bound": best.bound,
                       "wall_s": round(optimum_s, 3)}, "methods": {}}
    levers = {"ours": SuiteRequest(trajectories=config.k, time_limit_s=config.time_limit_s),
              "greedy": SuiteRequest(trajectories=config.k, time_limit_s=config.time_limit_s,
                                     exact=False, subproblem_model=False, improve=False)}
    for name, request in levers.items():
        began = time.perf_counter()
        found = search_suite(graph, cover, SearchOptions(), request)
        figures = _figures(graph, cover, found.paths, config.k, optimum, time.perf_counter() - began)
        figures.update(status=found.status, bound=found.bound.items, reference=found.reference.kind)
        out["methods"][name] = figures
    began = time.perf_counter()
    paths = []
    for seed in range(1, config.k + 1):
        options = SearchOptions(time_limit_s=config.time_limit_s / config.k, seed=seed)
        paths.append(solve_cpsat(graph, options).path)
    out["methods"]["repeat"] = _figures(graph, cover, paths, config.k, optimum, time.perf_counter() - began)
    base = out["methods"]["repeat"]["covered"]
    for figures in out["methods"].values():
        figures["ratio_to_repeat"] = round(figures["covered"] / base, 3) if base else None
    return out


def _until_case(config: SuiteBenchConfig) -> dict:
    from ..solve import SearchOptions
    from ..suite.coverage import coverage_of
    from ..suite.search import SuiteRequest, search_suite

    graph = _graph(config.cover_points, config.seed)
    cover = coverage_of("moves", graph)
    request = SuiteRequest(trajectories=None, until_covered=1.0, min_quality=0.0,
                           time_limit_s=config.cover_time_limit_s)
    began = time.perf_counter()
    found = search_suite(graph, cover, SearchOptions(), request)
    wall_s = time.perf_counter() - began
    figures = _figures(graph, cover, found.paths, max(len(found.paths), 1), 1.0, wall_s)
    lower = found.lower_bound
    return {
        "points": graph.n_points, "arcs": graph.n_arcs, "density": round(graph.density, 4),
        "time_limit_s": config.cover_time_limit_s, "reachable": cover.size,
        "count": len(found.paths), "lower_bound": lower,
        "ratio": round(len(found.paths) / lower, 4) if lower else None,
        "covered": figures["covered"], "covered_share": round(figures["covered"] / cover.size, 6),
        "status": found.status, "stopped": found.stopped, "wall_s": round(wall_s, 3),
        "dropped": found.stats.get("dropped", 0),
    }


def measure(config: SuiteBenchConfig = SuiteBenchConfig()) -> dict:
    """Both measurements, with the machine and its load before and after."""
    from .machine import environment

    load_before = os.getloadavg()
    k_case = _k_case(config)
    until = _until_case(config)
    return {
        "robtest": 1,
        "config": {"points": config.points, "k": config.k, "time_limit_s": config.time_limit_s,
                   "cover_points": config.cover_points, "cover_time_limit_s": config.cover_time_limit_s,
                   "seed": config.seed},
        "machine": {**environment(), "load_before": [round(v, 2) for v in load_before],
                    "load_after": [round(v, 2) for v in os.getloadavg()]},
        "k_trajectories": k_case,
        "until_covered": until,
    }


def report(f: dict) -> str:
    """The figures as a few readable lines, with the targets."""
    k = f["k_trajectories"]
    u = f["until_covered"]
    opt = k["optimum"]
    lines = [
        f"robtest bench suite: {k['points']} points ({k['arcs']} arcs, density {k['density']}), "
        f"K = {k['k']}, {k['time_limit_s']:g} s; optimum {opt['status']} {opt['cost']:.1f} "
        f"(bound {opt['bound']:.1f}, {opt['wall_s']:.1f} s)",
        f"  {'method':<8} {'covered':>8} {'of K(n-1)':>10} {'least quality':>14} {'time':>8} "
        f"{'vs repeat':>10}",
    ]
    for name, m in k["methods"].items():
        quality = f"{m['min_quality']:.2%}" if m["min_quality"] is not None else "-"
        lines.append(f"  {name:<8} {m['covered']:>8} {m['coverage']:>10.2%} {quality:>14} "
                     f"{m['wall_s']:>7.1f}s {m['ratio_to_repeat']:>9.2f}x")
    ours = k["methods"]["ours"]
    ok = ours["coverage"] >= COVERAGE_TARGET and (ours["min_quality"] or 0) >= QUALITY_TARGET
    lines.append(f"  target: coverage >= {COVERAGE_TARGET:.0%} of K(n-1), each path >= "
                 f"{QUALITY_TARGET:.0%} of the optimum: {'met' if ok else 'NOT met'}")
    ratio = f"{u['ratio']:.3f}" if u["ratio"] is not None else "-"
    lines += [
        f"until covered: {u['points']} points ({u['reachable']} segments), {u['time_limit_s']:g} s: "
        f"{u['count']} trajectories, lower bound {u['lower_bound']}, ratio {ratio}; covered "
        f"{u['covered_share']:.2%} in {u['wall_s']:.1f} s ({u['status']}"
        + (f", stopped: {u['stopped']}" if u["stopped"] else "") + ")",
        f"  target: count within {COUNT_TARGET - 1:.0%} of the lower bound: "
        + ("met" if u["ratio"] is not None and u["ratio"] <= COUNT_TARGET and u["covered_share"] >= 1
           else "NOT met"),
        f"  load average {', '.join(f'{v:.2f}' for v in f['machine']['load_before'])} before, "
        f"{', '.join(f'{v:.2f}' for v in f['machine']['load_after'])} after; "
        f"{f['machine']['cores']} cores (timings on a shared machine: compare within one run)",
    ]
    return "\n".join(lines)
