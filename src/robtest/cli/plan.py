"""``robtest plan``: search the trajectory of maximum cost in a scene.

Exit status 0 with a trajectory (or none found in time), 1 when the search
proved that no trajectory meets the constraints, 2 on bad input.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..emit import DEFAULT_TARGETS, EMITTERS, default_targets
from ..emit.options import LABEL_CHOICES, MOVE_CHOICES, REPORT_NAME
from ..solve import SOLVERS
from .args import non_negative_float, positive_float, whole_number, worker_count

DESCRIPTION = (
    "Build the reachability graph of SCENE and find the trajectory of maximum cost "
    "within the time contract. Options override the scene's search section. Exit status "
    "1 when no trajectory can meet the constraints (proved), 2 on bad input."
)

#: Points of a long path the summary shows (the result file has them all).
SUMMARY_PATH_POINTS = 16


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scene", metavar="SCENE", help="scene file (YAML or JSON)")
    p.add_argument("--json", metavar="FILE", help="write the result file here")
    p.add_argument("-o", "--output-dir", metavar="DIR",
                   help="write the result file, graph file, programs and a picture into DIR")
    p.add_argument("--target", type=targets, metavar="LIST",
                   help=f"programs to write with -o, comma-separated: {', '.join(EMITTERS)} "
                        f"(default: the arm's vendor's language; {','.join(DEFAULT_TARGETS)} without an arm)")
    p.add_argument("--force", action="store_true",
                   help="replace files (FILE, or in DIR) that robtest did not write")
    p.add_argument("--report", nargs="?", const="", metavar="FILE",
                   help=f"write the HTML report here (with -o and no FILE: DIR/{REPORT_NAME}); "
                        "needs robtest[report]")
    p.add_argument("--labels", choices=LABEL_CHOICES, default="auto",
                   help="picture: name every point, none, or (auto) all of a few and else the ends")
    p.add_argument("--moves", choices=MOVE_CHOICES, default="auto",
                   help="picture: draw the reachable moves, not, or (auto) when few enough to see")
    p.add_argument("--time-limit", type=positive_float, metavar="S", help="time contract in seconds")
    p.add_argument("--start", metavar="P", help="the trajectory starts at point P")
    p.add_argument("--end", metavar="P", help="the trajectory ends at point P")
    p.add_argument("--min-cost", type=non_negative_float, metavar="C", help="nothing cheaper is wanted")
    p.add_argument("--max-visits", type=whole_number(1), metavar="K", help="visits allowed per point (1: loop-free)")
    p.add_argument("--solver", choices=sorted(SOLVERS), default="cpsat", help="search method (default cpsat)")
    p.add_argument("--workers", type=worker_count, metavar="N", help="solver threads (default: what measures best)")
    p.add_argument("--deterministic", action="store_true", help="same input, same output byte for byte")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress line and no summary")


def run(args: argparse.Namespace) -> int:
    from ..scene.load import load_scene

    scene = load_scene(args.scene)  # first: a bad scene is told before the rest is loaded
    for warning in scene.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    from ..emit.outputs import GRAPH_NAME, OUTPUT_SET, output_dir_files, output_names
    from ..graph.model import Graph
    from ..interrupt import stop_on_interruption
    from ..io import check_outputs, write_outputs
    from ..limits import require_disk
    from ..plan import check_request, plan_scene, search_spec_with
    from .progress import ProgressLine, Steps

    search = search_spec_with(
        scene.search,
        start=args.start,
        end=args.end,
        min_cost=args.min_cost,
        max_visits=args.max_visits,
        time_limit_s=args.time_limit,
    )
    chosen = args.target or default_targets(scene.arm)
    check_request(scene, search, chosen if args.output_dir else ())  # before searching, located
    report_file = _report_file(args)  # refusals before searching, not after
    folders = [args.output_dir] if args.output_dir else []
    guard = {"force": args.force, "folders": folders, "inputs": [args.scene]}
    paths = [p for p in (args.json, report_file) if p]
    if args.output_dir:
        names = output_names(scene.program.module, chosen) + ([REPORT_NAME] if report_file == "" else [])
        paths += output_dir_files(args.output_dir, dict.fromkeys(names))
    check_outputs(paths, **guard)
    if args.output_dir:
        require_disk(Path(args.output_dir) / GRAPH_NAME, Graph.file_bytes(scene.names),
                     f"the graph file of {len(scene.names)} points")
    line = ProgressLine(enabled=not args.quiet)
    # Ctrl-C or SIGTERM: the search returns its best so far, which is written
    # whole before the command ends with 130 or 143 (a second one stops at once).
    with stop_on_interruption() as stop:
        try:
            plan, graph = plan_scene(
                scene,
                search,
                solver=args.solver,
                deterministic=args.deterministic,
                workers=args.workers,
                on_progress=line.update,
                stop=stop,
            )
        finally:
            line.close()
        steps = Steps(enabled=not args.quiet)
        files = {}
        if plan.path or not plan.interrupted:  # interrupted before any trajectory: nothing to keep
            files = _files(args, chosen, plan, graph, scene, report_file, steps)
        with steps("writing"):
            written = write_outputs(files, **guard, output_set=OUTPUT_SET if folders else None)
        if not args.quiet:
            print(summary(plan, steps.seconds))
            for path in written:
                print(f"wrote {path}")
    if plan.status == "infeasible":
        print(f"robtest plan: {infeasible_message(plan)}", file=sys.stderr)
        return 1
    if graph is None:
        print(f"robtest plan: {unbuilt_message(plan)}", file=sys.stderr)
    return 0


def unbuilt_message(plan) -> str:
    """Why status ``unknown`` came without a search: the graph needs longer than the time limit."""
    stats = plan.stats
    share = stats["graph_pairs_done"] / stats["graph_pairs"]
    what = stats.get("graph_stage", "pairs")
    # with an arm the estimate covers the stages up to the one the build stopped in, not those after it
    alone = "" if what == "pairs" else f" up to its {what}"
    return (f"unknown: the graph alone needs about {stats['graph_estimate_s']:.0f} s here{alone}, more than "
            f"the time limit of {_number(plan.search.time_limit_s)} s: its build stopped after "
            f"{share:.0%} of its {stats['graph_pairs']} {what} ({stats['graph_s']:.1f} s); give a "
            "--time-limit above that, or use fewer points")


def infeasible_message(plan) -> str:
    """Why status 1: the constraints no trajectory meets, and that it is proved."""
    spec = plan.search
    wanted = []
    if spec.start is not None:
        wanted.append(f"starts at {spec.start!r}")
    if spec.end is not None:
        wanted.append(f"ends at {spec.end!r}")
    if spec.min_cost > 0:
        wanted.append(f"costs at least {_number(spec.min_cost)}")
    wanted.append(f"visits no point more than {spec.max_visits} time{'s' if spec.max_visits > 1 else ''}")
    bound = f" (none costs more than {_number(plan.bound)})" if plan.bound is not None else ""
    return (f"infeasible: no trajectory of {plan.scene!r} " + ", ".join(wanted)
            + f"; the {plan.solver} search proved it{bound}")


def _number(value: float) -> str:
    return f"{value:.3f}".rstrip("0").rstrip(".")


def summary(plan, outputs: dict[str, float] | None = None) -> str:
    """A few readable lines: status, cost, bound, gap, path, graph, times (and, given
    ``outputs``: step -> seconds, the time spent after the search)."""
    lines = [f"{plan.scene}: {plan.status} ({plan.solver})"
             + (", interrupted: the best trajectory so far" if plan.interrupted else "")]
    if plan.cost is not None:
        lines.append(f"  cost   {plan.cost:.3f}")
    if plan.bound is not None:
        gap = f"  gap {plan.gap:.2%}" if plan.gap is not None else ""
        lines.append(f"  bound  {plan.bound:.3f}{gap}")
    if plan.path:
        shown = list(plan.path)
        if len(shown) > SUMMARY_PATH_POINTS:
            hidden = len(shown) - SUMMARY_PATH_POINTS
            shown = shown[: SUMMARY_PATH_POINTS - 3] + [f"... {hidden} more ..."] + shown[-3:]
        lines.append(f"  path   {' -> '.join(shown)}  ({len(plan.path) - 1} moves)")
    lines.append(
        f"  graph  {plan.graph_points} points, {plan.graph_arcs} arcs, density {plan.graph_density:.3f}"
    )
    joints = [w.joints for w in plan.waypoints if w.joints is not None]
    if plan.arm is not None and joints:
        axis1 = [q[0] for q in joints]
        lines.append(f"  arm    {plan.arm}: joints at every waypoint, each move re-checked; axis 1 from "
                     f"{min(axis1):.1f} to {max(axis1):.1f} deg")
    lines.append(f"  time   reach {plan.reach_s:.3f} s, search {plan.solve_s:.3f} s, total {plan.total_s:.3f} s")
    if outputs:
        lines.append("  output " + ", ".join(f"{step} {s:.3f} s" for step, s in outputs.items()))
    return "\n".join(lines)


def _files(args, chosen, plan, graph, scene, report_file, steps) -> dict:
    """Path -> content of every file the options ask for (``chosen``: the program targets)."""
    from ..emit.options import PictureOptions
    from ..emit.outputs import output_dir_files, plan_outputs
    from ..io import json_bytes

    files = {}
    if args.json:
        files[args.json] = json_bytes(plan.to_dict(deterministic=args.deterministic))
    outputs = {}
    if args.output_dir:
        outputs = plan_outputs(plan, graph, scene, chosen, deterministic=args.deterministic,
                               picture=PictureOptions(args.labels, args.moves), steps=steps)
    if report_file is not None and graph is not None:
        from ..report import report_html

        with steps("report"):
            page = report_html(plan, scene, graph, deterministic=args.deterministic)
        if report_file == "":
            outputs[REPORT_NAME] = page
        else:
            files[report_file] = page
    if args.output_dir:
        files.update(output_dir_files(args.output_dir, outputs))
    return files


def _report_file(args: argparse.Namespace) -> str | None:
    """None: no report; "": the report in the -o folder; else its file."""
    if args.report is None:
        return None
    if args.report == "" and not args.output_dir:
        from ..errors import OutputError

        raise OutputError("--report needs a FILE (or -o DIR, where it is written as "
                          f"{REPORT_NAME})")
    from ..report import require_plotly

    require_plotly()  # before the search: a missing extra is said at once
    return args.report


def targets(text: str) -> tuple[str, ...]:
    """``--target``: ``"urscript, rapid"`` -> ``("urscript", "rapid")``, known names, no repeats.

    Examples
    --------
    >>> targets("urscript, rapid,urscript")
    ('urscript', 'rapid')
    """
    names = [part.strip() for part in text.split(",") if part.strip()]
    known = ", ".join(sorted(EMITTERS))
    if not names:
        raise argparse.ArgumentTypeError(f"no target given (known: {known})")
    unknown = [name for name in names if name not in EMITTERS]
    if unknown:
        raise argparse.ArgumentTypeError(f"unknown target {unknown[0]!r} (known: {known})")
    return tuple(dict.fromkeys(names))
