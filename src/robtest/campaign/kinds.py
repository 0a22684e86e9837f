"""What a campaign can run on a scene: a registry of run kinds.

Contract: a run kind is a :class:`RunKind`: ``parse(field)`` reads its
settings from the campaign file (a frozen dataclass, or None after
reporting located problems) and ``execute(scene, settings)`` runs it and
returns an :class:`Outcome` (a plain function of its arguments: it runs in a
worker process, writes nothing, and hands back its files' contents). A
:class:`~robtest.errors.RobtestError` from ``execute`` means the input cannot
be run (recorded as failed, not retried); anything else is a crash (retried).

:data:`RUN_KINDS` maps the names used under ``run:`` to ``"module:attribute"``
of their RunKind, imported on first use, so that a kind may live in the
package it runs (``suite`` joins as one entry).
"""

from __future__ import annotations

import io
import time
from dataclasses import dataclass, field
from importlib import import_module
from typing import Callable

from ..emit import EMITTERS, program_files
from ..limits import MAX_WORKERS
from ..scene.fields import Field, describe, did_you_mean
from ..scene.model import Scene
from ..solve import SOLVERS

__all__ = [
    "Outcome",
    "RunKind",
    "PlanSettings",
    "GraphSettings",
    "RUN_KINDS",
    "get_run_kind",
    "run_kind_at",
    "PLAN",
    "GRAPH",
    "FAILED",
    "BUILT",
]

#: Status of a run that could not be done (its error says why).
FAILED = "failed"
#: Status of a graph run.
BUILT = "built"


@dataclass(frozen=True)
class Outcome:
    """What one run gave.

    ``status`` a result status (``optimal``, ``feasible``, ``infeasible``,
    ``unknown``), :data:`BUILT` or :data:`FAILED`; ``cost``/``bound``/``gap``
    as in the result file; ``time_s`` the run's own time in its worker;
    ``times`` its parts; ``figures`` other numbers worth keeping (JSON
    values); ``files`` file name -> content for the run's folder.
    """

    status: str
    cost: float | None = None
    bound: float | None = None
    gap: float | None = None
    time_s: float = 0.0
    times: dict = field(default_factory=dict)
    figures: dict = field(default_factory=dict)
    files: dict = field(default_factory=dict)
    error: str | None = None
    worker: str = ""
    started: float = 0.0
    finished: float = 0.0


@dataclass(frozen=True)
class RunKind:
    """A kind of run: how to read its settings and how to run it."""

    name: str
    parse: Callable[[Field], object]
    execute: Callable[[Scene, object], Outcome]


def _flag(f: Field, default: bool) -> bool | None:
    if f.missing:
        return default
    if not isinstance(f.value, bool):
        f.report(f"must be true or false, got {describe(f.value)}")
        return None
    return f.value


def _choice(f: Field, choices, default):
    value = f.text(default=default)
    if value is not None and value not in choices:
        f.report(f"unknown {value!r}{did_you_mean(value, choices)} (known: {', '.join(sorted(choices))})")
        return None
    return value


def _settings_field(f: Field, keys: tuple[str, ...]) -> bool:
    """True when ``f`` is usable settings: absent, null, or a mapping of known keys."""
    if f.missing or f.value is None:
        return True
    return f.mapping(optional=keys)


# -- plan --------------------------------------------------------------------


@dataclass(frozen=True)
class PlanSettings:
    """``run: {plan: {...}}``: as ``robtest plan`` options; None keeps the scene's own.

    ``time_limit_s`` the time contract of each run; ``workers`` the solver
    threads of each run (None: the solver's default, as ``robtest plan``);
    ``targets`` robot programs written beside ``plan.json``; ``trace`` keeps
    every improvement ``[elapsed_s, cost]`` of the search in the store.
    """

    time_limit_s: float | None = None
    solver: str = "cpsat"
    workers: int | None = None
    deterministic: bool = False
    start: str | None = None
    end: str | None = None
    min_cost: float | None = None
    max_visits: int | None = None
    targets: tuple[str, ...] = ()
    trace: bool = False


_PLAN_KEYS = ("time_limit", "solver", "workers", "deterministic", "start", "end",
              "min_cost", "max_visits", "targets", "trace")


def parse_plan(f: Field) -> PlanSettings | None:
    """The settings of ``run: {plan: ...}``, or None after reporting problems."""
    if not _settings_field(f, _PLAN_KEYS):
        return None
    if f.missing or f.value is None:
        return PlanSettings()
    before = len(f.problems.items)
    values = {
        "time_limit_s": f.at("time_limit").number(above=0, default=None),
        "solver": _choice(f.at("solver"), SOLVERS, "cpsat"),
        "workers": f.at("workers").integer(minimum=1, maximum=MAX_WORKERS, default=None),
        "deterministic": _flag(f.at("deterministic"), False),
        "start": f.at("start").text(default=None),
        "end": f.at("end").text(default=None),
        "min_cost": f.at("min_cost").number(minimum=0, default=None),
        "max_visits": f.at("max_visits").integer(minimum=1, default=None),
        "targets": _targets(f.at("targets")),
        "trace": _flag(f.at("trace"), False),
    }
    if len(f.problems.items) != before:
        return None
    return PlanSettings(**values)


def _targets(f: Field) -> tuple[str, ...] | None:
    if f.missing:
        return ()
    if not isinstance(f.value, list):
        f.report(f"must be a list of program targets ({', '.join(EMITTERS)}), got {describe(f.value)}")
        return None
    names = [_choice(item, EMITTERS, None) for item in f.items()]
    return None if None in names else tuple(dict.fromkeys(names))


def run_plan(scene: Scene, settings: PlanSettings) -> Outcome:
    """Plan ``scene`` as ``robtest plan`` does; ``plan.json`` and the programs asked for."""
    from ..io import json_text
    from ..plan import plan_scene, search_spec_with

    search = search_spec_with(
        scene.search,
        start=settings.start,
        end=settings.end,
        min_cost=settings.min_cost,
        max_visits=settings.max_visits,
        time_limit_s=settings.time_limit_s,
    )
    trace: list[list[float]] = []

    def record(progress) -> None:
        if progress.cost is not None and (not trace or progress.cost > trace[-1][1]):
            trace.append([round(progress.elapsed_s, 6), float(progress.cost)])

    plan, _graph = plan_scene(
        scene,
        search,
        solver=settings.solver,
        deterministic=settings.deterministic,
        workers=settings.workers,
        on_progress=record if settings.trace else None,
    )
    files = {"plan.json": json_text(plan.to_dict(deterministic=settings.deterministic))}
    files.update(program_files(plan, settings.targets))
    figures = {
        "solver": plan.solver,
        "points": plan.graph_points,
        "arcs": plan.graph_arcs,
        "density": round(plan.graph_density, 6),
        "moves": max(0, len(plan.path) - 1),
        "time_limit_s": search.time_limit_s,
    }
    if settings.trace:
        figures["trace"] = trace
    return Outcome(
        status=plan.status,
        cost=plan.cost,
        bound=plan.bound,
        gap=plan.gap,
        time_s=plan.total_s,
        times={"reach_s": plan.reach_s, "solve_s": plan.solve_s, "total_s": plan.total_s},
        figures=figures,
        files=files,
    )


# -- graph -------------------------------------------------------------------


@dataclass(frozen=True)
class GraphSettings:
    """``run: {graph: {...}}``: the graph written as ``graph.npz`` (columnar), and
    ``graph.json`` too when ``json``; ``deterministic`` zeroes the times in the file."""

    json: bool = False
    deterministic: bool = False


def parse_graph(f: Field) -> GraphSettings | None:
    """The settings of ``run: {graph: ...}``, or None after reporting problems."""
    if not _settings_field(f, ("json", "deterministic")):
        return None
    if f.missing or f.value is None:
        return GraphSettings()
    as_json = _flag(f.at("json"), False)
    deterministic = _flag(f.at("deterministic"), False)
    if as_json is None or deterministic is None:
        return None
    return GraphSettings(json=as_json, deterministic=deterministic)


def run_graph(scene: Scene, settings: GraphSettings) -> Outcome:
    """Build ``scene``'s graph; ``graph.npz`` (and ``graph.json`` when asked)."""
    from ..graph.build import build_graph
    from ..graph.columnar import write_graph_columnar
    from ..io import json_text

    began = time.perf_counter()
    graph = build_graph(scene)
    build_s = time.perf_counter() - began
    buffer = io.BytesIO()
    write_graph_columnar(graph, buffer, deterministic=settings.deterministic)
    files: dict = {"graph.npz": buffer.getvalue()}
    if settings.json:
        files["graph.json"] = json_text(graph.to_dict())
    total_s = time.perf_counter() - began
    return Outcome(
        status=BUILT,
        time_s=total_s,
        times={"build_s": build_s, "total_s": total_s},
        figures={
            "points": graph.n,
            "arcs": graph.n_arcs,
            "density": round(graph.density, 6),
            "blocked": graph.blocked_counts(),
        },
        files=files,
    )


PLAN = RunKind("plan", parse_plan, run_plan)
GRAPH = RunKind("graph", parse_graph, run_graph)

#: Name under ``run:`` -> ``"module:attribute"`` of its :class:`RunKind`.
RUN_KINDS: dict[str, str] = {
    "plan": "robtest.campaign.kinds:PLAN",
    "graph": "robtest.campaign.kinds:GRAPH",
}


def get_run_kind(name: str) -> RunKind:
    """The run kind registered as ``name``; KeyError when unknown."""
    return run_kind_at(RUN_KINDS[name])


def run_kind_at(entry: str) -> RunKind:
    """The run kind at ``"module:attribute"`` (what a task carries, so a worker needs no registry)."""
    module, _, attribute = entry.partition(":")
    return getattr(import_module(module), attribute)
