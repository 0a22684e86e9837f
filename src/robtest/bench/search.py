"""``robtest bench search``: trajectory search speed on the paper's kind of instance.

Contract: for each size and seed, one graph of
:func:`robtest.bench.instances.paper_scene` (points uniform in a sphere
outside the robot's cylinder, distance costs, free ends) is searched by each
method with the same time limit:

- ``ours``: :func:`robtest.solve.cpsat.solve_cpsat` with every lever
  (heuristic hint, LP bound and reduced-cost arc elimination, 8 workers);
- ``plain-8``: the plain circuit model with no help and 8 workers, the
  baseline every ratio is taken against;
- ``plain-default``: the plain model with CP-SAT's default workers (one
  per core);
- ``dfs``: the paper's revised DFS (:func:`robtest.solve.dfs.solve_dfs`).

Peers (``--peers``, outside programs that are not dependencies): ``lkh``,
LKH-3 through the ``elkai`` package (:mod:`robtest.bench.lkh`; academic and
non-commercial use only), run on the ``points`` family with the same wall
clock as the methods and skipped with a message when ``elkai`` is not
installed. The report then adds a side-by-side table of best costs: per
size and seed, ``ours``'s best, its gap to its own bound and its time
used, the peer's best and time, and ``ours``'s lead over the peer.

Instance families (``--families``): ``points``, the paper's graphs as
above; ``grouped``, the same graphs with every point split into 2-6
configuration-like nodes (:func:`robtest.bench.grouped.configuration_graph`),
searched with the same methods, one table per family.

Every run happens in a fresh child process, one after the other (CP-SAT
uses every core itself), so that each run's peak memory is its own; its
answer is checked with :func:`robtest.solve.validate.check_solution`. The
report is a Markdown table per size: the median time to a proof when every
seed was proved, else the median gap at the time limit and how many seeds
were proved, and the speed-up against ``plain-8`` measured in the same run
(a ">=" when the baseline did not finish: its unfinished runs count as the
time limit). Timings on a shared machine are noisy: compare the columns of
one run, not runs of different days.
"""

from __future__ import annotations

import multiprocessing
import os
import resource
import statistics
import time
from dataclasses import dataclass

from ..errors import BenchConfigError, PathError, SolutionError, SolverError

__all__ = ["METHODS", "PEERS", "FAMILIES", "BASELINE", "SearchBenchConfig", "QUICK", "run_benchmark", "report", "run_line"]

#: Method name -> one line of description, in the table's column order.
METHODS = {
    "ours": "CP-SAT with heuristic hint, LP reduced-cost arc elimination, 8 workers",
    "plain-8": "plain circuit model, no help, 8 workers",
    "plain-default": "plain circuit model, CP-SAT's default workers (one per core)",
    "dfs": "the paper's revised DFS",
}

#: Peer name -> one line of description (programs that are not dependencies).
PEERS = {
    "lkh": "LKH-3 through elkai (academic and non-commercial use only; not a dependency)",
}

#: The method every ratio is taken against.
BASELINE = "plain-8"

#: Instance family -> one line of description, in report order.
FAMILIES = {
    "points": "the paper's graphs: one node per point",
    "grouped": "the same points, each with 2-6 configuration-like nodes (arcs on one branch only)",
}


@dataclass(frozen=True)
class SearchBenchConfig:
    """What to run: sizes, seeds 1..``seeds``, time limit per search, methods,
    instance families, peers."""

    sizes: tuple[int, ...] = (15, 50, 100, 200, 300, 1000)
    seeds: int = 3
    time_limit_s: float = 60.0
    methods: tuple[str, ...] = tuple(METHODS)
    families: tuple[str, ...] = ("points",)
    peers: tuple[str, ...] = ()


#: ``--quick``: a minute or so.
QUICK = SearchBenchConfig(sizes=(15, 50), seeds=2, time_limit_s=5.0)


def run_benchmark(config: SearchBenchConfig, on_run=None, on_skip=None) -> dict:
    """Every (family, size, seed, method) run, then each peer's, each in its own process.

    Parameters
    ----------
    config : SearchBenchConfig
    on_run : callable, optional
        Called with each run's record as it ends.
    on_skip : callable, optional
        Called, before any run, with the reason of each peer skipped.

    Returns
    -------
    dict
        ``config``, ``machine`` (cores, load before and after), ``runs``:
        one record per run with status, cost, bound, gap, wall time,
        the child's peak memory and the solver's stats (a peer's ``method``
        is its name, its ``bound`` None), and ``skipped``: the peers not
        run, with the reason.

    Raises
    ------
    BenchConfigError
        An unknown method, family or peer, or a size below 2.
    """
    from . import lkh
    from .machine import environment

    unknown = [m for m in config.methods if m not in METHODS]
    if unknown or not config.methods:
        raise BenchConfigError(f"methods: unknown {', '.join(unknown) or '(none)'}; known: {', '.join(METHODS)}")
    if not config.sizes or min(config.sizes) < 2:
        raise BenchConfigError(f"sizes: every size must be >= 2, got {list(config.sizes)}")
    unknown = [f for f in config.families if f not in FAMILIES]
    if unknown or not config.families:
        raise BenchConfigError(f"families: unknown {', '.join(unknown) or '(none)'}; known: {', '.join(FAMILIES)}")
    unknown = [p for p in config.peers if p not in PEERS]
    if unknown:
        raise BenchConfigError(f"peers: unknown {', '.join(unknown)}; known: {', '.join(PEERS)}")
    skipped = {}
    if "lkh" in config.peers and not lkh.available():
        skipped["lkh"] = "elkai is not installed (pip install elkai): the LKH-3 peer is skipped"
    peers = [p for p in config.peers if p not in skipped]
    for why in skipped.values():
        if on_skip is not None:
            on_skip(why)
    context = multiprocessing.get_context("spawn")
    load_before = os.getloadavg()
    runs = []
    for family in config.families:
        for size in config.sizes:
            for seed in range(1, config.seeds + 1):
                graph = _instance(size, seed, family)
                # peers take one node per point: the points family only
                for method in [*config.methods, *(peers if family == "points" else ())]:
                    run = _timed_peer if method in PEERS else _timed_run
                    with context.Pool(1) as pool:
                        record = pool.apply(run, (graph, method, config.time_limit_s))
                    record.update(
                        family=family, size=size, seed=seed, method=method, nodes=graph.n,
                        density=round(graph.density, 4),
                    )
                    runs.append(record)
                    if on_run is not None:
                        on_run(record)
    return {
        "config": {
            "sizes": list(config.sizes),
            "seeds": config.seeds,
            "time_limit_s": config.time_limit_s,
            "methods": list(config.methods),
            "families": list(config.families),
            "peers": peers,
        },
        "machine": {
            **environment(),
            "load_before": [round(v, 2) for v in load_before],
            "load_after": [round(v, 2) for v in os.getloadavg()],
        },
        "runs": runs,
        "skipped": skipped,
    }


def run_line(record: dict) -> str:
    """One run as a line of text: size, seed, method, status, time, cost and gap."""
    family = "" if record.get("family", "points") == "points" else f"{record['family']} "
    line = (f"  {family}n={record['size']:<5} seed={record['seed']} {record['method']:<14} "
            f"{record['status']:<10} {record['time_s']:8.2f} s")
    if record["cost"] is not None:
        line += f"  cost {record['cost']:.3f}"
    return line if record["gap"] is None else line + f"  gap {100 * record['gap']:.4f}%"


def _instance(size: int, seed: int, family: str = "points"):
    from ..graph.build import build_graph
    from ..scene.load import scene_from_dict
    from .grouped import configuration_graph
    from .instances import paper_scene

    scene = scene_from_dict(paper_scene(size, seed), source=f"paper-{size}-{seed}")
    graph = build_graph(scene)
    return configuration_graph(graph, seed) if family == "grouped" else graph


def _timed_run(graph, method: str, time_limit_s: float) -> dict:
    """One search in this (child) process; its answer checked by the validator."""
    from ..solve import SearchOptions, get_solver
    from ..solve.cpsat import OURS, PLAIN, CpsatTuning, solve_cpsat
    from ..solve.validate import check_solution

    solvers = {
        "ours": lambda g, o: solve_cpsat(g, o, OURS),
        "plain-8": lambda g, o: solve_cpsat(g, o, PLAIN),
        "plain-default": lambda g, o: solve_cpsat(g, o, CpsatTuning(hint=False, lp=False, workers=0)),
        "dfs": get_solver("dfs"),
    }
    options = SearchOptions(time_limit_s=time_limit_s)
    began = time.perf_counter()
    solution = solvers[method](graph, options)
    elapsed = time.perf_counter() - began
    try:
        check_solution(graph, options, solution)
    except (PathError, SolutionError) as exc:
        raise SolverError(f"the {method} search returned a broken answer: {exc}") from exc
    gap = None
    if solution.cost is not None and solution.bound is not None:
        gap = max(0.0, (solution.bound - solution.cost) / solution.bound) if solution.bound > 0 else 0.0
    return {
        "status": solution.status,
        "cost": solution.cost,
        "bound": solution.bound,
        "gap": gap,
        "time_s": round(elapsed, 4),
        "peak_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1),
        "stats": {k: v for k, v in solution.stats.items() if isinstance(v, (int, float, str))},
    }


def _timed_peer(graph, peer: str, time_limit_s: float) -> dict:
    """One peer's run in this (child) process; its path checked by the validator."""
    from ..solve import SearchOptions
    from ..solve.validate import check_path
    from . import lkh

    began = time.perf_counter()
    path, stats = lkh.lkh_path(graph.cost, time_limit_s)
    elapsed = time.perf_counter() - began
    try:
        cost = check_path(graph, path, SearchOptions())
    except PathError as exc:
        raise SolverError(f"the {peer} peer returned a broken path: {exc}") from exc
    return {
        "status": "feasible",
        "cost": cost,
        "bound": None,
        "gap": None,
        "time_s": round(elapsed, 4),
        "peak_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1),
        "stats": stats,
    }


def summary(runs: list[dict], size: int, method: str, time_limit_s: float) -> dict | None:
    """Median time to proof (all proved) or median gap, for one table cell
    (``runs`` of one family)."""
    mine = [r for r in runs if r["size"] == size and r["method"] == method]
    if not mine:
        return None
    proved = [r for r in mine if r["status"] == "optimal"]
    capped = [r["time_s"] if r["status"] == "optimal" else max(r["time_s"], time_limit_s) for r in mine]
    gaps = [r["gap"] if r["gap"] is not None else 1.0 for r in mine]
    return {
        "runs": len(mine),
        "proved": len(proved),
        "median_time_s": statistics.median(capped),
        "median_gap": statistics.median(gaps),
        "peak_rss_mb": max(r["peak_rss_mb"] for r in mine),
    }


def report(result: dict) -> str:
    """The Markdown tables (one per family, one row per size), ready for the README."""
    config = result["config"]
    limit = config["time_limit_s"]
    families = config.get("families", ["points"])
    lines: list[str] = []
    for family in families:
        runs = [r for r in result["runs"] if r.get("family", "points") == family]
        if family != "points" or len(families) > 1:
            lines += ([""] if lines else []) + [f"{family}: {FAMILIES[family]}", ""]
        lines += _table(runs, config, grouped=family != "points")
    runs = result["runs"]
    for peer in config.get("peers", []):
        lines += ["", f"Best costs side by side with {peer}: {PEERS[peer]}", ""] + _side_by_side(runs, config, peer)
    for why in result.get("skipped", {}).values():
        lines += ["", why]
    machine = result["machine"]
    notes = [
        "",
        f"Median over seeds 1..{config['seeds']} of the time to a proof (all seeds proved), "
        f"else the median gap (bound - cost) / bound at the {limit:g} s limit with the "
        "number of seeds proved. Ratios: the baseline's median time over the method's, "
        "\">=\" when the baseline did not prove every seed (its unfinished runs count "
        "as the time limit).",
        f"Machine: {machine.get('cpu')}, {machine.get('cores')} cores, load average "
        f"{machine['load_before'][0]:.1f} before and {machine['load_after'][0]:.1f} after; "
        f"OR-Tools {machine.get('ortools')}, Python {machine.get('python')}. "
        f"Peak memory of one run: {max(r['peak_rss_mb'] for r in runs):.0f} MB.",
    ]
    return "\n".join(lines + notes)


def _table(runs: list[dict], config: dict, grouped: bool) -> list[str]:
    """One family's Markdown table; grouped families add the median node count."""
    limit = config["time_limit_s"]
    methods = config["methods"]
    head = ["points"] + (["nodes"] if grouped else []) + ["density"] + methods
    if BASELINE in methods:
        head += [f"{m} vs {BASELINE}" for m in methods if m != BASELINE]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    for size in config["sizes"]:
        rows = [r for r in runs if r["size"] == size]
        if not rows:
            continue
        cells = [str(size)]
        if grouped:
            cells.append(f"{statistics.median(r['nodes'] for r in rows):.0f}")
        cells.append(f"{statistics.median(r['density'] for r in rows):.2f}")
        sums = {m: summary(runs, size, m, limit) for m in methods}
        cells += [_cell(sums[m]) for m in methods]
        if BASELINE in methods:
            cells += [_ratio(sums[m], sums[BASELINE]) for m in methods if m != BASELINE]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def _side_by_side(runs: list[dict], config: dict, peer: str) -> list[str]:
    """Per size and seed: ``ours``'s best, gap to its bound and time used,
    the peer's best and time, and how far ``ours``'s best is above the peer's."""
    head = ["points", "seed", "ours best", "ours gap to own bound", "ours time", f"{peer} best",
            f"{peer} time", f"ours vs {peer}"]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    points = [r for r in runs if r.get("family", "points") == "points"]
    for size in config["sizes"]:
        for seed in range(1, config["seeds"] + 1):
            mine = [r for r in points if (r["size"], r["seed"], r["method"]) == (size, seed, "ours")]
            theirs = [r for r in points if (r["size"], r["seed"], r["method"]) == (size, seed, peer)]
            if not mine or not theirs:
                continue
            m, p = mine[0], theirs[0]
            gap = "-" if m["gap"] is None else f"{100 * m['gap']:.4f}%"
            lead = "-" if m["cost"] is None else f"{100 * (m['cost'] - p['cost']) / p['cost']:+.4f}%"
            best = "-" if m["cost"] is None else f"{m['cost']:.1f}"
            lines.append(f"| {size} | {seed} | {best} | {gap} | {_seconds(m['time_s'])} | {p['cost']:.1f} | "
                         f"{_seconds(p['time_s'])} | {lead} |")
    return lines


def _cell(s: dict | None) -> str:
    if s is None:
        return ""
    if s["proved"] == s["runs"]:
        return _seconds(s["median_time_s"])
    return f"gap {100 * s['median_gap']:.3g}% ({s['proved']}/{s['runs']} proved)"


def _seconds(t: float) -> str:
    return f"{t:.3f} s" if t < 1 else f"{t:.2f} s" if t < 10 else f"{t:.1f} s"


def _ratio(mine: dict | None, base: dict | None) -> str:
    """Speed-up against the baseline; gaps compared when neither proved."""
    if mine is None or base is None:
        return "-"
    if mine["proved"] < mine["runs"]:
        if base["proved"] < base["runs"] and mine["median_gap"] > 0 and base["median_gap"] > 0:
            r = base["median_gap"] / mine["median_gap"]
            return f"gap x{r:.3g} smaller" if r >= 1 else f"gap x{1 / r:.3g} larger"
        return "-"
    prefix = "" if base["proved"] == base["runs"] else ">= "
    return f"{prefix}x{base['median_time_s'] / max(mine['median_time_s'], 1e-6):.3g}"
