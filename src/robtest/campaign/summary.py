"""A campaign's figures from its store: every run, per scene and arm, and the worst cases.

Contract: :func:`campaign_summary` reads the store only (it runs nothing,
writes nothing and needs no cluster) and returns the summary file of the
contract, ``{"runs": [{"scene", "status", "cost", "bound", "time_s", ...}]}``,
one entry per run of the campaign in the file's order (scenes, then arms,
then run kinds), a run not recorded yet with status ``pending``. Added
fields: ``source``, ``arm``, ``kind``, ``gap``, ``attempts``, ``error``,
``folder``, ``key`` per run; ``counts`` of each status; ``worst``: the
largest gaps, the slowest runs and the failed ones.
"""

from __future__ import annotations

from collections import Counter

from .kinds import FAILED
from .store import ResultStore

__all__ = ["PENDING", "WORST_SHOWN", "campaign_summary", "summary_text"]

#: Status of a run the store does not hold yet.
PENDING = "pending"

#: Runs listed in each worst-case list.
WORST_SHOWN = 5


def _r6(value):
    return None if value is None else round(float(value), 6)


def campaign_summary(campaign, tasks, store: ResultStore) -> dict:
    """The summary of ``campaign`` (whose expanded tasks are ``tasks``) from ``store``.

    Returns
    -------
    dict
        JSON-ready, as described in the module's contract.
    """
    records = store.records(t.key for t in tasks)
    runs = []
    seen = set()
    for task in tasks:
        if task.key in seen:
            continue
        seen.add(task.key)
        record = records.get(task.key)
        run = {
            "scene": task.scene_name,
            "source": task.label,
            "arm": task.arm,
            "kind": task.kind,
            "status": record.status if record else PENDING,
            "cost": _r6(record.cost) if record else None,
            "bound": _r6(record.bound) if record else None,
            "gap": _r6(record.gap) if record else None,
            "time_s": _r6(record.time_s) if record else None,
            "attempts": record.attempts if record else 0,
            "error": record.error if record else None,
            "folder": record.folder if record else None,
            "key": task.key,
        }
        runs.append(run)
    counts = Counter(r["status"] for r in runs)
    with_gap = sorted((r for r in runs if r["gap"] is not None and r["gap"] > 0),
                      key=lambda r: -r["gap"])
    timed = sorted((r for r in runs if r["time_s"] is not None), key=lambda r: -r["time_s"])

    def brief(r: dict) -> dict:
        return {k: r[k] for k in ("scene", "source", "arm", "kind", "status", "gap", "time_s", "error")}

    return {
        "robtest": 1,
        "campaign": campaign.name,
        "counts": dict(sorted(counts.items())),
        "runs": runs,
        "worst": {
            "largest_gap": [brief(r) for r in with_gap[:WORST_SHOWN]],
            "slowest": [brief(r) for r in timed[:WORST_SHOWN]],
            "failed": [brief(r) for r in runs if r["status"] == FAILED],
        },
    }


def _num(value, fmt: str) -> str:
    return "-" if value is None else format(value, fmt)


def summary_text(summary: dict) -> str:
    """The summary as a few readable lines: counts, one row per run, then the worst cases."""
    runs = summary["runs"]
    counts = ", ".join(f"{n} {status}" for status, n in summary["counts"].items())
    lines = [f"{summary['campaign']}: {len(runs)} runs: {counts or 'none'}"]
    if runs:
        width = max(12, *(len(r["source"]) for r in runs))
        arm_width = max(3, *(len(r["arm"] or "-") for r in runs))
        lines.append(
            f"  {'scene':{width}}  {'arm':{arm_width}}  {'run':5}  {'status':10} {'cost':>12} "
            f"{'bound':>12} {'gap':>8} {'time s':>8} {'tries':>5}"
        )
        for r in runs:
            gap = "-" if r["gap"] is None else f"{r['gap']:.2%}"
            lines.append(
                f"  {r['source']:{width}}  {r['arm'] or '-':{arm_width}}  {r['kind']:5}  {r['status']:10} "
                f"{_num(r['cost'], '12.3f'):>12} {_num(r['bound'], '12.3f'):>12} {gap:>8} "
                f"{_num(r['time_s'], '8.2f'):>8} {r['attempts']:5d}"
            )
    worst = summary["worst"]
    if worst["largest_gap"] or worst["failed"] or len(worst["slowest"]) > 1:
        lines.append("worst cases")

    def name(r: dict) -> str:
        return f"{r['source']}{' (' + r['arm'] + ')' if r['arm'] else ''} {r['kind']}"

    if worst["largest_gap"]:
        lines.append("  largest gap  " + ", ".join(
            f"{name(r)} {r['gap']:.2%} ({r['status']})" for r in worst["largest_gap"]))
    if len(worst["slowest"]) > 1:
        lines.append("  slowest      " + ", ".join(f"{name(r)} {r['time_s']:.2f} s" for r in worst["slowest"]))
    for r in worst["failed"]:
        first = (r["error"] or "").strip().splitlines()
        lines.append(f"  failed       {name(r)}: {first[0] if first else 'no error recorded'}")
    return "\n".join(lines)
