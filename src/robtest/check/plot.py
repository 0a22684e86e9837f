"""The picture of a check, in the style of the paper's Fig. 6.

Contract: left, the ideal path (blue) and the observed one (orange) in 3D
with the points named; right, each sample's deviation over time (orange)
with the threshold (red dashed) and the stretches of failed moves shaded.
Drawn with matplotlib's Agg canvas on a figure of fixed size and resolution,
no date or software in the file's metadata: the same report gives the same
bytes. PNG by default; ``.svg`` and ``.pdf`` by the file's extension.
"""

from __future__ import annotations

import io

import numpy as np

from .compare import CheckReport

__all__ = ["check_plot", "PLOT_FORMATS"]

IDEAL = "tab:blue"
OBSERVED = "tab:orange"
THRESHOLD = "tab:red"
PLOT_FORMATS = ("png", "svg", "pdf")
#: Metadata keys each format would otherwise fill with a date or a version.
_NO_METADATA = {"png": {"Software": None},
                "svg": {"Date": None, "Creator": None},
                "pdf": {"CreationDate": None, "Creator": None, "Producer": None}}


def check_plot(report: CheckReport, points_mm: np.ndarray, fmt: str = "png") -> bytes:
    """Draw ``report`` against the ideal path through ``points_mm`` ``(m, 3) float``.

    Parameters
    ----------
    report : CheckReport
    points_mm : (m, 3) float
        The plan's points in path order (the ideal polyline).
    fmt : {"png", "svg", "pdf"}

    Returns
    -------
    bytes
        The image file's content.
    """
    if fmt not in PLOT_FORMATS:
        raise ValueError(f"plot format must be one of {PLOT_FORMATS}, got {fmt!r}")
    # matplotlib costs a few tenths of a second to import: only when drawing.
    from matplotlib import rc_context
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12.0, 5.0), dpi=100)
    FigureCanvasAgg(fig)
    path_ax = fig.add_subplot(1, 2, 1, projection="3d")
    observed = report.positions_mm
    path_ax.plot(*points_mm.T, color=IDEAL, linewidth=3.5, label="ideal (plan)")  # shows around the observed
    path_ax.plot(*observed.T, color=OBSERVED, linewidth=1.0, label="observed (log)")
    path_ax.scatter(*points_mm.T, color=IDEAL, s=18, depthshade=False)
    for point in report.points:
        colour = "black" if point.passed else THRESHOLD
        path_ax.text(*points_mm[point.index], f" {point.name}", fontsize=8, color=colour)
    extent = np.ptp(np.vstack([points_mm, observed]), axis=0)
    path_ax.set_box_aspect(np.maximum(extent, 0.05 * extent.max() + 1e-9))  # true proportions
    path_ax.set_xlabel("x (mm)")
    path_ax.set_ylabel("y (mm)")
    path_ax.set_zlabel("z (mm)")
    path_ax.set_title("path")
    path_ax.legend(loc="upper left", fontsize=8)

    dev_ax = fig.add_subplot(1, 2, 2)
    times = report.times_s
    for move in report.failed_moves:
        mine = times[report.move == move.index]
        if mine.size:
            dev_ax.axvspan(mine.min(), mine.max(), color=THRESHOLD, alpha=0.12, linewidth=0)
    dev_ax.plot(times, report.deviation_mm, color=OBSERVED, linewidth=1.0,
                label="deviation from the ideal path")
    dev_ax.axhline(report.thresholds.max_deviation_mm, color=THRESHOLD, linestyle="--",
                   linewidth=1.0, label=f"threshold {report.thresholds.max_deviation_mm:g} mm")
    for point in report.points:
        dev_ax.axvline(point.ideal_s, color=IDEAL, linestyle=":", linewidth=0.6)
    dev_ax.set_xlabel("time (s); dotted: ideal time of each point")
    dev_ax.set_ylabel("deviation (mm)")
    verdict = "PASS" if report.passed else f"FAIL ({len(report.failed_moves)} moves)"
    dev_ax.set_title(f"deviation over time: {verdict}")
    dev_ax.set_ylim(bottom=0.0)
    dev_ax.legend(loc="upper left", fontsize=8)
    fig.suptitle(f"robtest check: {report.scene or 'plan'}")
    fig.tight_layout()

    buffer = io.BytesIO()
    with rc_context({"svg.hashsalt": "robtest"}):  # SVG ids are random unless salted
        fig.savefig(buffer, format=fmt, metadata=_NO_METADATA[fmt])
    return buffer.getvalue()
