"""``robtest bench check``: how long ``robtest check`` takes on a large log, and its memory.

Contract: one run builds a random plan (seeded: points uniform in a 1.2 m
cube, ``v200``) whose simulated execution (noise 0.05 mm, sampled every
10 ms) has about ``--rows`` samples, writes the plan file and the log to a
temporary folder, then measures, each in a fresh process started one after
the other (so under the same machine load), best of ``--repeat``. With
``--arm NAME`` (a catalog OPW arm) the plan is made with that arm (points
in front of it, tool down, every move on one branch, the joints of the
continuous path): the log has the TCP's orientation and the joints, and
``check`` times the arm's motion and judges the joints too:

- ``robtest check PLAN LOG``, and again with ``--json REPORT``: wall time,
  CPU time and peak resident memory of that process (``wait4``, from a small
  process that starts it), what a user waits for (on a loaded machine the
  CPU time is nearer what a quiet one would take);
- the baseline: pandas reading the same file into four float64 columns
  (the least any reader of it must do), wall time and memory; the ratio of
  the two says how close ``check`` is to disk speed;
- in this process: reading the log, and judging it, separately.

The commands run as an installed robtest runs: with Python's bytecode cache
(``PYTHONDONTWRITEBYTECODE`` is cleared for them, and a first run, not
counted, writes the cache), so that compiling robtest's sources is not
timed as if it were part of every start.

Figures are timings on a shared machine: compare them within one run.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from ..io import json_text, write_outputs

__all__ = ["measure", "report", "make_log", "TARGET_S", "TARGET_MB"]

#: What issue 15 asks of ``check`` at 2,000,000 rows.
TARGET_S = 2.0
TARGET_MB = 500.0
PERIOD_S = 0.01

_BASELINE = (
    "import sys, numpy, pandas\n"
    "frame = pandas.read_csv(sys.argv[1])\n"
    "frame.to_numpy(dtype=numpy.float64)\n"
)


def make_log(rows: int, seed: int, folder: Path, arm: str | None = None) -> tuple[Path, Path, int]:
    """Write ``plan.json`` and ``log.csv`` (about ``rows`` samples) into ``folder``.

    Returns the two paths and the number of samples written.
    """
    from ..check.motion import trajectory_through
    from ..check.simulate import parse_fault, simulate
    from ..check.trace import csv_from_trace
    from ..plan import Plan, Waypoint
    from ..scene.model import ProgramSpec, SearchSpec

    rng = np.random.default_rng(seed)
    program = ProgramSpec(speed="v200")
    draw = _cell_of(arm) if arm else (lambda n: rng.uniform(-600, 600, (n, 3))
                                      + [1000.0, 0.0, 800.0])
    points = np.empty((0, 3))
    # Enough points for the wanted duration: add batches until the motion is that long.
    while True:
        points = np.vstack([points, draw(1000) if not arm else draw(1000, rng)])
        timed = trajectory_through([str(i) for i in range(len(points))], points, 200.0,
                                   program.acceleration_mm_s2)
        if timed.duration_s >= rows * PERIOD_S:
            break
    count = max(2, int(np.searchsorted(timed.arrival_s, rows * PERIOD_S)) + 1)  # at least rows
    points = points[:count]
    joints = configs = None
    if arm:
        points, joints, configs = _arm_joints(arm, points, program.orientation)
    waypoints = tuple(
        Waypoint(f"p{i}", tuple(float(v) for v in p),
                 None if joints is None else tuple(program.orientation),
                 None if joints is None else tuple(float(v) for v in joints[i]),
                 None if joints is None else tuple(int(v) for v in configs[i]))
        for i, p in enumerate(points))
    plan = Plan("bench-check", "feasible", None, None, tuple(w.name for w in waypoints),
                waypoints, program, SearchSpec(), arm=arm)
    trace = simulate(plan, [parse_fault("noise:0.05")], seed=seed, period_s=PERIOD_S)
    plan_path, log_path = folder / "plan.json", folder / "log.csv"
    plan_path.write_text(json_text(plan.to_dict(deterministic=True)), encoding="utf-8")
    log_path.write_text(csv_from_trace(trace), encoding="utf-8")
    return plan_path, log_path, len(trace)


def _cell_of(arm_name: str):
    """Points in front of a catalog OPW arm, where the tool can point down."""
    from ..arm.catalog import arm_by_name
    from ..errors import BenchConfigError

    arm = arm_by_name(arm_name)
    if arm.opw is None:
        raise BenchConfigError(f"--arm {arm_name}: an OPW arm (its moves are certified)")
    reach = arm.reach_mm - arm.opw.c1

    def draw(n: int, rng: np.random.Generator) -> np.ndarray:
        radius = rng.uniform(0.45, 0.65, n) * reach
        angle = rng.uniform(-0.6, 0.6, n)
        height = arm.opw.c1 + rng.uniform(-0.15, 0.3, n) * reach
        return np.column_stack([radius * np.cos(angle), radius * np.sin(angle), height])

    return draw


def _arm_joints(arm_name: str, points: np.ndarray, orientation) -> tuple:
    """The points kept on one branch, and the continuous path's joints and confdata at them.

    Each move is decided by the arm package's certified MoveL check; a point
    whose move to it is blocked is dropped and its neighbours joined, until
    every move is followed on the front-up-noflip branch.
    """
    from ..arm.catalog import arm_by_name
    from ..arm.kinematics import ArmKinematics, pose_matrices
    from ..arm.model import Margins
    from ..arm.moves import decide_moves

    kin = ArmKinematics(arm_by_name(arm_name))
    slot = 0
    for _ in range(20):
        tcp = pose_matrices(points, np.tile(orientation, (len(points), 1)))
        # At a crawl: the path (so each joint's change) does not depend on the speed.
        decided = decide_moves(kin, tcp[:-1], tcp[1:], Margins(), 1.0, 1.0)
        ok = decided.ok[:, slot] & decided.followed[:, slot]
        if ok.all():
            change = np.nan_to_num(decided.change[:, slot])
            joints = decided.start[0, slot] + np.vstack([np.zeros((1, 6)),
                                                         np.cumsum(change, axis=0)])
            return points, joints, kin.confdata(joints)
        points = np.delete(points, np.flatnonzero(~ok) + 1, axis=0)
    raise RuntimeError("bench check: no cell on one branch after 20 rounds (a bug)")


#: Runs a command and reports its wall time, peak memory and exit status. A small
#: process of its own starts it: a child forked from this one (which holds the log it
#: made) would count this one's memory as its own until it runs the command.
_MEASURE = (
    "import json, os, subprocess, sys, time\n"
    "t0 = time.perf_counter()\n"
    "child = subprocess.Popen(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)\n"
    "err = child.stderr.read()\n"
    "_, status, usage = os.wait4(child.pid, 0)\n"
    "print(json.dumps([time.perf_counter() - t0, usage.ru_maxrss / 1024.0,\n"
    "                  os.waitstatus_to_exitcode(status), err.decode(errors='replace'),\n"
    "                  usage.ru_utime + usage.ru_stime]))\n"
)


def _child(command: list[str]) -> tuple[float, float, int, float]:
    """Wall seconds, peak resident MB, exit status and CPU seconds of one process."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    done = subprocess.run([sys.executable, "-c", _MEASURE, *command], capture_output=True,
                          text=True, check=True, env=env)
    wall, peak_mb, status, stderr, cpu = json.loads(done.stdout)
    if status not in (0, 1):
        raise RuntimeError(f"{' '.join(command)} failed ({status}): {stderr}")
    return wall, peak_mb, status, cpu


def _best(command: list[str], repeat: int) -> dict:
    _child(command)  # writes the bytecode cache; not counted
    runs = [_child(command) for _ in range(max(1, repeat))]
    return {"wall_s": round(min(r[0] for r in runs), 3),
            "cpu_s": round(min(r[3] for r in runs), 3),
            "max_rss_mb": round(min(r[1] for r in runs), 1),
            "exit": runs[0][2], "runs_s": [round(r[0], 3) for r in runs]}


def measure(rows: int, seed: int, repeat: int, arm: str | None = None) -> dict:
    """Every figure of the benchmark as a plain dict (see the module's contract)."""
    from ..check.compare import check_execution
    from ..check.readers import read_log
    from ..io import read_json
    from ..plan import plan_from_dict

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        t0 = time.perf_counter()
        plan_path, log_path, samples = make_log(rows, seed, folder, arm)
        setup_s = time.perf_counter() - t0
        report_path = folder / "report.json"
        command = [sys.executable, "-m", "robtest", "check", str(plan_path), str(log_path)]
        check = _best(command, repeat)
        with_json = _best(command + ["--json", str(report_path)], repeat)
        baseline = _best([sys.executable, "-c", _BASELINE, str(log_path)], repeat)
        t0 = time.perf_counter()
        trace = read_log(log_path)
        read_s = time.perf_counter() - t0
        plan = plan_from_dict(read_json(plan_path))
        t0 = time.perf_counter()
        from ..check.jointpath import joint_model_of

        judged = check_execution(plan, trace, joint_model=joint_model_of(plan))
        judge_s = time.perf_counter() - t0
        size_mb = log_path.stat().st_size / 2**20
    return {
        "rows": samples,
        "arm": arm,
        "moves": len(plan.waypoints) - 1,
        "file_mb": round(size_mb, 1),
        "setup_s": round(setup_s, 2),
        "check": check,
        "check_with_json": with_json,
        "baseline_pandas": baseline,
        "ratio_to_pandas": round(check["wall_s"] / baseline["wall_s"], 2),
        "in_process": {"read_s": round(read_s, 3), "judge_s": round(judge_s, 3)},
        "passed": judged.passed,
        "load_average": [round(v, 2) for v in os.getloadavg()],
    }


def report(f: dict) -> str:
    """The figures as a few readable lines."""
    c, b = f["check"], f["baseline_pandas"]
    return "\n".join([
        f"robtest bench check: {f['rows']} samples ({f['moves']} moves, {f['file_mb']:.0f} MB "
        f"of CSV; made in {f['setup_s']:.1f} s)"
        + (f"; arm {f['arm']}: the log has joints, check judges them" if f.get("arm") else ""),
        f"  robtest check    {c['wall_s']:.2f} s (CPU {c['cpu_s']:.2f} s), "
        f"{c['max_rss_mb']:.0f} MB peak   target <= {TARGET_S:g} s, < {TARGET_MB:g} MB",
        f"    with --json    {f['check_with_json']['wall_s']:.2f} s (CPU "
        f"{f['check_with_json']['cpu_s']:.2f} s), {f['check_with_json']['max_rss_mb']:.0f} MB "
        "peak (the report of every move)",
        f"  pandas read_csv  {b['wall_s']:.2f} s (CPU {b['cpu_s']:.2f} s), "
        f"{b['max_rss_mb']:.0f} MB peak   (baseline: the file into four float64 columns)",
        f"  ratio            {f['ratio_to_pandas']:.2f} x the baseline",
        f"  in process       read {f['in_process']['read_s']:.2f} s, "
        f"judge {f['in_process']['judge_s']:.2f} s; verdict "
        f"{'PASS' if f['passed'] else 'FAIL'}",
        f"  load average     {', '.join(f'{v:.2f}' for v in f['load_average'])} "
        "(timings on a shared machine: compare within one run)",
    ])
