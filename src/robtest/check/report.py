"""The verdict table ``robtest check`` prints: one row per move, then the failures.

Contract: plain text, fixed-width columns, the same report always gives the
same text; times in s, deviations in mm, 3 decimals. The head says what the
log was judged against (every threshold, the time origin and timing, the
log's units and how they were decided, the zone's corner model); the rows
give per move its samples' deviation, its timing (its duration with
``--timing move``, its end point's arrival with ``--timing cumulative``)
and its verdict with the names of the failed ones; then the whole-path
distances, the verdicts not judged and why, and every failure in words.
"""

from __future__ import annotations

from .compare import VERDICTS, CheckReport
from .motion import CORNER_MODEL

__all__ = ["verdict_table"]

_TIMING = {"move": "each move from its own departure", "cumulative": "each point from the origin"}
_ORIGIN = {"departure": "when the robot leaves the start point",
           "start": "when the robot is first at the start point"}


def _mm(value) -> str:
    return "-" if value is None else f"{value:.3f}"


def _signed(value) -> str:
    return "-" if value is None else f"{value:+.3f}"


def _bracket(bracket) -> str:
    if bracket.exact:
        return f"{bracket.upper:.3f} mm"
    return f"{bracket.lower:.3f} .. {bracket.upper:.3f} mm (bounds)"


def verdict_table(report: CheckReport) -> str:
    """The report as a table for a terminal, ending with the overall verdict.

    Columns per move: its number, from -> to, samples counted to it, max /
    mean / 95th percentile deviation (mm), ideal and observed time (s), the
    delay (s) and pass/FAIL with what failed.
    """
    th = report.thresholds
    lines = [
        f"check of {report.scene or 'plan'} against {report.source or 'log'}: "
        f"{len(report.times_s)} samples over {report.times_s[-1] - report.times_s[0]:.3f} s",
        f"thresholds: deviation {th.max_deviation_mm:g} mm, delay {th.max_delay_s:g} s, "
        f"reach radius {th.reach_radius_mm:g} mm, arrival margin {th.arrival_margin_mm:g} mm",
        f"timing: {_TIMING[report.timing]} (--timing {report.timing}); 0 s is "
        f"{_ORIGIN[report.align]} (--align {report.align})",
    ]
    if report.units is not None and report.units.how:
        lines.append("units: " + "; ".join(report.units.how))
    if report.ideal is not None and report.ideal.zone_mm > 0:
        lines.append(f"zones: {report.ideal.zone_mm:g} mm, each corner a {CORNER_MODEL}")
    limits = getattr(report.ideal, "limits", None)
    if limits is not None:
        arm = report.ideal
        slowed = (f"slowed where a joint's limit needs it: moves "
                  f"{', '.join(str(limit.move) for limit in limits)} "
                  f"({arm.duration_s:.3f} s instead of {arm.tcp.duration_s:.3f} s)"
                  if limits else "at the programmed pace everywhere")
        lines.append(f"ideal motion: {arm.kinematics.arm.name}'s, {slowed}; joint "
                     f"accelerations {arm.dynamics.accel_source}")
    if report.unjudged_samples:
        lines.append(f"{report.unjudged_samples} samples before the robot was first at "
                     f"{report.points[0].name} are not judged")
    lines.append("")
    names = [f"{m.start} -> {m.end}" for m in report.moves]
    width = max([len("move"), len("start ") + len(report.points[0].name), *map(len, names)])
    header = (f"{'#':>3}  {'move':<{width}}  {'samples':>7}  {'max mm':>8}  {'mean mm':>8}  "
              f"{'p95 mm':>8}  {'ideal s':>8}  {'seen s':>8}  {'delay s':>8}  verdict")
    lines.append(header)
    first = report.points[0]
    lines.append(f"{0:>3}  {'start ' + first.name:<{width}}  {'':>7}  {'':>8}  {'':>8}  "
                 f"{'':>8}  {first.ideal_s:>8.3f}  {_mm(first.observed_s):>8}  "
                 f"{_signed(first.delay_s if report.timing == 'cumulative' else None):>8}  "
                 f"{'pass' if first.passed else 'FAIL'}")
    for move, name in zip(report.moves, names):
        end = move.points[-1]
        if report.timing == "move":
            timed = (move.ideal_s, move.observed_s, move.delay_s)
        else:
            timed = (end.ideal_s, end.observed_s, end.delay_s)
        verdict = "pass" if move.passed else "FAIL " + ",".join(move.failed)
        lines.append(
            f"{move.index:>3}  {name:<{width}}  {move.samples:>7}  {_mm(move.max_mm):>8}  "
            f"{_mm(move.mean_mm):>8}  {_mm(move.p95_mm):>8}  {timed[0]:>8.3f}  "
            f"{_mm(timed[1]):>8}  {_signed(timed[2]):>8}  {verdict}"
        )
    lines.append(
        f"{'':>3}  {'overall':<{width}}  {len(report.times_s):>7}  {report.max_mm:>8.3f}  "
        f"{report.mean_mm:>8.3f}  {report.p95_mm:>8.3f}"
    )
    lines.append("")
    if report.distances is not None:
        lines.append(f"whole path: Hausdorff {_bracket(report.distances.hausdorff)}, "
                     f"discrete Frechet {_bracket(report.distances.frechet)}")
    if report.not_judged:
        lines.append("not judged: " + "; ".join(f"{name.replace('_', ' ')} ({why})"
                                                for name, why in report.not_judged.items()))
    lines.append("")
    for move in report.failed_moves:
        for problem in move.problems(th):
            lines.append(f"move {move.index} ({move.start} -> {move.end}): {problem}")
    failed = len(report.failed_moves)
    if failed:
        counts = [f"{name} {sum(name in m.failed for m in report.moves)}" for name in VERDICTS
                  if any(name in m.failed for m in report.moves)]
        lines.append(f"FAIL: {failed} of {len(report.moves)} moves failed "
                     f"({', '.join(counts)})")
    else:
        lines.append(f"PASS: all {len(report.moves)} moves within the thresholds")
    return "\n".join(lines) + "\n"
