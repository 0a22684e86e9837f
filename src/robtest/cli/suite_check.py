"""``robtest check SUITE LOG1 LOG2 ...``: a suite's logs, one per trajectory (what
:mod:`robtest.cli.check` hands over when PLAN is a suite file).

Exit status: 0 every trajectory passes, 1 some move fails, 2 bad input.
"""

from __future__ import annotations

import argparse
import sys

from ..check.readers import read_log
from ..errors import OutputError
from ..io import json_text, write_outputs
from ..suite.check import check_suite, suite_check_dict, suite_junit_xml
from ..suite.result import read_suite

__all__ = ["run_suite_check"]


def run_suite_check(args: argparse.Namespace, layout) -> int:
    """Check each log against its trajectory; print each verdict table, write the reports asked for."""
    from ..check.report import verdict_table

    if args.plot or args.report or args.scene:
        raise OutputError("--plot, --report and --scene show one trajectory: give its result file "
                          "(trajectory-K.json of robtest suite -o) and its log")
    suite = read_suite(args.plan)
    traces = [read_log(log, args.format, layout, args.units) for log in args.log]
    checked = check_suite(
        suite, traces, align=args.align, timing=args.timing,
        max_deviation_mm=args.max_deviation, max_delay_s=args.max_delay, reach_radius_mm=args.reach_radius,
        arrival_margin_mm=args.arrival_margin, max_joint_deviation_deg=args.max_joint_deviation,
        joint_limit_margin_deg=args.joint_limit_margin, max_joint_speed_pct=args.max_joint_speed)
    files = {}
    if args.json:
        files[args.json] = json_text(suite_check_dict(checked))
    if args.junit:
        files[args.junit] = suite_junit_xml(checked)
    write_outputs(files, force=args.force, inputs=[args.plan, *args.log])
    for k, report in enumerate(checked.reports, start=1):
        for warning in report.warnings:
            print(f"robtest check: trajectory {k}: warning: {warning}", file=sys.stderr)
        sys.stdout.write(f"trajectory {k} of {len(checked.reports)}\n")
        sys.stdout.write(verdict_table(report))
    failed = [k for k, r in enumerate(checked.reports, start=1) if not r.passed]
    verdict = "PASS" if not failed else f"FAIL (trajectories {', '.join(map(str, failed))})"
    print(f"suite of {checked.scene or 'the scene'}: {len(checked.reports)} trajectories: {verdict}")
    for path in files:
        print(f"wrote {path}")
    return 0 if checked.passed else 1
