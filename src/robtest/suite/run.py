"""A suite: scene -> graph -> several trajectories, with the time contract kept end to end.

Contract: :func:`suite_scene` returns within about the suite's time limit
(``suite.time_limit``, else ``search.time_limit``; the graph build
included) a :class:`~.result.Suite` whose every trajectory passed the
solver-agnostic validator (:func:`robtest.solve.validate.check_path`) with
``min_cost`` raised to the quality threshold, whose costs are recomputed in
float64 from the graph's own costs, and whose coverage figures are counted
from the paths (:mod:`.coverage`), never taken from a model. Each
trajectory is a result file of its own (:class:`robtest.plan.Plan`: status
``optimal`` when it costs the proved bound on any trajectory, else
``feasible``, with that bound), its program module named
``<program.module>_<k>``. Bad requests are refused before the graph is
built, located like the scene's own problems (:func:`check_suite_request`).
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from ..errors import PathError, SceneError, SolverError
from ..graph.model import Graph
from ..plan import Plan, _recheck_joints, _waypoints_of, check_request, path_cost
from ..scene.model import Scene, SearchSpec, SuiteSpec
from ..solve import SearchOptions
from ..solve.validate import check_path, cost_tolerance
from .bounds import cover_bound
from .coverage import Coverage, coverage_of
from .diversity import diversity
from .result import Added, CoverageFigures, Quality, Suite, UntilCovered
from .search import SuiteRequest, search_suite

__all__ = ["suite_scene", "check_suite_request", "suite_spec_with", "DEFAULT_TRAJECTORIES",
           "DEFAULT_MIN_QUALITY", "trajectory_module"]

#: Trajectories of a suite when neither a count nor ``until_covered`` is given.
DEFAULT_TRAJECTORIES = 3

#: Each trajectory's least cost, as a share of the best single one's, with K trajectories
#: (with ``until_covered`` the default is 0: every move, whatever it costs).
DEFAULT_MIN_QUALITY = 0.9

#: RAPID's longest identifier (a module name): ``<module>_<k>`` is cut to fit.
_MAX_MODULE = 32


def suite_spec_with(spec: SuiteSpec, trajectories=None, until_covered=None, **overrides) -> SuiteSpec:
    """``spec`` with the command line's values: a count replaces ``until_covered`` and the
    reverse; every other override that is not None applies.

    Examples
    --------
    >>> suite_spec_with(SuiteSpec(until_covered=1.0), trajectories=4).until_covered is None
    True
    """
    if trajectories is not None:
        spec = replace(spec, trajectories=trajectories, until_covered=None)
    if until_covered is not None:
        spec = replace(spec, trajectories=None, until_covered=until_covered)
    return replace(spec, **{k: v for k, v in overrides.items() if v is not None})


def trajectory_module(module: str, index: int) -> str:
    """``<module>_<index>``, cut to RAPID's 32 characters.

    Examples
    --------
    >>> trajectory_module("robtest_trajectory", 3), len(trajectory_module("m" * 32, 12))
    ('robtest_trajectory_3', 32)
    """
    suffix = f"_{index}"
    return module[: _MAX_MODULE - len(suffix)] + suffix


def check_suite_request(scene: Scene, spec: SuiteSpec, search: SearchSpec | None = None,
                        targets=()) -> None:
    """Every check of a suite request that needs no graph, located like the scene's problems.

    :func:`robtest.plan.check_request` first (the search settings, the
    programs of ``targets``), then the suite's own: ``cover: zones`` needs
    zones.

    Raises
    ------
    SceneError
        Every problem found.
    """
    from ..scene.fields import Problems

    check_request(scene, search, targets)
    problems = Problems(file=scene.source, lines=scene.lines)
    if spec.cover == "zones" and not scene.zones:
        where = ("suite", "cover") if scene.suite.cover == "zones" else ()
        text = "zones needs zones in the scene, and it has none (cover moves or points instead)"
        if where:
            problems.add(where, text)
        else:
            problems.items.append(f"--cover {text}")
    problems.raise_if_any()


def suite_scene(
    scene: Scene,
    spec: SuiteSpec | None = None,
    search: SearchSpec | None = None,
    deterministic: bool = False,
    workers: int | None = None,
    on_progress=None,
    graph: Graph | None = None,
    exact: bool = True,
) -> tuple[Suite, Graph]:
    """Build the graph of ``scene`` and choose the suite's trajectories within the time contract.

    Parameters
    ----------
    scene : Scene
    spec : SuiteSpec, optional
        Replaces ``scene.suite`` (see :func:`suite_spec_with`).
    search : SearchSpec, optional
        Replaces ``scene.search`` (the trajectories' constraints).
    deterministic : bool
        Same input, same suite (work budgets instead of the clock).
    workers : int, optional
        CP-SAT threads.
    on_progress : callable, optional
        Receives a :class:`robtest.solve.Progress` (covered weight, bound).
    graph : Graph, optional
        An already built graph of ``scene``.
    exact : bool
        Allow the CP-SAT coverage models (the K-trajectory model on small
        instances, the one-trajectory model on each subproblem).

    Returns
    -------
    (Suite, Graph)

    Raises
    ------
    SceneError
        The request fails :func:`check_suite_request`.
    SuiteError
        ``cover: zones`` and no reachable move passes near a zone.
    SolverError
        A trajectory fails the validator (a bug of robtest's search).

    Examples
    --------
    >>> from importlib.resources import files
    >>> from robtest.scene.load import load_scene
    >>> scene = load_scene(files("robtest") / "examples" / "fig3.yaml")
    >>> suite, _ = suite_scene(scene, SuiteSpec(trajectories=2, time_limit_s=5), deterministic=True)
    >>> len(suite.trajectories), suite.coverage.moves <= suite.coverage.bound
    (2, True)
    """
    from ..graph.build import build_graph

    t0 = time.perf_counter()
    spec = spec or scene.suite
    search = search or scene.search
    check_suite_request(scene, spec, search)
    limit = spec.time_limit_s if spec.time_limit_s is not None else search.time_limit_s
    until = spec.until_covered
    count = None if until is not None else (spec.trajectories or DEFAULT_TRAJECTORIES)
    quality = spec.min_quality if spec.min_quality is not None else (
        0.0 if until is not None else DEFAULT_MIN_QUALITY)
    if graph is None:
        graph = build_graph(scene)
    cover = coverage_of(spec.cover, graph, scene, spec.near_mm)
    reach_s = time.perf_counter() - t0

    names = graph.point_names
    options = SearchOptions(
        start=None if search.start is None else names.index(search.start),
        end=None if search.end is None else names.index(search.end),
        min_cost=search.min_cost,
        max_visits=search.max_visits,
    )
    left = limit if deterministic else max(0.05, limit - (time.perf_counter() - t0))
    request = SuiteRequest(trajectories=count, until_covered=until, min_quality=quality,
                           time_limit_s=left, deterministic=deterministic, workers=workers,
                           exact=exact, subproblem_model=exact)
    t1 = time.perf_counter()
    found = search_suite(graph, cover, options, request, on_progress)
    solve_s = time.perf_counter() - t1

    reference = found.reference
    threshold = reference.threshold
    checked = replace(options, min_cost=threshold)
    costs = []
    for k, path in enumerate(found.paths):
        try:
            costs.append(check_path(graph, path, checked))
        except PathError as exc:
            raise SolverError(f"trajectory {k + 1} of the suite is broken: {exc}") from exc

    solution = reference.solution
    single_bound = solution.bound if solution is not None and solution.bound is not None else None
    if single_bound is None:
        from ..solve.lpbound import simple_bound  # OR-Tools: loaded only when a search runs
        from ..solve.problem import search_problem

        single_bound = simple_bound(search_problem(graph, options))
    plan_search = replace(search, min_cost=threshold, time_limit_s=limit)
    plans = tuple(
        _trajectory_plan(scene, graph, path, k + 1, single_bound, plan_search, reach_s, solve_s,
                         time.perf_counter() - t0)
        for k, path in enumerate(found.paths)
    )
    figures, added = _coverage_figures(graph, scene, cover, found, options, single_bound)
    polylines = [np.array([w.at for w in plan.waypoints]) for plan in plans]
    moves_cover = cover if cover.kind in ("moves", "directed-moves") else coverage_of("moves", graph)
    masks = np.array([moves_cover.mask_of(p) for p in found.paths], dtype=bool).reshape(
        len(found.paths), moves_cover.size)
    until_figures = None
    if until is not None:
        covered_share = figures.items / figures.items_reachable if figures.items_reachable else 1.0
        until_figures = UntilCovered(until, len(plans), found.lower_bound, covered_share,
                                     covered_share >= until - 1e-12)
    suite = Suite(
        scene=scene.name,
        status=found.status,
        trajectories=plans,
        coverage=figures,
        added=tuple(replace(a, quality=None if reference.value is None else
                            a.cost / reference.value if reference.value > 0 else 1.0) for a in added),
        quality=Quality(
            min_quality=quality,
            reference=reference.kind,
            value=reference.value,
            threshold=threshold,
            best_status=None if solution is None else solution.status,
            best_cost=None if solution is None or solution.cost is None else
            path_cost(graph.cost, solution.path),
            best_bound=None if solution is None else solution.bound,
        ),
        diversity=diversity(masks, polylines),
        settings=replace(spec, trajectories=count, min_quality=quality, time_limit_s=limit),
        search=search,
        until_covered=until_figures,
        stopped=found.stopped,
        method=_method(found),
        graph_points=graph.n_points,
        graph_arcs=graph.n_arcs,
        graph_density=graph.density,
        reach_s=reach_s,
        solve_s=solve_s,
        total_s=time.perf_counter() - t0,
        stats=found.stats,
    )
    return suite, graph


def _method(found) -> str:
    """What chose the trajectories, in a few words."""
    stats = found.stats
    if stats.get("exact_status") is not None:
        return f"greedy, re-optimised, exact model ({stats['exact_status']})"
    if "rounds" in stats:
        return "greedy, re-optimised one at a time"
    return "greedy until covered"


def _trajectory_plan(scene: Scene, graph: Graph, path, index: int, bound: float, search: SearchSpec,
                     reach_s: float, solve_s: float, total_s: float) -> Plan:
    """One trajectory as a result file (its own program module)."""
    nodes = list(path)
    cost = path_cost(graph.cost, nodes)
    bound = max(bound, cost)
    status = "optimal" if bound - cost <= cost_tolerance(len(nodes) - 1) else "feasible"
    points = [graph.group(i) for i in nodes]
    names = graph.point_names
    # the waypoints and the arm's re-check of the joint path are plan's own
    waypoints = _waypoints_of(scene, graph, nodes, points)
    if scene.arm is not None and waypoints:
        _recheck_joints(scene, waypoints)
    return Plan(
        scene=scene.name,
        status=status,
        cost=cost,
        bound=bound,
        path=tuple(names[p] for p in points),
        waypoints=tuple(waypoints),
        program=replace(scene.program, module=trajectory_module(scene.program.module, index)),
        search=search,
        check=scene.check,
        solver="suite",
        graph_points=graph.n_points,
        graph_arcs=graph.n_arcs,
        graph_density=graph.density,
        reach_s=reach_s,
        solve_s=solve_s,
        total_s=total_s,
        arm=None if scene.arm is None else scene.arm.arm.name,
        arm_setup=scene.arm,
    )


def _coverage_figures(graph: Graph, scene: Scene, cover: Coverage, found, options: SearchOptions,
                      single_bound: float) -> tuple[CoverageFigures, list[Added]]:
    """What the suite covers, counted from its paths, and what each trajectory adds."""
    from ..solve.problem import search_problem

    problem = search_problem(graph, options)
    moves = cover if cover.kind in ("moves", "directed-moves") else coverage_of("moves", graph)
    # K trajectories asked: the bound on what K cover (the search's, the exact model's
    # included); until covered: on what this many cover
    count = found.trajectories or max(len(found.paths), 1)
    moves_bound = cover_bound(moves, problem, count, single_bound)
    items_bound = found.bound if found.trajectories else cover_bound(cover, problem, count, single_bound)
    covered = np.zeros(cover.size, dtype=bool)
    covered_moves = np.zeros(moves.size, dtype=bool)
    added = []
    for path in found.paths:
        mask, moves_mask = cover.mask_of(path), moves.mask_of(path)
        added.append(Added(int((mask & ~covered).sum()), cover.weight(mask & ~covered),
                           int((moves_mask & ~covered_moves).sum()), problem.path_cost(path), None))
        covered |= mask
        covered_moves |= moves_mask
    zones = {}
    if cover.kind == "zones":
        zones = {name: (int(covered[items].sum()), len(items)) for name, items in cover.near.items()}
    figures = CoverageFigures(
        cover=cover.kind,
        moves=int(covered_moves.sum()),
        reachable=moves.size,
        bound=moves_bound.items,
        bound_by=moves_bound.items_by,
        items=int(covered.sum()),
        items_reachable=cover.size,
        items_bound=items_bound.items,
        weight=cover.weight(covered),
        weight_reachable=cover.total,
        weight_bound=items_bound.weight,
        weight_bound_by=items_bound.weight_by,
        zones=zones,
    )
    return figures, added
