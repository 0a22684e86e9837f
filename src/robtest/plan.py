"""A plan: scene -> graph -> search, with the time contract kept end to end.

Contract: :func:`plan_scene` returns within about ``time_limit_s`` of being
called (graph building included: when the graph alone needs longer, the
build stops at the time limit and the plan has status ``unknown``, no
graph, and in ``stats`` how long the graph would need); the cost in the result is recomputed in
floating point from the scene's own costs along the path, never taken from a
solver's scaled integers. A start equal to the end asks for a closed loop:
the trajectory leaves the point and comes back to it, passing through it
nowhere else (every other point at most ``max_visits`` times, no move twice);
every solver and the validator know loops. :class:`Plan` is the result file of the contract
(``robtest plan --json``) and reads back with :func:`read_plan` (or
:func:`plan_from_dict` for parsed data), validated like a scene: every
problem is reported at once, located as ``file:line: field: message``, so
that the result file alone is enough to emit, simulate or check.

With an arm (``scene.arm``) the graph's nodes are the points'
configurations (:mod:`robtest.graph.arm`); the search visits points, each
in one of its nodes; each waypoint carries its node's joints and confdata,
the plan the arm's name and its whole set-up (``arm_setup``: the arm, or its
parameters when inline, base, tool, margins). Before a plan is returned, its
joint path is decided again with the arm alone (:func:`robtest.arm.path.check_joint_path`),
and its cost is the sum of the arcs' costs in float64 (the arm's costs are
the graph's; the points' costs the scene's).
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from .arm.model import ArmSetup
from .errors import BuildStopped, JointPathError, PathError, PlanFileError, SceneError, SolutionError, SolverError
from .graph.model import Graph
from .io import rounded
from .limits import PLAN_PAIR_BYTES, require_memory
from .scene.fields import Field, Problems, describe
from .scene.limits import MAX_LENGTH_MM
from .scene.model import CheckSpec, ProgramSpec, Scene, SearchSpec
from .scene.sections import parse_check, parse_program, parse_search, program_to_dict
from .scene.yamlsource import parse_document
from .solve import STATUSES, SearchOptions, get_solver
from .solve.validate import check_solution

__all__ = [
    "Plan",
    "Waypoint",
    "plan_scene",
    "plan_from_dict",
    "read_plan",
    "search_spec_with",
    "check_request",
    "RESULT_FORMAT",
]

#: The ``robtest:`` version of the result file this module writes and reads.
RESULT_FORMAT = 1


@dataclass(frozen=True)
class Waypoint:
    """A point of the trajectory: ``at`` mm, ``orientation`` (w, x, y, z) or None.

    With an arm, ``joints`` are its six axis angles there (degrees, the
    controller's, winding included) and ``config`` ABB's confdata
    ``(cf1, cf4, cf6, cfx)`` of that configuration; None without an arm.
    """

    name: str
    at: tuple[float, float, float]
    orientation: tuple[float, float, float, float] | None = None
    joints: tuple[float, ...] | None = None
    config: tuple[int, int, int, int] | None = None


@dataclass(frozen=True)
class Plan:
    """The answer to one ``robtest plan``: the result file's content."""

    scene: str
    status: str
    cost: float | None
    bound: float | None
    path: tuple[str, ...]
    waypoints: tuple[Waypoint, ...]
    program: ProgramSpec
    search: SearchSpec
    check: CheckSpec = field(default_factory=CheckSpec)
    solver: str = "cpsat"
    graph_points: int = 0
    graph_arcs: int = 0
    graph_density: float = 0.0
    reach_s: float = 0.0
    solve_s: float = 0.0
    total_s: float = 0.0
    stats: dict = field(default_factory=dict)
    arm: str | None = None
    arm_setup: ArmSetup | None = None
    #: The search was asked to stop (Ctrl-C, SIGTERM): the best so far, with its proved bound.
    interrupted: bool = False

    @property
    def gap(self) -> float | None:
        """(bound - cost) / bound, or None without both."""
        if self.cost is None or self.bound is None:
            return None
        if self.bound <= 0:
            return 0.0
        return max(0.0, (self.bound - self.cost) / self.bound)

    def to_dict(self, deterministic: bool = False) -> dict:
        """The result file; with ``deterministic`` timings are zeroed."""
        r6 = rounded
        program = program_to_dict(self.program)
        out = {
            "robtest": RESULT_FORMAT,
            "scene": self.scene,
            "status": self.status,
            # only when true: files of uninterrupted searches stay as they were
            **({"interrupted": True} if self.interrupted else {}),
            "cost": r6(self.cost),
            "bound": r6(self.bound),
            "gap": r6(self.gap),
            "path": list(self.path),
            **({"arm": self.arm} if self.arm is not None else {}),
            "waypoints": [
                {
                    "name": w.name,
                    "at": [r6(v) for v in w.at],
                    **({"orientation": [r6(q) for q in w.orientation]} if w.orientation else {}),
                    **({"joints": [r6(q) for q in w.joints]} if w.joints is not None else {}),
                    **({"config": list(w.config)} if w.config is not None else {}),
                }
                for w in self.waypoints
            ],
            "program": program,
            "search": {
                "start": self.search.start,
                "end": self.search.end,
                "min_cost": r6(self.search.min_cost),
                "max_visits": self.search.max_visits,
                "time_limit": r6(self.search.time_limit_s),
            },
            "check": {
                "max_deviation": r6(self.check.max_deviation_mm),
                "max_delay": r6(self.check.max_delay_s),
            },
            **({"arm_setup": _arm_setup_dict(self.arm_setup)} if self.arm_setup is not None else {}),
            "solver": self.solver,
            "graph": {
                "points": self.graph_points,
                "arcs": self.graph_arcs,
                "density": r6(self.graph_density),
            },
            "time": {
                "reach_s": 0.0 if deterministic else r6(self.reach_s),
                "solve_s": 0.0 if deterministic else r6(self.solve_s),
                "total_s": 0.0 if deterministic else r6(self.total_s),
            },
        }
        if not deterministic and self.stats:
            out["stats"] = self.stats
        return out


def _arm_setup_dict(setup: ArmSetup) -> dict:
    """The result file's ``arm_setup``: the scene's arm sections, numbers rounded as the file's."""
    from .scene.arm import arm_sections

    def rounded_all(value):
        if isinstance(value, dict):
            return {k: rounded_all(v) for k, v in value.items()}
        if isinstance(value, list):
            return [rounded_all(v) for v in value]
        return rounded(value) if isinstance(value, float) else value

    return rounded_all(arm_sections(setup))


def search_spec_with(spec: SearchSpec, **overrides) -> SearchSpec:
    """``spec`` with every override that is not None applied (command-line wins)."""
    return replace(spec, **{k: v for k, v in overrides.items() if v is not None})


def check_request(scene: Scene, search: SearchSpec | None = None, targets=()) -> None:
    """Every check of a plan request that needs no search, located where the scene says it.

    ``search`` (the scene's when None) must name known points and keep
    ``min_cost`` within :data:`~robtest.scene.limits.MAX_COST`; each of
    ``targets`` (names of :data:`robtest.emit.EMITTERS`) must be able to
    write the scene's ``program`` section. Problems of the scene's own values
    carry its file and line; values that override the scene's (command-line
    options) carry their path only.

    Raises
    ------
    SceneError
        Every problem found.

    Examples
    --------
    >>> from robtest.scene import scene_from_dict
    >>> scene = scene_from_dict({"robtest": 1, "workspace": {"sphere": {"center": [0, 0, 0], "radius": 9}},
    ...                          "points": [{"name": "a", "at": [0, 0, 0]}], "program": {"speed": "vmax"}})
    >>> check_request(scene, targets=("rapid",))
    >>> check_request(scene, targets=("urscript",))
    Traceback (most recent call last):
    ...
    robtest.errors.SceneError: program.speed: vmax depends on the robot and has no value in mm/s; give the speed as a number of mm/s or a speeddata name v5 ... v7000 (target urscript)
    """
    from .emit import get_program_check  # the emitters import this module
    from .scene.fields import Problems, did_you_mean
    from .scene.limits import MAX_COST

    spec = search or scene.search
    located = Problems(file=scene.source, lines=scene.lines)
    given = Problems()  # overrides: not in the file

    def report(path: tuple, overridden: bool, message: str) -> None:
        (given if overridden else located).add(path, message)

    names = scene.names
    for key in ("start", "end"):
        name = getattr(spec, key)
        if name is not None and name not in names:
            report(("search", key), name != getattr(scene.search, key),
                   f"no point named {name!r}{did_you_mean(name, names)}")
    if not spec.min_cost <= MAX_COST:
        report(("search", "min_cost"), spec.min_cost != scene.search.min_cost,
               f"must be <= {MAX_COST:g} (the bound on costs), got {spec.min_cost:g}")
    for target in targets:
        for path, message in get_program_check(target)(scene.program, scene.arm):
            located.add(path, f"{message} (target {target})")
    problems = located.items + given.items
    if problems:
        raise SceneError(problems)


def plan_scene(
    scene: Scene,
    search: SearchSpec | None = None,
    solver: str = "cpsat",
    deterministic: bool = False,
    workers: int | None = None,
    on_progress=None,
    graph: Graph | None = None,
    stop: threading.Event | None = None,
) -> tuple[Plan, Graph | None]:
    """Build the graph of ``scene`` and search it within the time contract.

    Parameters
    ----------
    scene : Scene
    search : SearchSpec, optional
        Replaces ``scene.search`` (see :func:`search_spec_with`).
    solver : str
        A name in :data:`robtest.solve.SOLVERS`.
    graph : Graph, optional
        An already built graph of ``scene`` (its build time then counts 0).
    stop : threading.Event, optional
        Once set (by a signal handler, or another thread), the graph build
        stops, or the search returns its best trajectory so far with its
        proved bound: the plan is then marked ``interrupted``.

    Returns
    -------
    (Plan, Graph or None)
        The graph is None when the time limit ran out while building it:
        the plan then has status ``unknown`` and ``stats`` holds
        ``graph_pairs`` (unordered pairs; with an arm what ``graph_stage`` says:
        ``arm moves`` or ``link checks``), ``graph_pairs_done``, ``graph_s``
        (time spent) and ``graph_estimate_s`` (what the whole build needs).
        It is None also when ``stop`` ended the build (the plan is then
        ``interrupted``).

    Raises
    ------
    SceneError
        The request fails :func:`check_request` (``start`` or ``end`` names
        no point of the scene, ...).
    LimitError
        The graph and its search would need more memory than the limit.
    SolverError
        The solver's answer fails :func:`~robtest.solve.validate.check_solution`
        (a bug of the solver).
    """
    from .graph.build import build_graph

    t0 = time.perf_counter()
    spec = search or scene.search
    names = scene.names
    check_request(scene, spec)
    n = len(names)
    require_memory(float(n) * n * PLAN_PAIR_BYTES,
                   f"the graph and search of {n} points ({n * (n - 1)} moves)", "use fewer points")
    if graph is None:
        try:
            graph = build_graph(scene, deadline=t0 + spec.time_limit_s, stop=stop)
        except BuildStopped as stopped:
            plan = _unbuilt(scene, spec, solver, stopped, time.perf_counter() - t0)
            return replace(plan, interrupted=stop is not None and stop.is_set()), None
    reach_s = time.perf_counter() - t0

    solve = get_solver(solver)  # importing OR-Tools takes a good part of a second: it counts
    remaining = max(0.05, spec.time_limit_s - (time.perf_counter() - t0))
    if deterministic:
        # the solver's work budgets come from the time limit: never from the
        # clock, or two runs would search differently
        remaining = spec.time_limit_s
    options = SearchOptions(
        start=None if spec.start is None else names.index(spec.start),
        end=None if spec.end is None else names.index(spec.end),
        min_cost=spec.min_cost,
        max_visits=spec.max_visits,
        time_limit_s=remaining,
        deterministic=deterministic,
        workers=workers,
        on_progress=on_progress,
        stop=stop,
    )
    t1 = time.perf_counter()
    solution = solve(graph, options)
    solve_s = time.perf_counter() - t1
    interrupted = bool(solution.interrupted)
    # Knows no solver: a path that breaks a rule never reaches a program. The
    # scene was valid, so a rejected answer is the solver's fault, not the user's.
    try:
        check_solution(graph, options, solution)
    except (PathError, SolutionError) as exc:
        raise SolverError(f"the {solver} solver returned a broken answer: {exc}") from exc

    nodes = list(solution.path)
    indices = [graph.group(i) for i in nodes]  # the points, when the graph's nodes are configurations
    path = tuple(names[i] for i in indices)
    if not indices:
        cost = None
    elif scene.arm_cost is not None:
        cost = path_cost(graph.cost, nodes)  # the arm's costs are the graph's, per node-to-node move
    else:
        cost = path_cost(scene.cost, indices)
    bound = solution.bound
    if bound is not None and cost is not None and bound < cost:
        bound = cost  # the solver's bound is on scaled costs; never below what exists
    waypoints = _waypoints_of(scene, graph, nodes, indices)
    if scene.arm is not None and waypoints:
        _recheck_joints(scene, waypoints)
    plan = Plan(
        scene=scene.name,
        status=solution.status,
        cost=cost,
        bound=bound,
        path=path,
        waypoints=waypoints,
        program=scene.program,
        search=spec,
        check=scene.check,
        solver=solver,
        graph_points=graph.n_points,
        graph_arcs=graph.n_arcs,
        graph_density=graph.density,
        reach_s=reach_s,
        solve_s=solve_s,
        total_s=time.perf_counter() - t0,
        stats=solution.stats,
        arm=None if scene.arm is None else scene.arm.arm.name,
        arm_setup=scene.arm,
        interrupted=interrupted,
    )
    return plan, graph


def _unbuilt(scene: Scene, spec: SearchSpec, solver: str, stopped: BuildStopped,
             total_s: float) -> Plan:
    """The plan of a search that never began: the graph was not built in time."""
    return Plan(
        scene=scene.name, status="unknown", cost=None, bound=None, path=(), waypoints=(),
        program=scene.program, search=spec, check=scene.check, solver=solver,
        graph_points=len(scene.points), reach_s=stopped.elapsed_s, total_s=total_s,
        stats={"graph_pairs": stopped.total, "graph_pairs_done": stopped.done, "graph_stage": stopped.what,
               "graph_s": round(stopped.elapsed_s, 6), "graph_estimate_s": round(stopped.estimate_s, 6)},
    )



def _waypoints_of(scene: Scene, graph: Graph, nodes: list[int], points: list[int]) -> tuple[Waypoint, ...]:
    """The path's waypoints, with their node's joints and confdata when the graph has them."""
    out = []
    for node, i in zip(nodes, points):
        p = scene.points[i]
        joints = config = None
        if graph.joints is not None:
            joints = tuple(float(v) for v in graph.joints[node])
            config = tuple(int(v) for v in graph.configs[node])
        orientation = p.orientation
        if orientation is None and scene.arm is not None:
            orientation = scene.program.orientation  # the pose the arm's joints were found for
        out.append(Waypoint(name=p.name, at=tuple(float(v) for v in p.at), orientation=orientation,
                            joints=joints, config=config))
    return tuple(out)


def _recheck_joints(scene: Scene, waypoints: tuple[Waypoint, ...]) -> None:
    """The plan's joint path, decided again with the arm alone (not with the graph)."""
    from .arm.kinematics import pose_matrices
    from .arm.path import check_joint_path
    from .scene.program import ORIENTATION_SPEED_DEG_S, speed_mm_s

    tcp = pose_matrices([w.at for w in waypoints], [w.orientation for w in waypoints])
    try:
        check_joint_path(scene.arm, tcp, [w.joints for w in waypoints], speed_mm_s(scene.program.speed),
                         ORIENTATION_SPEED_DEG_S, names=[w.name for w in waypoints])
    except PathError as exc:
        raise JointPathError(f"the plan's joint path fails the arm's re-check: {exc}") from exc


def path_cost(cost: np.ndarray, path) -> float:
    """Sum of ``cost[a, b]`` over consecutive points of ``path``, in float64."""
    idx = np.asarray(path, dtype=int)
    if idx.size < 2:
        return 0.0
    return float(math.fsum(cost[idx[:-1], idx[1:]].tolist()))


#: The result file's keys; ``robtest``, ``status`` and ``waypoints`` are required.
_RESULT_KEYS = ("robtest", "status", "waypoints", "scene", "cost", "bound", "gap", "path", "arm",
                "program", "search", "check", "arm_setup", "solver", "graph", "time", "stats",
                "interrupted")


def read_plan(path: str | Path) -> Plan:
    """Read and validate the result file at ``path``, as a scene is read.

    Parameters
    ----------
    path : str or Path
        A file ``robtest plan --json`` wrote; messages name it as given.

    Returns
    -------
    Plan

    Raises
    ------
    PlanFileError
        Every problem of the file, each located as ``file:line: field:
        message`` (``plan.json:40: search.min_cost: must be a number, got
        'abc'``), or why the file cannot be read.
    """
    from .scene.files import read_file_text
    from .scene.limits import MAX_FILE_BYTES

    name = str(path)
    # never blocks on a pipe nor reads a device for ever; the file's bytes are never quoted
    text, why = read_file_text(path, MAX_FILE_BYTES)
    if text is None:
        raise PlanFileError(f"{name}: {'is a folder, not a result file' if 'folder' in why else why}")
    try:
        doc = parse_document(text, name, json_text=True)
    except SceneError as exc:
        raise PlanFileError(exc.problems) from None
    problems = Problems(file=name, lines=doc.lines)
    for line, message in doc.problems:
        problems.add_in_file(name, line, message)
    return _plan_from(doc.data, problems)


def plan_from_dict(data: dict, source: str | None = None) -> Plan:
    """Validate a result file's plain data (as parsed from JSON) into a :class:`Plan`.

    ``source`` names the data in messages. PlanFileError lists every problem
    (located by field; :func:`read_plan` adds the lines).

    Examples
    --------
    >>> plan = plan_from_dict({"robtest": 1, "status": "optimal", "cost": 5.0, "bound": 5.0,
    ...                        "waypoints": [{"name": "a", "at": [0, 0, 0]},
    ...                                      {"name": "b", "at": [3, 4, 0]}]})
    >>> plan.path, plan.waypoints[1].at, plan.program.speed
    (('a', 'b'), (3.0, 4.0, 0.0), 'v1000')
    >>> plan_from_dict({"robtest": 1, "status": "done", "waypoints": []})
    Traceback (most recent call last):
    ...
    robtest.errors.PlanFileError: status: must be one of optimal, feasible, infeasible, unknown, got 'done'
    """
    return _plan_from(data, Problems(file=source))


def _plan_from(data, problems: Problems) -> Plan:
    """The Plan in ``data``, or PlanFileError with every problem ``problems`` collected."""
    root = Field(data, (), problems)
    if not isinstance(data, dict) or "robtest" not in data:
        head = f"{problems.file}: " if problems.file else ""
        raise PlanFileError(f"{head}not a robtest result file (no 'robtest: {RESULT_FORMAT}')")
    root.mapping(optional=_RESULT_KEYS)  # the readers below report what is required and missing
    version = root.at("robtest").integer()
    if version is not None and version != RESULT_FORMAT:
        root.at("robtest").report(
            f"unsupported result file version {version} (this robtest reads {RESULT_FORMAT})")
    status = root.at("status").text()
    if status is not None and status not in STATUSES:
        root.at("status").report(f"must be one of {', '.join(STATUSES)}, got {describe(status)}")
    waypoints = _waypoints(root.at("waypoints"))
    names = tuple(w.name for w in waypoints)
    path = root.at("path")
    every_waypoint = isinstance(root.at("waypoints").value, list) and len(waypoints) == len(data["waypoints"])
    if not path.missing and every_waypoint and path.value != list(names):
        path.report("must list the waypoints' names in order (the result file repeats them), "
                    f"got {describe(path.value)}")
    cost, bound = _optional_number(root.at("cost")), _optional_number(root.at("bound"))
    gap = root.at("gap")  # recomputed from cost and bound; checked so that no damage goes unseen
    if not gap.missing and gap.value is not None:
        gap.number(minimum=0)
    program = parse_program(_nulls_absent(root.at("program")), acceleration_key="acceleration_mm_s2", names=names)
    search = parse_search(_nulls_absent(root.at("search")), names)
    check = parse_check(_nulls_absent(root.at("check")))
    graph = _numbers(root.at("graph"), {"points": int, "arcs": int, "density": float})
    times = _numbers(root.at("time"), {"reach_s": float, "solve_s": float, "total_s": float})
    stats = root.at("stats")
    if not stats.missing and not isinstance(stats.value, dict):
        stats.report(f"must be a mapping, got {describe(stats.value)}")
    interrupted = root.at("interrupted")
    if not interrupted.missing and not isinstance(interrupted.value, bool):
        interrupted.report(f"must be true or false, got {describe(interrupted.value)}")
    scene = root.at("scene").text(default="", nonempty=False)
    solver = root.at("solver").text(default="", nonempty=False)
    arm = root.at("arm").text(default=None)
    arm_setup = _arm_setup(root.at("arm_setup"), arm, waypoints)
    try:
        problems.raise_if_any()
    except SceneError as exc:
        raise PlanFileError(exc.problems) from None
    return Plan(
        scene=scene,
        status=status,
        cost=cost,
        bound=bound,
        path=names,
        waypoints=waypoints,
        program=program,
        search=search,
        check=check,
        solver=solver,
        graph_points=graph["points"],
        graph_arcs=graph["arcs"],
        graph_density=graph["density"],
        reach_s=times["reach_s"],
        solve_s=times["solve_s"],
        total_s=times["total_s"],
        stats=dict(stats.value) if isinstance(stats.value, dict) else {},
        arm=arm,
        arm_setup=arm_setup,
        interrupted=interrupted.value is True,
    )


def _arm_setup(f: Field, arm: str | None, waypoints: tuple[Waypoint, ...]) -> ArmSetup | None:
    """The arm's set-up, read as a scene's ``arm``/``base``/``tool``/``kinematics`` sections."""
    from .scene.arm import ARM_KEYS, parse_arm

    if f.missing:
        return None
    if not f.mapping(required=("arm",), optional=ARM_KEYS[1:]):
        return None
    setup = parse_arm(f)
    if setup is None:
        return None
    if arm is not None and setup.arm.name != arm:
        f.at("arm").report(f"names the arm {setup.arm.name!r}, the result's arm is {arm!r}")
    if arm is None:
        f.report("needs the result's arm: NAME as well")
    for k, w in enumerate(waypoints):
        if w.joints is None:
            f.report(f"with an arm every waypoint has its joints; waypoint {k} ({w.name!r}) has none")
            break
    return setup


def _waypoints(f: Field) -> tuple[Waypoint, ...]:
    if f.missing:
        f.report("required, missing")
        return ()
    if not isinstance(f.value, list):
        f.report(f"must be a list of waypoints, got {describe(f.value)}")
        return ()
    waypoints = []
    for item in f.items():
        if not item.mapping(optional=("name", "at", "orientation", "joints", "config")):
            continue
        name = item.at("name").text()
        at = item.at("at").vector(3)
        at = None if at is None else at.tolist()
        if at is not None and not all(abs(v) <= MAX_LENGTH_MM for v in at):
            # as in a scene: beyond it no timing, program or check is meaningful (ruckig fails)
            item.at("at").report(f"coordinates must be within ±{MAX_LENGTH_MM:g} mm")
            at = None
        orientation = None
        if item.at("orientation").quaternion(default=None) is not None:
            # as written (rounded by the writer), not normalised again: the same programs
            orientation = tuple(float(v) for v in item.value["orientation"])
        joints = item.at("joints").vector(6, default=None)
        config = _config(item.at("config"))
        if name is not None and at is not None:
            waypoints.append(Waypoint(name, tuple(at), orientation,
                                      None if joints is None else tuple(joints.tolist()), config))
    return tuple(waypoints)


def _config(f: Field) -> tuple[int, int, int, int] | None:
    """ABB confdata ``[cf1, cf4, cf6, cfx]``: four integers, or None when absent."""
    if f.missing or f.value is None:
        return None
    if not isinstance(f.value, list) or len(f.value) != 4:
        f.report(f"must be a list of 4 integers [cf1, cf4, cf6, cfx], got {describe(f.value)}")
        return None
    values = [item.integer() for item in f.items()]
    return None if any(v is None for v in values) else tuple(values)


def _optional_number(f: Field) -> float | None:
    """A number, or None when absent or ``null`` (the result file's "none")."""
    if f.missing or f.value is None:
        return None
    return f.number()


def _nulls_absent(f: Field) -> Field:
    """``f`` with the ``null`` values of a mapping read as absent (the writer's "none")."""
    if not isinstance(f.value, dict):
        return f
    return Field({k: v for k, v in f.value.items() if v is not None}, f.path, f.problems)


def _numbers(f: Field, kinds: dict[str, type]) -> dict[str, float | int]:
    """The optional mapping of counts (``int``, >= 0) and amounts (``float``, >= 0) at ``f``; 0 if absent."""
    values = dict.fromkeys(kinds, 0)
    if f.missing or not f.mapping(optional=tuple(kinds)):
        return values
    for key, kind in kinds.items():
        reader = f.at(key).integer if kind is int else f.at(key).number
        value = reader(minimum=0, default=0)
        if value is not None:
            values[key] = kind(value)
    return values
