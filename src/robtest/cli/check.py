"""``robtest check``: judge an execution log against a plan.

Exit status: 0 every move passes, 1 some move fails, 2 bad input.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..check.compare import (
    ALIGNMENTS,
    DEFAULT_ARRIVAL_MARGIN_MM,
    DEFAULT_JOINT_LIMIT_MARGIN_DEG,
    DEFAULT_MAX_DELAY_S,
    DEFAULT_MAX_DEVIATION_MM,
    DEFAULT_MAX_JOINT_DEVIATION_DEG,
    DEFAULT_MAX_JOINT_NOISE_DEG,
    DEFAULT_MAX_JOINT_SPEED_PCT,
    DEFAULT_REACH_RADIUS_MM,
    TIMINGS,
    check_execution,
    thresholds_for,
)
from ..check.jointpath import joint_model_of
from ..check.junit import junit_xml
from ..check.plot import PLOT_FORMATS, check_plot
from ..check.readers import LENGTH_UNITS_MM, LOG_FORMATS, TIME_UNITS_S, CsvLayout, read_log
from ..check.units import parse_units
from ..check.report import verdict_table
from ..emit.picture import LABEL_CHOICES
from ..errors import LogFormatError, OutputError
from ..io import check_outputs, json_bytes, write_outputs
from ..limits import LOG_ROW_BYTES, log_rows, require_memory
from ..plan import read_plan
from ..report import check_report_html, require_plotly
from .args import non_negative_float, positive_float

DESCRIPTION = (
    "Compare what the robot did (LOG) with the ideal trajectory of PLAN: each sample's "
    "distance to the ideal path, and the time each point was reached. Thresholds come "
    "from the options, else the scene's check section (kept in the result file), else "
    f"{DEFAULT_MAX_DEVIATION_MM:g} mm and {DEFAULT_MAX_DELAY_S:g} s. Exit status 0 when "
    "every move passes, 1 when one fails, 2 on bad input."
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("plan", metavar="PLAN", help="result file of `robtest plan --json`, or a suite "
                   "file of `robtest suite --json` (then one LOG per trajectory, in order)")
    p.add_argument("log", metavar="LOG", nargs="+", help="execution log (robtest simulate CSV, any "
                   "CSV, UR RTDE recording, ABB RAPID logger text)")
    p.add_argument("--max-deviation", type=non_negative_float, metavar="MM",
                   help="largest distance allowed from the ideal path, mm")
    p.add_argument("--max-delay", type=non_negative_float, metavar="S",
                   help="largest |observed - ideal| time allowed at each point, s")
    p.add_argument("--reach-radius", type=positive_float, metavar="MM",
                   help="a point the log never comes this much nearer than its ideal closest "
                        f"approach was not reached (default {DEFAULT_REACH_RADIUS_MM:g} mm)")
    p.add_argument("--arrival-margin", type=positive_float, metavar="MM",
                   help="a point's time is measured where the log comes this far beyond its "
                        f"closest approach (default {DEFAULT_ARRIVAL_MARGIN_MM:g} mm)")
    p.add_argument("--align", choices=ALIGNMENTS, default="departure",
                   help="time origin: when the robot leaves the start point (departure, "
                        "default: a wait there is no delay) or when it is first there "
                        "(start); samples before it is first there are not judged")
    p.add_argument("--timing", choices=TIMINGS, default="move",
                   help="judge each move's duration from its own departure (move, default: "
                        "one late point fails its own moves) or each point's arrival from "
                        "the time origin (cumulative)")
    joints = p.add_argument_group("joints (judged when the log has joints and the plan or "
                                  "the arm gives what each needs)")
    joints.add_argument("--max-joint-deviation", type=non_negative_float, metavar="DEG",
                        help="largest joint difference from the plan's at a point "
                             f"(joint_position; default {DEFAULT_MAX_JOINT_DEVIATION_DEG:g} deg)")
    joints.add_argument("--joint-limit-margin", type=non_negative_float, metavar="DEG",
                        help="how far inside its limits each joint must stay "
                             f"(default {DEFAULT_JOINT_LIMIT_MARGIN_DEG:g} deg)")
    joints.add_argument("--max-joint-speed", type=positive_float, metavar="PCT",
                        help="largest joint speed, in %% of its limit "
                             f"(default {DEFAULT_MAX_JOINT_SPEED_PCT:g})")
    joints.add_argument("--max-joint-noise", type=non_negative_float, metavar="DEG",
                        help="largest reading noise of a joint, its standard deviation "
                             f"(default {DEFAULT_MAX_JOINT_NOISE_DEG:g} deg)")
    p.add_argument("--junit", metavar="FILE", help="write JUnit XML here (one test per move)")
    p.add_argument("--plot", metavar="FILE",
                   help=f"write a picture here ({', '.join(PLOT_FORMATS)} by extension)")
    p.add_argument("--labels", choices=LABEL_CHOICES, default="auto",
                   help="--plot: name every point, none, or (auto) all of a few and else the ends "
                        "and the failed points")
    p.add_argument("--report", metavar="FILE",
                   help="write the HTML report here (the path, the deviation, the verdicts; "
                        "needs robtest[report])")
    p.add_argument("--scene", metavar="SCENE",
                   help="--report: the scene PLAN was made from, to show the cell around the path")
    p.add_argument("--json", metavar="FILE", help="write the full report as JSON here")
    p.add_argument("--force", action="store_true",
                   help="replace the files of --junit, --plot, --report and --json even if robtest "
                        "did not write them")
    log = p.add_argument_group("log format")
    log.add_argument("--format", choices=("auto", *LOG_FORMATS), default="auto",
                     help="log format (default auto: abb for '# 0 ...' records, rtde if its "
                          "columns are there, else csv)")
    log.add_argument("--time-column", metavar="NAME",
                     help="csv: time column (default the first of t, time, timestamp)")
    log.add_argument("--columns", metavar="X,Y,Z", type=_names(3),
                     help="csv: the TCP position columns (default x,y,z)")
    log.add_argument("--joint-columns", metavar="J1,...,J6", type=_names(6),
                     help="csv: the joint columns (default j1..j6 when there)")
    log.add_argument("--orientation-columns", metavar="QW,QX,QY,QZ", type=_names(4),
                     help="csv: TCP orientation quaternion columns (default qw,qx,qy,qz "
                          "when there)")
    log.add_argument("--units", metavar="U,...", type=_units,
                     help="the log's units, e.g. m,rad,ms (lengths mm|m, angles deg|rad, time "
                          "s|ms|us|ns); without, the format says, the column names, or the "
                          "values tell (the report says which), else check asks for them")
    log.add_argument("--length-unit", choices=tuple(LENGTH_UNITS_MM), help="csv: as --units")
    log.add_argument("--time-unit", choices=tuple(TIME_UNITS_S), help="csv: as --units")
    log.add_argument("--delimiter", metavar="CHAR",
                     help="csv: field separator (default: guessed from the header)")


def run(args: argparse.Namespace) -> int:
    from ..suite.result import is_suite_file

    if is_suite_file(args.plan):
        from .suite_check import run_suite_check

        return run_suite_check(args, _layout(args))
    if len(args.log) != 1:
        raise OutputError(f"{args.plan} is a result file: give one LOG (a suite file takes one per "
                          "trajectory)")
    args.log = args.log[0]
    plot_format = _plot_format(args.plot) if args.plot else None
    if args.report:
        require_plotly()  # a missing extra is said before the log is read
    elif args.scene:
        raise OutputError("--scene is for --report (the cell around the path)")
    guard = {"force": args.force, "inputs": [p for p in (args.plan, args.log, args.scene) if p]}
    check_outputs([p for p in (args.json, args.junit, args.plot, args.report) if p], **guard)
    plan = read_plan(args.plan)
    rows = log_rows(args.log)
    require_memory(rows * LOG_ROW_BYTES, f"judging {args.log} (about {rows:.3g} rows)",
                   "judge a shorter log")
    trace = read_log(args.log, args.format, _layout(args), args.units)
    thresholds = thresholds_for(plan.check, args.max_deviation, args.max_delay,
                                args.reach_radius, arrival_margin_mm=args.arrival_margin,
                                max_joint_deviation_deg=args.max_joint_deviation,
                                joint_limit_margin_deg=args.joint_limit_margin,
                                max_joint_speed_pct=args.max_joint_speed,
                                max_joint_noise_deg=args.max_joint_noise)
    report = check_execution(plan, trace, thresholds, align=args.align, timing=args.timing,
                             joint_model=joint_model_of(plan))
    for warning in report.warnings:
        print(f"robtest check: warning: {warning}", file=sys.stderr)
    files = {}
    if args.json:
        files[args.json] = json_bytes(report.to_dict())
    if args.junit:
        files[args.junit] = junit_xml(report)
    if args.plot:
        import numpy as np

        points = np.array([w.at for w in plan.waypoints], dtype=float)
        files[args.plot] = check_plot(report, points, plot_format, labels=args.labels)
    if args.report:
        from ..errors import PlanFileError
        from ..io import read_json

        result = read_json(args.plan, error=PlanFileError)  # the waypoints' joints, when the plan has them
        files[args.report] = check_report_html(plan, report, args.scene, args.plan, result)
    written = write_outputs(files, **guard)
    sys.stdout.write(verdict_table(report))
    for path in written:
        print(f"wrote {path}")
    return 0 if report.passed else 1


def _layout(args: argparse.Namespace) -> CsvLayout | None:
    given = (args.time_column, args.columns, args.length_unit, args.time_unit, args.delimiter,
             args.joint_columns, args.orientation_columns)
    if all(value is None for value in given):
        return None
    delimiter = args.delimiter
    if delimiter is not None:
        delimiter = {"\\t": "\t", "tab": "\t", "space": " "}.get(delimiter, delimiter)
    return CsvLayout(
        time_column=args.time_column,
        position_columns=args.columns,
        length_unit=args.length_unit,
        time_unit=args.time_unit,
        delimiter=delimiter,
        joint_columns=args.joint_columns,
        orientation_columns=args.orientation_columns,
    )


def _plot_format(path: str) -> str:
    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix not in PLOT_FORMATS:
        raise OutputError(f"--plot {path}: unknown picture type {suffix!r} "
                          f"(one of {', '.join(PLOT_FORMATS)})")
    return suffix


def _units(text: str):
    try:
        return parse_units(text)
    except LogFormatError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _names(count: int):
    """An argparse type: ``count`` comma-separated column names."""

    def parse(text: str) -> tuple[str, ...]:
        names = tuple(name.strip() for name in text.split(","))
        if len(names) != count or not all(names):
            raise argparse.ArgumentTypeError(f"expected {count} column names, comma-separated, "
                                             f"got {text!r}")
        return names

    return parse
