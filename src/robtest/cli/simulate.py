"""``robtest simulate``: a simulated execution log of a plan, faults on request."""

from __future__ import annotations

import argparse

from ..check.simulate import parse_fault, simulation
from ..check.trace import csv_from_trace
from ..errors import FaultError
from ..io import json_text, write_outputs
from ..plan import read_plan
from .args import positive_float

DESCRIPTION = (
    "Time the plan's moves (time-optimal speed profile at the program's speed and "
    "acceleration; a stop at fine points, a parabolic corner path of the zone's radius "
    "at z0 ... z200) and write the TCP position every period as CSV with the header "
    "t,x,y,z (s, mm), the log `robtest check` reads without options. With the plan's arm, "
    "the arm follows the path in joint space, slower where a joint's speed or acceleration "
    "limit needs it (said on the output, with the joint), and the log has the TCP's "
    "orientation and the joints too (t,x,y,z,qw,qx,qy,qz,j1..j6; degrees)."
)

FAULT_HELP = (
    "inject a fault (repeatable, one per kind): miss[:INDEX] skips that point of the path "
    "(0 = start, default the middle one); slow[:FACTOR] plays the motion at FACTOR of its speed "
    "(0 < FACTOR <= 1, default 0.8); lag[:S] starts S seconds late (default 0.2); "
    "stop[:S] halts S seconds half way through the middle move (default 1); "
    "overshoot[:MM] goes MM past each stop and back (default 3); offset[:MM] shifts the trace "
    "MM in a seeded direction (default 2); noise[:MM] adds Gaussian noise of sigma MM per axis "
    "(default 0.1). With an arm (J = 1..6): joint-slow:J[:FACTOR] joint J at FACTOR of its "
    "speed limit (default 0.5); joint-lag:J[:S] joint J follows its command S late (default "
    "0.05); joint-offset:J[:DEG] joint J reads DEG off (a calibration; default 2); "
    "joint-noise[:DEG] Gaussian noise of sigma DEG on every joint reading (default 0.02)"
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("plan", metavar="PLAN", help="result file of `robtest plan --json`")
    p.add_argument("-o", "--output", metavar="LOG", required=True, help="CSV file to write")
    p.add_argument("--fault", action="append", default=[], metavar="KIND[:AMOUNT]",
                   type=_fault, help=FAULT_HELP)
    p.add_argument("--seed", type=int, default=0, help="seed of every random draw (default 0)")
    p.add_argument("--period-ms", type=positive_float, default=10.0, metavar="MS",
                   help="sampling period in ms (default 10, as the paper's controllers)")
    p.add_argument("--json", metavar="FILE",
                   help="write what was simulated as JSON here (with an arm: where it limits "
                        "the speed, by which joint, how much slower than programmed)")


def run(args: argparse.Namespace) -> int:
    plan = read_plan(args.plan)
    run = simulation(plan, args.fault, seed=args.seed, period_s=args.period_ms / 1000.0)
    trace = run.trace
    files = {args.output: csv_from_trace(trace)}
    if args.json:
        files[args.json] = json_text(run.to_dict())
    write_outputs(files)
    for line in run.summary():
        print(line)
    faults = ", ".join(str(f) for f in args.fault) or "none"
    print(f"wrote {args.output}: {len(trace)} samples over {trace.duration_s:.3f} s "
          f"(faults: {faults}; seed {args.seed})")
    if args.json:
        print(f"wrote {args.json}")
    return 0


def _fault(text: str):
    try:
        return parse_fault(text)
    except FaultError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
