"""The picture of a check: the paper's Fig. 6, the deviation along the path, the joints.

Contract: top left, the ideal path (blue, corner paths included) and the
observed one (orange) in 3D, the failed moves red over the ideal path, the
start a green dot and the end a red square, points named as the plan
picture names them (``labels``: ``auto`` names every point of a short path
and else the start, the end and the points that failed; ``all``; ``none``;
failed ones in red); top right, each sample's deviation over time (orange)
with the threshold (red dashed) and the stretches of failed moves shaded;
below, the deviation along the ideal path (mm travelled), with the points
marked, and each move's largest deviation (green pass, red fail), which
reads at any number of moves. When the log has joints,
a row of six panels: each joint's angle over time with its limits (red
dashed, when the arm gives them), the planned values at the points (blue
dots, when the plan has them) and, with the arm's motion, its planned
profile (blue line: the ideal joints at the instants matched to the log's). A long log is drawn as the envelope of its
samples (the largest and smallest deviation in each of :data:`BINS`
intervals), so every peak shows at any size and drawing stays fast.
Matplotlib's Agg canvas on a figure of fixed size and resolution, no date
or software in the file's metadata: the same report gives the same bytes.
PNG by default; ``.svg`` and ``.pdf`` by the file's extension.
"""

from __future__ import annotations

import io

import numpy as np

from .compare import CheckReport

__all__ = ["check_plot", "check_figure", "PLOT_FORMATS", "BINS"]

IDEAL = "tab:blue"
OBSERVED = "tab:orange"
THRESHOLD = "tab:red"
PASSED = "tab:green"
PLOT_FORMATS = ("png", "svg", "pdf")
#: Intervals of a time or distance axis over which samples are drawn as an envelope.
BINS = 1500
#: Points of a 3D path drawn at most (every n-th sample beyond).
PATH_POINTS = 20000
#: Points marked along the time and distance axes at most (every n-th beyond).
LABELS = 40
#: Metadata keys each format would otherwise fill with a date or a version.
_NO_METADATA = {"png": {"Software": None},
                "svg": {"Date": None, "Creator": None},
                "pdf": {"CreationDate": None, "Creator": None, "Producer": None}}


def _envelope(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per interval of ``x`` (increasing), its middle and the least and largest ``y``."""
    if len(x) <= 2 * BINS:
        return x, y, y
    edges = np.linspace(x[0], x[-1], BINS + 1)
    starts = np.unique(np.searchsorted(x, edges[:-1], side="left"))
    starts = starts[starts < len(x)]
    middle = x[np.minimum(starts + np.diff(np.append(starts, len(x))) // 2, len(x) - 1)]
    return middle, np.minimum.reduceat(y, starts), np.maximum.reduceat(y, starts)


def _stride(n: int) -> int:
    return max(1, n // PATH_POINTS)


def check_plot(report: CheckReport, points_mm: np.ndarray, fmt: str = "png", labels: str = "auto") -> bytes:
    """Draw ``report`` against the ideal path through ``points_mm`` ``(m, 3) float``.

    Parameters
    ----------
    report : CheckReport
    points_mm : (m, 3) float
        The plan's points in path order.
    fmt : {"png", "svg", "pdf"}
    labels : {"auto", "all", "none"}
        Which points are named in the 3D view.

    Returns
    -------
    bytes
        The image file's content.
    """
    if fmt not in PLOT_FORMATS:
        raise ValueError(f"plot format must be one of {PLOT_FORMATS}, got {fmt!r}")
    from matplotlib import rc_context

    fig = check_figure(report, points_mm, labels)
    buffer = io.BytesIO()
    with rc_context({"svg.hashsalt": "robtest"}):  # SVG ids are random unless salted
        fig.savefig(buffer, format=fmt, metadata=_NO_METADATA[fmt])
    return buffer.getvalue()


def check_figure(report: CheckReport, points_mm: np.ndarray, labels: str = "auto"):
    """The matplotlib Figure :func:`check_plot` saves (its panels titled, for structure tests)."""
    # matplotlib costs a few tenths of a second to import: only when drawing.
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    joints = report.joints_deg is not None
    fig = Figure(figsize=(12.0, 13.0 if joints else 9.5), dpi=100)
    FigureCanvasAgg(fig)
    grid = fig.add_gridspec(3 if joints else 2, 6, height_ratios=[5, 3, 3] if joints else [5, 3])
    _path_panel(fig.add_subplot(grid[0, :3], projection="3d"), report, points_mm, labels)
    _time_panel(fig.add_subplot(grid[0, 3:]), report)
    _along_panel(fig.add_subplot(grid[1, :4]), report, points_mm)
    _move_panel(fig.add_subplot(grid[1, 4:]), report)
    if joints:
        _joint_panels([fig.add_subplot(grid[2, j]) for j in range(6)], report)
    verdict = "PASS" if report.passed else f"FAIL ({len(report.failed_moves)} moves)"
    fig.suptitle(f"robtest check: {report.scene or 'plan'}: {verdict}")
    fig.tight_layout()
    return fig


def _ideal_path(report: CheckReport, points_mm: np.ndarray) -> np.ndarray:
    if report.ideal is None or report.ideal.zone_mm <= 0:
        return points_mm
    # Corner paths are curves: draw the ideal motion finely enough to show them.
    t = np.linspace(0.0, report.ideal.duration_s, min(PATH_POINTS, 50 * len(points_mm)))
    return report.ideal.position_at(t)


def _path_panel(ax, report: CheckReport, points_mm: np.ndarray, labels: str) -> None:
    from ..emit.picture import label_names

    observed = report.positions_mm[::_stride(len(report.positions_mm))]
    ideal = _ideal_path(report, points_mm)
    ax.plot(*ideal.T, color=IDEAL, linewidth=3.5, label="ideal (plan)")  # shows around the observed
    ax.plot(*observed.T, color=OBSERVED, linewidth=1.0, label="observed (log)")
    for k, move in enumerate(report.failed_moves):
        segment = points_mm[[move.index - 1, move.index]]
        ax.plot(*segment.T, color=THRESHOLD, linewidth=2.5, label="failed move" if k == 0 else None)
    ax.scatter(*points_mm.T, color=IDEAL, s=18 if len(points_mm) <= 100 else 5, depthshade=False)
    ax.scatter(*points_mm[0], s=60, color="limegreen", edgecolors="black", depthshade=False, label="start")
    ax.scatter(*points_mm[-1], s=50, color="red", marker="s", edgecolors="black", depthshade=False,
               label="end")
    keep = [report.points[0].name, report.points[-1].name] + [p.name for p in report.points if not p.passed]
    named = label_names([p.name for p in report.points], labels, keep=keep)
    for point in report.points:
        if point.name in named:
            colour = "black" if point.passed else THRESHOLD
            ax.text(*points_mm[point.index], f" {point.name}", fontsize=8, color=colour)
    extent = np.ptp(np.vstack([points_mm, observed]), axis=0)
    ax.set_box_aspect(np.maximum(extent, 0.05 * extent.max() + 1e-9))  # true proportions
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_zlabel("z (mm)")
    ax.set_title("path")
    ax.legend(loc="upper left", fontsize=8)


def _move_panel(ax, report: CheckReport) -> None:
    """Each move's largest deviation, a bar per move: it reads at any number of moves."""
    index = [m.index for m in report.moves]
    height = [0.0 if m.max_mm is None else m.max_mm for m in report.moves]
    colours = [PASSED if m.passed else THRESHOLD for m in report.moves]
    ax.bar(index, height, width=0.8 if len(index) <= 100 else 1.0, color=colours, linewidth=0)
    ax.axhline(report.thresholds.max_deviation_mm, color=THRESHOLD, linestyle="--", linewidth=1.0)
    ax.set_xlabel("move")
    ax.set_ylabel("largest deviation (mm)")
    ax.set_title("largest deviation per move")


def _shade_failures(ax, report: CheckReport, x: np.ndarray) -> None:
    for move in report.failed_moves:
        mine = x[report.move == move.index]
        if mine.size:
            ax.axvspan(mine.min(), mine.max(), color=THRESHOLD, alpha=0.12, linewidth=0)


def _deviation(ax, x: np.ndarray, report: CheckReport, label: str) -> None:
    middle, low, high = _envelope(x, report.deviation_mm)
    if len(middle) < len(x):
        ax.fill_between(middle, low, high, color=OBSERVED, alpha=0.35, linewidth=0)
    ax.plot(middle, high, color=OBSERVED, linewidth=1.0, label=label)
    ax.axhline(report.thresholds.max_deviation_mm, color=THRESHOLD, linestyle="--",
               linewidth=1.0, label=f"threshold {report.thresholds.max_deviation_mm:g} mm")
    ax.set_ylabel("deviation (mm)")
    ax.set_ylim(bottom=0.0)
    ax.legend(loc="upper left", fontsize=8)


def _time_panel(ax, report: CheckReport) -> None:
    times = report.times_s
    _shade_failures(ax, report, times)
    _deviation(ax, times, report, "deviation from the ideal path")
    every = max(1, len(report.points) // LABELS)
    for point in report.points[::every]:
        ax.axvline(point.ideal_s, color=IDEAL, linestyle=":", linewidth=0.6)
    ax.set_xlabel("time (s); dotted: ideal time of the points")
    ax.set_title("deviation over time")


def _along_panel(ax, report: CheckReport, points_mm: np.ndarray) -> None:
    ideal = report.ideal_mm if report.ideal_mm is not None else report.positions_mm
    steps = np.linalg.norm(np.diff(ideal, axis=0), axis=1)
    along = np.concatenate([[0.0], np.cumsum(steps)])
    _shade_failures(ax, report, along)
    _deviation(ax, along, report, "deviation, by the ideal path's length at each sample")
    # Each point where its move's samples end along the path.
    marks = [(along[report.move <= p.index].max(initial=0.0), p) for p in report.points]
    every = max(1, len(marks) // LABELS)
    top = ax.get_ylim()[1]
    for n, (x, point) in enumerate(marks):
        ax.axvline(x, color=IDEAL, linestyle=":", linewidth=0.6)
        if n % every == 0 or not point.passed:
            ax.text(x, top, f" {point.name}", fontsize=7, rotation=90, va="top",
                    color="black" if point.passed else THRESHOLD)
    ax.set_xlabel("along the ideal path (mm)")
    ax.set_title("deviation along the path")


def _joint_panels(axes, report: CheckReport) -> None:
    times, joints = report.times_s, report.joints_deg
    model = report.joint_model
    profile = None
    if hasattr(report.ideal, "joints_at") and report.ideal_times_s is not None:
        every = max(1, len(times) // (2 * BINS))
        profile = (times[::every], report.ideal.joints_at(report.ideal_times_s[::every]))
    for j, ax in enumerate(axes):
        if profile is not None:
            ax.plot(profile[0], profile[1][:, j], color=IDEAL, linewidth=0.8)
        middle, low, high = _envelope(times, joints[:, j])
        ax.fill_between(middle, low, high, color=OBSERVED, linewidth=0.8)
        ax.plot(middle, high, color=OBSERVED, linewidth=0.8)
        if model is not None and model.lower_deg is not None and model.upper_deg is not None:
            for limit in (model.lower_deg[j], model.upper_deg[j]):
                ax.axhline(limit, color=THRESHOLD, linestyle="--", linewidth=0.8)
        if report.plan_joints is not None:
            at = [(p.observed_s, report.plan_joints[p.index, j]) for p in report.points
                  if p.reached and p.observed_s is not None]
            if at:
                ax.plot(*np.array(at).T, ".", color=IDEAL, markersize=4)
        ax.set_title(f"joint {j + 1} (deg)", fontsize=9)
        ax.set_xlabel("time (s)", fontsize=8)
        ax.tick_params(labelsize=7)
