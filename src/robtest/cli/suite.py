"""``robtest suite``: several diverse trajectories that together cover the cell.

Exit status 0 with a suite (or none found in time), 1 when the search
proved that no trajectory meets the constraints, 2 on bad input.
"""

from __future__ import annotations

import argparse
import sys

from ..emit import DEFAULT_TARGETS, EMITTERS, default_targets
from ..scene.suite import COVER_KINDS, MAX_TRAJECTORIES
from .args import non_negative_float, positive_float, whole_number, worker_count
from .plan import SUMMARY_PATH_POINTS, targets

DESCRIPTION = (
    "Build the reachability graph of SCENE and choose K trajectories (or, with --until-covered, "
    "as many as it takes) that together cover the most of the cell: its moves weighted by "
    "cost by default, each trajectory loop-free within the scene's constraints and at least "
    "--min-quality of the best single trajectory's cost. Says what each adds, the coverage "
    "reached and a proved bound on it. Options override the scene's suite and search sections; "
    "the time contract is suite.time_limit, else search.time_limit. Exit status 1 when no "
    "trajectory can meet the constraints (proved), 2 on bad input."
)

#: Trajectories the summary lists (the suite file has them all).
SUMMARY_TRAJECTORIES = 20


def share(text: str) -> float:
    """``--until-covered``: a share in (0, 1].

    Examples
    --------
    >>> share("0.95")
    0.95
    """
    value = positive_float(text)
    if value > 1:
        raise argparse.ArgumentTypeError(f"must be a share in (0, 1], got {text}")
    return value


def quality(text: str) -> float:
    """``--min-quality``: a share in [0, 1]."""
    value = non_negative_float(text)
    if value > 1:
        raise argparse.ArgumentTypeError(f"must be a share in [0, 1], got {text}")
    return value


def _count(text: str) -> int:
    value = whole_number(1)(text)
    if value > MAX_TRAJECTORIES:
        raise argparse.ArgumentTypeError(f"must be <= {MAX_TRAJECTORIES}, got {value}")
    return value


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scene", metavar="SCENE", help="scene file (YAML or JSON)")
    how = p.add_mutually_exclusive_group()
    how.add_argument("-k", "--trajectories", type=_count, metavar="K",
                     help="trajectories in the suite (default: the scene's suite section, else 3)")
    how.add_argument("--until-covered", type=share, nargs="?", const=1.0, metavar="SHARE",
                     help="as many trajectories as it takes to cover every reachable item, or "
                          "SHARE of them (e.g. 0.95); the count comes with a proved lower bound")
    p.add_argument("--cover", choices=COVER_KINDS,
                   help="what to cover: moves (default; a move and its reverse once, weighted by "
                        "cost), directed-moves, points, zones (moves passing within --near of a "
                        "zone) or configurations (an arm's)")
    p.add_argument("--near", type=positive_float, metavar="MM",
                   help="--cover zones: a move passing this close to a zone counts (default 100)")
    p.add_argument("--min-quality", type=quality, metavar="Q",
                   help="each trajectory costs at least Q times the best single one's proved "
                        "optimum, else its bound (default 0.9; 0 with --until-covered)")
    p.add_argument("--json", metavar="FILE", help="write the suite file here")
    p.add_argument("-o", "--output-dir", metavar="DIR",
                   help="write the suite file, each trajectory's result file and programs, and "
                        "the graph file into DIR")
    p.add_argument("--target", type=targets, metavar="LIST",
                   help=f"programs to write with -o, comma-separated: {', '.join(EMITTERS)} "
                        f"(default: the arm's vendor's language; {','.join(DEFAULT_TARGETS)} without an arm)")
    p.add_argument("--force", action="store_true",
                   help="replace files (--json FILE, or in DIR) that robtest did not write")
    p.add_argument("--time-limit", type=positive_float, metavar="S",
                   help="time contract of the whole suite, seconds")
    p.add_argument("--start", metavar="P", help="every trajectory starts at point P")
    p.add_argument("--end", metavar="P", help="every trajectory ends at point P")
    p.add_argument("--min-cost", type=non_negative_float, metavar="C", help="nothing cheaper is wanted")
    p.add_argument("--max-visits", type=whole_number(1), metavar="K",
                   help="visits allowed per point (1: loop-free)")
    p.add_argument("--workers", type=worker_count, metavar="N", help="CP-SAT threads")
    p.add_argument("--deterministic", action="store_true", help="same input, same output byte for byte")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress line and no summary")


def run(args: argparse.Namespace) -> int:
    from ..scene.load import load_scene

    scene = load_scene(args.scene)  # first: a bad scene is told before the rest is loaded
    from ..emit.outputs import OUTPUT_SET, output_dir_files
    from ..io import check_outputs, json_text, write_outputs
    from ..plan import search_spec_with
    from ..suite import check_suite_request, suite_scene, suite_spec_with
    from ..suite.programs import suite_output_names, suite_outputs
    from .progress import ProgressLine

    search = search_spec_with(scene.search, start=args.start, end=args.end, min_cost=args.min_cost,
                              max_visits=args.max_visits)
    spec = suite_spec_with(scene.suite, trajectories=args.trajectories,
                           until_covered=args.until_covered, cover=args.cover, near_mm=args.near,
                           min_quality=args.min_quality, time_limit_s=args.time_limit)
    chosen = args.target or default_targets(scene.arm)
    check_suite_request(scene, spec, search, chosen if args.output_dir else ())
    folders = [args.output_dir] if args.output_dir else []
    guard = {"force": args.force, "folders": folders, "inputs": [args.scene]}
    paths = [args.json] if args.json else []
    if args.output_dir:
        count = None if spec.until_covered is not None else (spec.trajectories or 3)
        names = suite_output_names(scene.program.module, count, chosen)
        paths += output_dir_files(args.output_dir, dict.fromkeys(names))
    check_outputs(paths, **guard)  # refused before the search
    line = ProgressLine(enabled=not args.quiet)
    try:
        suite, graph = suite_scene(scene, spec, search, deterministic=args.deterministic,
                                   workers=args.workers, on_progress=line.update)
    finally:
        line.close()
    files = {}
    if args.json:
        files[args.json] = json_text(suite.to_dict(deterministic=args.deterministic))
    if args.output_dir:
        outputs = suite_outputs(suite, graph, scene.program.module, chosen, args.deterministic)
        files.update(output_dir_files(args.output_dir, outputs))
    written = write_outputs(files, **guard, output_set=OUTPUT_SET if folders else None)
    if not args.quiet:
        print(summary(suite))
        for path in written:
            print(f"wrote {path}")
    if suite.status == "infeasible":
        print(f"robtest suite: infeasible: no trajectory of {suite.scene!r} meets the constraints "
              "(the cpsat search proved it)", file=sys.stderr)
        return 1
    return 0


def _number(value: float) -> str:
    return f"{value:,.3f}"


def summary(suite) -> str:
    """A few readable lines: status, coverage and bound, quality, each trajectory, diversity, times."""
    c = suite.coverage
    count = len(suite.trajectories)
    unit = "directed moves" if c.cover == "directed-moves" else "moves"
    lines = [f"{suite.scene}: {suite.status} suite of {count} trajector{'y' if count == 1 else 'ies'} "
             f"(cover {c.cover}; {suite.method})"]
    share_ = c.moves / c.reachable if c.reachable else 0.0
    lines.append(f"  coverage  {c.moves:,} of {c.reachable:,} {unit} ({share_:.1%}), at most {c.bound:,} "
                 f"({c.bound_by}); weight {_number(c.weight)} of at most {_number(c.weight_bound)} "
                 f"({c.weight_bound_by})")
    if c.cover not in ("moves", "directed-moves"):
        lines.append(f"  {c.cover:<9} {c.items:,} of {c.items_reachable:,}, at most {c.items_bound:,}")
    for name, (covered, near) in c.zones.items():
        lines.append(f"    {name}: {covered} of {near} moves near it")
    u = suite.until_covered
    if u is not None:
        proved = " (proved fewest)" if u.lower_bound is not None and u.count <= u.lower_bound else ""
        lower = "none can" if u.lower_bound is None else f"at least {u.lower_bound}"
        lines.append(f"  count     {u.count} for {u.share:.0%} of the items ({lower}){proved}; "
                     f"{'reached' if u.reached else 'not reached'}: {u.covered_share:.1%}")
    q = suite.quality
    if q.reference != "none":
        lines.append(f"  quality   each >= {q.min_quality:.0%} of the {q.reference} "
                     f"{_number(q.value)} (threshold {_number(q.threshold)})")
    for k, (plan, added) in enumerate(zip(suite.trajectories, suite.added), start=1):
        if k > SUMMARY_TRAJECTORIES:
            lines.append(f"  ... {count - SUMMARY_TRAJECTORIES} more trajectories in the suite file")
            break
        shown = list(plan.path)
        if len(shown) > SUMMARY_PATH_POINTS:
            shown = shown[:SUMMARY_PATH_POINTS - 3] + [f"... {len(shown) - SUMMARY_PATH_POINTS} more ..."] + shown[-3:]
        quality_ = f" ({added.quality:.1%})" if added.quality is not None else ""
        new = unit if added.moves != 1 else unit[:-1]
        lines.append(f"  {k:>3}  cost {_number(added.cost)}{quality_}, adds {added.moves} {new}: "
                     f"{' -> '.join(shown)}  ({len(plan.path) - 1} moves)")
    d = suite.diversity
    if d.max_share is not None:
        apart = f", nearest pair {d.min_hausdorff_mm:.1f} mm apart" if d.min_hausdorff_mm is not None else ""
        lines.append(f"  diversity largest share {d.max_share:.2f}, mean distance {d.mean_distance:.2f}{apart}")
    if suite.stopped:
        lines.append(f"  stopped   {suite.stopped}")
    lines.append(f"  graph     {suite.graph_points} points, {suite.graph_arcs} arcs, "
                 f"density {suite.graph_density:.3f}")
    lines.append(f"  time      reach {suite.reach_s:.3f} s, search {suite.solve_s:.3f} s, "
                 f"total {suite.total_s:.3f} s")
    return "\n".join(lines)
