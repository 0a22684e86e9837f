"""The verdict table ``robtest check`` prints: one row per move, then the failures.

Contract: plain text, fixed-width columns, the same report always gives the
same text; times in s, deviations in mm, 3 decimals.
"""

from __future__ import annotations

from .compare import CheckReport

__all__ = ["verdict_table"]


def _mm(value) -> str:
    return "-" if value is None else f"{value:.3f}"


def _signed(value) -> str:
    return "-" if value is None else f"{value:+.3f}"


def verdict_table(report: CheckReport) -> str:
    """The report as a table for a terminal, ending with the overall verdict.

    Columns per move: its number, from -> to, samples counted to it, max /
    mean / 95th percentile deviation (mm), the ideal and observed time its end
    point was reached (s), the delay (s) and pass/FAIL.
    """
    th = report.thresholds
    lines = [
        f"check of {report.scene or 'plan'} against {report.source or 'log'}: "
        f"{len(report.times_s)} samples over {report.times_s[-1] - report.times_s[0]:.3f} s",
        f"thresholds: deviation {th.max_deviation_mm:g} mm, delay {th.max_delay_s:g} s, "
        f"reach radius {th.reach_radius_mm:g} mm; time origin: {report.align}",
    ]
    if report.unjudged_samples:
        lines.append(f"{report.unjudged_samples} samples before the robot was first at "
                     f"{report.points[0].name} are not judged")
    lines.append("")
    names = [f"{m.start} -> {m.end}" for m in report.moves]
    width = max([len("move"), *map(len, names)])
    header = (f"{'#':>3}  {'move':<{width}}  {'samples':>7}  {'max mm':>8}  {'mean mm':>8}  "
              f"{'p95 mm':>8}  {'ideal s':>8}  {'seen s':>8}  {'delay s':>8}  verdict")
    lines.append(header)
    first = report.points[0]
    lines.append(f"{0:>3}  {'start ' + first.name:<{width}}  {'':>7}  {'':>8}  {'':>8}  "
                 f"{'':>8}  {first.ideal_s:>8.3f}  {_mm(first.observed_s):>8}  "
                 f"{_signed(first.delay_s):>8}  {'pass' if first.passed else 'FAIL'}")
    for move, name in zip(report.moves, names):
        end = move.points[-1]
        lines.append(
            f"{move.index:>3}  {name:<{width}}  {move.samples:>7}  {_mm(move.max_mm):>8}  "
            f"{_mm(move.mean_mm):>8}  {_mm(move.p95_mm):>8}  {end.ideal_s:>8.3f}  "
            f"{_mm(end.observed_s):>8}  {_signed(end.delay_s):>8}  "
            f"{'pass' if move.passed else 'FAIL'}"
        )
    lines.append(
        f"{'':>3}  {'overall':<{width}}  {len(report.times_s):>7}  {report.max_mm:>8.3f}  "
        f"{report.mean_mm:>8.3f}  {report.p95_mm:>8.3f}"
    )
    lines.append("")
    for move in report.failed_moves:
        for problem in move.problems(th):
            lines.append(f"move {move.index} ({move.start} -> {move.end}): {problem}")
    failed = len(report.failed_moves)
    if failed:
        lines.append(f"FAIL: {failed} of {len(report.moves)} moves failed")
    else:
        lines.append(f"PASS: all {len(report.moves)} moves within the thresholds")
    return "\n".join(lines) + "\n"
