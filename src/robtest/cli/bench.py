"""``robtest bench NAME ...``: run one benchmark of :mod:`robtest.bench`.

Contract: :data:`BENCHMARKS` maps each name to its line of help, the
function adding its options and the one running it: parsing and printing
here, the measurement in ``robtest.bench``, imported only when it runs (so
that ``robtest bench --help`` loads no solver). A new benchmark is one entry.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from dataclasses import dataclass

from .args import positive_float, whole_number, worker_count

DESCRIPTION = "Run a benchmark; `robtest bench NAME --help` lists its options."


@dataclass(frozen=True)
class Benchmark:
    """One ``robtest bench`` subcommand."""

    help: str
    add_arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]


def add_arguments(p: argparse.ArgumentParser) -> None:
    sub = p.add_subparsers(dest="benchmark", metavar="NAME", required=True)
    for name, bench in BENCHMARKS.items():
        q = sub.add_parser(name, help=bench.help, description=bench.help)
        bench.add_arguments(q)
        q.add_argument("--force", action="store_true",
                       help="replace the files it writes even if robtest did not write them")
        q.set_defaults(bench_run=bench.run)


def run(args: argparse.Namespace) -> int:
    return int(args.bench_run(args) or 0)


# -- option types ---------------------------------------------------------------------------


def sizes(text: str) -> tuple[int, ...]:
    """``"10-16,20"`` -> ``(10, 11, ..., 16, 20)``: sizes or ranges low-high, each >= 2.

    Examples
    --------
    >>> sizes("10-12,20,11")
    (10, 11, 12, 20)
    """
    values: list[int] = []
    for part in text.split(","):
        part = part.strip()
        try:
            if "-" in part:
                low, high = (int(v) for v in part.split("-", 1))
                if low > high:
                    raise ValueError
                values.extend(range(low, high + 1))
            else:
                values.append(int(part))
        except ValueError:
            raise argparse.ArgumentTypeError(f"{part!r} is not a size or a range low-high") from None
    if min(values) < 2:
        raise argparse.ArgumentTypeError(f"every size must be >= 2, got {min(values)}")
    return tuple(sorted(set(values)))


def cutoffs(text: str) -> tuple[float, ...]:
    """``"20,0.1,5"`` -> ``(0.1, 5.0, 20.0)``: positive numbers of seconds.

    Examples
    --------
    >>> cutoffs("20,0.1,5")
    (0.1, 5.0, 20.0)
    """
    try:
        return tuple(sorted({positive_float(v) for v in text.split(",")}))
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(f"expected positive numbers separated by commas, got {text!r}") from None


def names_of(known) -> Callable[[str], tuple[str, ...]]:
    """The type of a comma-separated list of names among ``known``, at least one."""

    def parse(text: str) -> tuple[str, ...]:
        names = tuple(dict.fromkeys(n.strip() for n in text.split(",") if n.strip()))
        unknown = [n for n in names if n not in known]
        if unknown or not names:
            raise argparse.ArgumentTypeError(
                f"unknown {', '.join(unknown) or '(none)'}; known: {', '.join(known)}")
        return names

    return parse


# -- reach ----------------------------------------------------------------------------------


def reach_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--points", type=whole_number(2), default=1000, metavar="N", help="points (default 1000)")
    p.add_argument("--zones", type=whole_number(1), default=20, metavar="K",
                   help="zones, robot included (default 20)")
    p.add_argument("--seed", type=whole_number(0), default=1, metavar="S", help="scene seed (default 1)")
    p.add_argument("--baseline-pairs", type=whole_number(1), default=1500, metavar="P",
                   help="pairs timed in the per-pair Python loop (default 1500)")
    p.add_argument("--repeat", type=whole_number(1), default=3, metavar="R",
                   help="builds of each kind, the best kept (default 3)")
    p.add_argument("--json", metavar="FILE", help="also write the figures as JSON")


def bench_reach(args: argparse.Namespace) -> int:
    from ..bench.reach import measure, report
    from ..io import json_text, write_outputs

    figures = measure(args.points, args.zones, args.seed, args.baseline_pairs, args.repeat)
    print(report(figures))
    if args.json:
        write_outputs({args.json: json_text(figures)}, force=args.force)
    return 0


# -- search ---------------------------------------------------------------------------------


def search_arguments(p: argparse.ArgumentParser) -> None:
    from ..bench.search import FAMILIES, METHODS, PEERS

    p.add_argument("--sizes", type=sizes, metavar="N,N,...",
                   help="numbers of points (default 15,50,100,200,300,1000)")
    p.add_argument("--seeds", type=whole_number(1), metavar="K", help="seeds 1..K per size (default 3)")
    p.add_argument("--time-limit", type=positive_float, metavar="S",
                   help="time limit of each search, seconds (default 60)")
    p.add_argument("--methods", type=names_of(tuple(METHODS)), metavar="M,M,...",
                   help=f"methods among {', '.join(METHODS)} (default all)")
    p.add_argument("--families", type=names_of(tuple(FAMILIES)), metavar="F,F,...",
                   help=f"instance families among {', '.join(FAMILIES)} (default points)")
    p.add_argument("--peer", dest="peers", action="append", choices=tuple(PEERS), metavar="NAME",
                   help=f"also run a peer program side by side ({'; '.join(f'{k}: {v}' for k, v in PEERS.items())});"
                        " skipped with a message when it is not installed; may be repeated")
    p.add_argument("--quick", action="store_true", help="sizes 15,50, 2 seeds, 5 s (about a minute)")
    p.add_argument("--json", metavar="FILE", help="also write every run as JSON")


def search_config(args: argparse.Namespace):
    """The :class:`~robtest.bench.search.SearchBenchConfig` the options ask for (``--quick`` first)."""
    from ..bench.search import QUICK, SearchBenchConfig

    base = QUICK if args.quick else SearchBenchConfig()
    return SearchBenchConfig(
        sizes=args.sizes or base.sizes,
        seeds=args.seeds or base.seeds,
        time_limit_s=args.time_limit or base.time_limit_s,
        methods=args.methods or base.methods,
        families=args.families or base.families,
        peers=tuple(dict.fromkeys(args.peers or ())),
    )


def bench_search(args: argparse.Namespace) -> int:
    from ..bench.search import report, run_benchmark, run_line
    from ..io import json_text, write_outputs

    result = run_benchmark(search_config(args), on_run=lambda record: print(run_line(record), flush=True),
                           on_skip=lambda why: print(why, flush=True))
    print(report(result))
    if args.json:
        write_outputs({args.json: json_text(result)}, force=args.force)
    return 0


# -- paper ----------------------------------------------------------------------------------


def paper_arguments(p: argparse.ArgumentParser) -> None:
    from ..bench.paper import METHODS

    p.add_argument("--sizes", type=sizes, help="numbers of points, e.g. 10-16,20,30,50,100")
    p.add_argument("--runs", type=whole_number(1), help="random clouds per size (default 10)")
    p.add_argument("--timeout", type=positive_float, help="Table I time-out per search, s (default 60)")
    p.add_argument("--cutoffs", type=cutoffs, help="Fig. 7 cutoffs, s (default 0.1,0.5,1,5,10,20)")
    p.add_argument("--methods", type=names_of(tuple(METHODS)), help=f"of {','.join(METHODS)} (default both)")
    p.add_argument("-o", "--output", default="robtest-bench-paper",
                   help="folder for runs.json, tables and plot; an existing one is resumed")
    p.add_argument("--quick", action="store_true", help="sizes 10-12, 2 runs, 2 s time-out: under a minute")
    where = p.add_mutually_exclusive_group()
    where.add_argument("-j", "--jobs", type=worker_count, metavar="N",
                       help="run the runs as campaign tasks on an embedded dask cluster of N worker "
                            "processes (needs robtest[campaign]); default: one after the other")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="run them on the existing dask cluster at ADDRESS (tcp://host:8786)")
    p.add_argument("--retry-failed", action="store_true",
                   help="with -j or --scheduler: run again the runs the folder's store holds as failed")


def paper_config(args: argparse.Namespace):
    """The :class:`~robtest.bench.paper.PaperConfig` the options ask for (``--quick`` first)."""
    from ..bench.paper import QUICK, PaperConfig

    base = QUICK if args.quick else PaperConfig()
    return PaperConfig(
        sizes=args.sizes or base.sizes,
        runs=args.runs or base.runs,
        timeout_s=args.timeout or base.timeout_s,
        cutoffs_s=args.cutoffs or base.cutoffs_s,
        methods=args.methods or base.methods,
    )


def bench_paper(args: argparse.Namespace) -> int:
    from ..bench.paper import paper_figures, run_paper, table1_markdown, table1_rows
    from .progress import CampaignLine, StepBar

    config = paper_config(args)
    on_cluster = args.jobs is not None or args.scheduler is not None
    if on_cluster:
        from ..campaign import ClusterOptions
        from ..campaign.engine import distributed

        distributed()  # say how to install it before measuring anything
        line = CampaignLine()
        options = {"cluster": ClusterOptions(jobs=args.jobs, scheduler=args.scheduler),
                   "retry_failed": args.retry_failed, "on_progress": line.update,
                   "on_cluster": line.cluster}
    else:
        if args.retry_failed:
            from ..errors import BenchConfigError

            raise BenchConfigError("--retry-failed: only with -j or --scheduler (the serial loop records no failures)")
        line = StepBar()
        options = {"on_step": line}
    try:
        result = run_paper(config, args.output, **options, force=args.force)
    except KeyboardInterrupt:
        line.close()
        print(f"robtest bench paper: interrupted; the runs measured are in {args.output}/, "
              "run the same command to resume", file=sys.stderr)
        return 130
    finally:
        line.close()
    figures = paper_figures()
    print(table1_markdown(table1_rows(result.runs, config, figures), config, figures))
    print(f"{result.new_runs} new runs, {len(result.runs) - result.new_runs} reused; "
          f"written to {args.output}/: " + ", ".join(p.name for p in result.files))
    for label, error in result.failures:
        print(f"failed: {label}: {error}", file=sys.stderr)
    return 1 if result.failures else 0


# -- implicit -------------------------------------------------------------------------------


def implicit_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--points", type=whole_number(10), default=100, help="points of the instance (default 100)")
    p.add_argument("--seed", type=whole_number(0), default=1, help="instance seed (default 1)")
    p.add_argument("--repeat", type=whole_number(1), default=3, help="runs per timing, best kept (default 3)")


def bench_implicit(args: argparse.Namespace) -> int:
    from ..bench.implicit import format_report, measure

    print(format_report(measure(args.points, args.seed, args.repeat)))
    return 0


# -- check --------------------------------------------------------------------------------


def check_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--rows", type=whole_number(1000), default=2_000_000, metavar="N",
                   help="samples in the log (default 2,000,000: 5.6 hours at 10 ms)")
    p.add_argument("--seed", type=whole_number(0), default=1, metavar="S", help="plan seed (default 1)")
    p.add_argument("--repeat", type=whole_number(1), default=2, metavar="R",
                   help="runs of each process, the best kept (default 2)")
    p.add_argument("--arm", metavar="NAME",
                   help="make the plan with this catalog OPW arm: the log has joints, check "
                        "times the arm's motion and judges the joints")
    p.add_argument("--json", metavar="FILE", help="also write the figures as JSON")


def bench_check(args: argparse.Namespace) -> int:
    from ..bench.check import measure, report
    from ..io import json_text, write_outputs

    figures = measure(args.rows, args.seed, args.repeat, args.arm)
    print(report(figures))
    if args.json:
        write_outputs({args.json: json_text(figures)}, force=args.force)
    return 0


# -- picture ------------------------------------------------------------------------------


def picture_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--points", type=sizes, default=(14, 300, 1000), metavar="N,N,...",
                   help="sizes to draw (default 14,300,1000)")
    p.add_argument("--seed", type=whole_number(0), default=1, help="random cell seed (default 1)")
    p.add_argument("--repeat", type=whole_number(1), default=2, help="best of this many runs (default 2)")
    p.add_argument("--baseline-up-to", type=whole_number(0), default=300, metavar="N",
                   help="draw everything as the baseline up to N points (default 300)")
    p.add_argument("--no-report", action="store_true", help="leave the HTML report out")
    p.add_argument("--json", metavar="FILE", help="write the figures as JSON here")


def bench_picture(args: argparse.Namespace) -> int:
    import os
    from dataclasses import asdict

    from ..bench.picture import format_report, measure
    from ..io import json_text, write_outputs

    timings = measure(args.points, args.seed, args.repeat, args.baseline_up_to, not args.no_report)
    load = os.getloadavg()
    print(format_report(timings, load))
    if args.json:
        write_outputs({args.json: json_text({"robtest": 1, "load_average": list(load),
                                             "sizes": [asdict(t) for t in timings]})})
    return 0


# -- kinematics -------------------------------------------------------------------------


def kinematics_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--arm", default="abb_irb2400", help="catalog arm (default abb_irb2400)")
    p.add_argument("--points", type=sizes, default=(100, 300), metavar="N,N,...",
                   help="cell sizes (default 100,300)")
    p.add_argument("--seed", type=whole_number(0), default=1, metavar="S", help="cell seed (default 1)")
    p.add_argument("--speed", type=positive_float, default=1000.0, metavar="MM_S",
                   help="programmed TCP speed, mm/s (default 1000, RAPID v1000)")
    p.add_argument("--compare", type=whole_number(0), default=1000, metavar="M",
                   help="moves of the first cell checked by sampling (default 1000)")
    p.add_argument("--ik-targets", type=whole_number(1), default=100_000, metavar="K",
                   help="poses in the IK batch (default 100000)")
    p.add_argument("--plan-points", type=whole_number(0), default=100, metavar="N",
                   help="points of the plan with the arm (default 100; 0: no plan)")
    p.add_argument("--plan-time-limit", type=positive_float, default=30.0, metavar="S",
                   help="the plan's time limit, its graph included (default 30)")
    p.add_argument("--json", metavar="FILE", help="also write the figures as JSON")


def bench_kinematics(args: argparse.Namespace) -> int:
    from ..bench.kinematics import measure, report
    from ..io import json_text, write_outputs

    figures = measure(args.arm, args.points, args.seed, args.speed, args.compare, args.ik_targets,
                      args.plan_points, args.plan_time_limit)
    print(report(figures))
    if args.json:
        write_outputs({args.json: json_text(figures)}, force=args.force)
    return 0


# -- collide ----------------------------------------------------------------------------


def collide_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--points", type=sizes, default=(100, 300), metavar="N,N,...",
                   help="cell sizes (default 100,300)")
    p.add_argument("--seed", type=whole_number(0), default=1, metavar="S", help="cell seed (default 1)")
    p.add_argument("--compare", type=whole_number(0), default=200, metavar="M",
                   help="paths of the first cell checked by sampling (default 200)")
    p.add_argument("--json", metavar="FILE", help="also write the figures as JSON")


def bench_collide(args: argparse.Namespace) -> int:
    from ..bench.collide import measure, report
    from ..io import json_text, write_outputs

    figures = measure(args.points, args.seed, args.compare)
    print(report(figures))
    if args.json:
        write_outputs({args.json: json_text(figures)}, force=args.force)
    return 0


# -- campaign ---------------------------------------------------------------------------


def campaign_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scenes", type=whole_number(1), help="small cells planned (default 100)")
    p.add_argument("--workers", type=worker_count, help="worker processes (default 2)")
    p.add_argument("--solver-workers", type=worker_count, help="CP-SAT threads per task (default 1)")
    p.add_argument("--graph-points", type=whole_number(2), help="points of the large graph (default 10000)")
    p.add_argument("--no-graph", action="store_true", help="leave the large graph out")
    p.add_argument("--quick", action="store_true", help="20 cells and a 2,000-point graph")
    p.add_argument("--json", metavar="FILE", help="write the figures here")


def bench_campaign(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from ..bench.campaign import QUICK, CampaignBenchConfig, bench_campaign as measure, report_markdown
    from ..io import json_text, write_outputs

    config = QUICK if args.quick else CampaignBenchConfig()
    changes = {k: v for k, v in {"scenes": args.scenes, "workers": args.workers,
                                 "solver_workers": args.solver_workers,
                                 "graph_points": args.graph_points}.items() if v is not None}
    figures = measure(replace(config, **changes), graph=not args.no_graph)
    print(report_markdown(figures), end="")
    if args.json:
        write_outputs({args.json: json_text(figures)}, force=args.force)
    return 0


# -- suite ------------------------------------------------------------------------------


def suite_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--points", type=whole_number(3), metavar="N", help="points of the K case (default 100)")
    p.add_argument("-k", type=whole_number(1), metavar="K", help="trajectories (default 5)")
    p.add_argument("--time-limit", type=positive_float, metavar="S", help="the K case's suite search (default 30)")
    p.add_argument("--cover-points", type=whole_number(3), metavar="N",
                   help="points of the until-covered case (default 300)")
    p.add_argument("--cover-time-limit", type=positive_float, metavar="S",
                   help="the until-covered case's search (default 300)")
    p.add_argument("--seed", type=int, metavar="S", help="instance seed (default 1)")
    p.add_argument("--quick", action="store_true", help="50 and 100 points, 10 s and 30 s")
    p.add_argument("--json", metavar="FILE", help="also write the figures as JSON")


def bench_suite(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from ..bench.suite import QUICK, SuiteBenchConfig, measure, report
    from ..io import json_text, write_outputs

    config = QUICK if args.quick else SuiteBenchConfig()
    changes = {"points": args.points, "k": args.k, "time_limit_s": args.time_limit,
               "cover_points": args.cover_points, "cover_time_limit_s": args.cover_time_limit,
               "seed": args.seed}
    figures = measure(replace(config, **{key: v for key, v in changes.items() if v is not None}))
    print(report(figures))
    if args.json:
        write_outputs({args.json: json_text(figures)})
    return 0


#: Benchmark name -> Benchmark, in the order ``robtest bench --help`` lists them.
BENCHMARKS: dict[str, Benchmark] = {
    "reach": Benchmark("segment-zone tests per second of the graph build, against a per-pair loop",
                       reach_arguments, bench_reach),
    "search": Benchmark("trajectory search on the paper's kind of instance", search_arguments, bench_search),
    "paper": Benchmark("the paper's Table I and Fig. 7, side by side with its figures",
                       paper_arguments, bench_paper),
    "implicit": Benchmark("refutations per second for implicit zones", implicit_arguments, bench_implicit),
    "check": Benchmark("robtest check on a 2,000,000-row log: time and memory against pandas reading it",
                       check_arguments, bench_check),
    "kinematics": Benchmark("IK targets and certified moves per second on an arm, against a sampled check; "
                            "the configuration graph and a plan with the arm",
                            kinematics_arguments, bench_kinematics),
    "collide": Benchmark("the arm's links and mesh zones: node arcs decided per second at 100 and 300 points "
                         "on a cell of 10 zones and 2 meshes, against a sampled check",
                         collide_arguments, bench_collide),
    "campaign": Benchmark("a campaign on 2 workers against the serial loop; a 10,000-point graph in row ranges",
                          campaign_arguments, bench_campaign),
    "picture": Benchmark("the plan picture, graph picture and HTML report at 14, 300 and 1,000 points, "
                         "against everything drawn", picture_arguments, bench_picture),
    "suite": Benchmark("test suites: 100 points, K = 5, coverage and quality against robtest plan "
                       "run K times; 300 points until covered, the count against its lower bound",
                       suite_arguments, bench_suite),
}
