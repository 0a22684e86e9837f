"""The report's interactive figures, as plotly figure dictionaries.

Contract: each function returns a plain ``dict`` (``{"data": [...],
"layout": {...}}``) that plotly.js draws, with no plotly import: numbers are
numpy arrays (plotly writes them as typed arrays), so a figure's bytes are
the same for the same input. Every trace has a ``name`` (what the legend
shows and the tests look for); traces a reader turns on and off are in the
legend, those off at first have ``visible: "legendonly"``.

- :func:`cell_figure`: the cell in 3D: the workspace (wireframe), every zone
  as its surface mesh (:func:`robtest.emit.surfaces.surface_of`: implicit
  regions too), the points (names on hover), the reachable moves and the
  blocked moves by blocker (off at first, at most :data:`MOVE_TRACE_LIMIT`
  pairs each: beyond, every k-th, said in the name), the trajectory coloured
  by its order (the PNG's ramp, :func:`order_scale`) with its start and end, and with a
  check the observed path, the failed moves and the points missed.
- :func:`moves_figure`: the cost (or length) of each move along the trajectory.
- :func:`joints_figure`: a joint path against the joint limits.
- :func:`deviation_figure`: an execution's deviation along the path (over
  time, each sample bin's largest) and each move's largest deviation, with
  the threshold and the failed moves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..check.compare import CheckReport
from ..emit.outlines import Outline
from ..emit.picture import drawing_frame
from ..emit.surfaces import surface_of
from ..graph.model import Graph
from ..plan import Plan
from ..scene.model import Scene
from ..shapes import kind_of

__all__ = [
    "JointPath",
    "cell_figure",
    "moves_figure",
    "joints_figure",
    "deviation_figure",
    "MOVE_TRACE_LIMIT",
    "SAMPLE_LIMIT",
    "peak_samples",
    "NAME_LIMIT",
    "ORDER_STOPS",
    "order_scale",
    "order_colours",
]

#: At most this many samples are drawn over time (each run of samples' largest deviation).
SAMPLE_LIMIT = 5_000


def peak_samples(times: np.ndarray, values: np.ndarray, limit: int) -> tuple[np.ndarray, np.ndarray]:
    """At most ``limit`` samples: each of ``limit`` equal runs' largest value and its time.

    Parameters
    ----------
    times, values : (k,) float

    Returns
    -------
    (times, values) : two (min(k, limit),) float
        ``times`` and ``values`` themselves when ``k <= limit``.

    Examples
    --------
    >>> t, v = peak_samples(np.arange(6.0), np.array([0, 3, 1, 0, 2, 5.0]), 2)
    >>> t.tolist(), v.tolist()
    ([1.0, 5.0], [3.0, 5.0])
    """
    if len(times) <= limit:
        return times, values
    edges = np.linspace(0, len(times), limit + 1).astype(int)
    run = np.repeat(np.arange(limit), np.diff(edges))
    # the first sample of each run at the run's largest value
    peak = np.maximum.reduceat(values, edges[:-1])
    at_peak = np.flatnonzero(values == peak[run])
    first = at_peak[np.unique(run[at_peak], return_index=True)[1]]
    return times[first], values[first]

#: At most this many pairs per trace of moves (reachable, or blocked by one blocker).
MOVE_TRACE_LIMIT = 20_000
#: Point names are written beside the points up to this many points (always on hover).
NAME_LIMIT = 30
#: Stops of the colour scale of the order along the trajectory: the PNG's ramp.
ORDER_STOPS = 11

ZONE_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#bcbd22", "#17becf")
WORKSPACE_COLOUR = "#bfbfbf"
MOVE_COLOUR = "#8c8c8c"
START_COLOUR = "#32cd32"
END_COLOUR = "#ff0000"
FAIL_COLOUR = "#d62728"
PASS_COLOUR = "#2ca02c"
OBSERVED_COLOUR = "#ff7f0e"
IDEAL_COLOUR = "#1f77b4"


@dataclass(frozen=True, eq=False)
class JointPath:
    """An arm's joint angles along the trajectory.

    ``angles_deg`` ``(m, j) float`` (one row per waypoint or sample, one
    column per joint, degrees); ``lower_deg`` and ``upper_deg`` ``(j,) float``
    the joint limits, or None when unknown; ``labels`` ``m`` row names (the
    waypoints' names) or None.
    """

    angles_deg: np.ndarray
    lower_deg: np.ndarray | None = None
    upper_deg: np.ndarray | None = None
    labels: tuple[str, ...] | None = None


# -- helpers -----------------------------------------------------------------------

def order_colours(count: int) -> list[str]:
    """``count`` colours ``#rrggbb`` from the start to the end of the PNG's order ramp."""
    from ..emit.picture import order_colours_rgba

    return ["#%02x%02x%02x" % tuple(int(round(255 * c)) for c in rgba[:3])
            for rgba in order_colours_rgba(count)]


def order_scale() -> list[list]:
    """The order ramp as a plotly colour scale ``[[0, colour], ..., [1, colour]]``."""
    return [[k / (ORDER_STOPS - 1), colour] for k, colour in enumerate(order_colours(ORDER_STOPS))]


def _f32(values) -> np.ndarray:
    """Coordinates for the page: float32 halves the file, 0.1 um is far below what is drawn."""
    return np.asarray(values, dtype=np.float32)


def _polylines(lines) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Polylines ``(k_i, 3)`` as one trace's x, y, z, NaN between them (plotly's gaps)."""
    if not lines:
        return (np.zeros(0, np.float32),) * 3
    gap = np.full((1, 3), np.nan)
    joined = np.vstack([part for line in lines for part in (np.asarray(line, float), gap)][:-1])
    return _f32(joined[:, 0]), _f32(joined[:, 1]), _f32(joined[:, 2])


def _segments(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Segments ``a -> b`` ``(m, 3)`` as one trace's x, y, z: a, b, NaN for each."""
    out = np.full((len(a), 3, 3), np.nan)
    out[:, 0], out[:, 1] = a, b
    flat = out.reshape(-1, 3)[:-1] if len(a) else np.zeros((0, 3))
    return _f32(flat[:, 0]), _f32(flat[:, 1]), _f32(flat[:, 2])


def _thinned(count: int, limit: int) -> int:
    """The stride that keeps at most ``limit`` of ``count`` items."""
    return max(1, math.ceil(count / limit))


def _pairs_trace(graph: Graph, mask: np.ndarray, name: str, colour: str, width: float) -> dict:
    """A legend-only trace of the pairs ``i < j`` where ``mask | mask.T``, thinned to the limit."""
    i, j = np.nonzero(np.triu(mask | mask.T, k=1))
    stride = _thinned(len(i), MOVE_TRACE_LIMIT)
    label = f"{name} ({len(i):,})" if stride == 1 else f"{name} ({len(i):,}; 1 in {stride} drawn)"
    x, y, z = _segments(graph.positions[i[::stride]], graph.positions[j[::stride]])
    return {"type": "scatter3d", "mode": "lines", "name": label, "x": x, "y": y, "z": z,
            "line": {"color": colour, "width": width}, "opacity": 0.5, "hoverinfo": "skip",
            "visible": "legendonly"}


def zone_colour(k: int) -> str:
    return ZONE_COLOURS[k % len(ZONE_COLOURS)]


def _blocker_colour(name: str, scene: Scene | None) -> str:
    if scene is not None:
        for k, zone in enumerate(scene.zones):
            if zone.name == name:
                return zone_colour(k)
    return {"workspace": "#7f7f7f", "cost": "#000000"}.get(name, "#000000")


# -- the cell ---------------------------------------------------------------------

def _shape_traces(shape, frame, name: str, colour: str, opacity: float, legend: str) -> list[dict]:
    """The shape as its surface mesh (else its outline's lines), named ``legend``."""
    mesh = surface_of(shape, frame)
    if mesh is not None and len(mesh.faces):
        v, f = mesh.vertices, mesh.faces.astype(np.int32)
        return [{"type": "mesh3d", "name": legend, "x": _f32(v[:, 0]), "y": _f32(v[:, 1]),
                 "z": _f32(v[:, 2]), "i": f[:, 0], "j": f[:, 1], "k": f[:, 2], "color": colour,
                 "opacity": opacity, "flatshading": False, "showlegend": True,
                 "hovertemplate": f"{name}<extra></extra>",
                 "lighting": {"ambient": 0.6, "diffuse": 0.6, "specular": 0.1}}]
    outline: Outline = kind_of(shape).outline(shape, frame)
    x, y, z = _polylines(outline.lines)
    return [{"type": "scatter3d", "mode": "lines", "name": legend, "x": x, "y": y, "z": z,
             "line": {"color": colour, "width": 2, "dash": "dash" if outline.dashed else "solid"},
             "hovertemplate": f"{name}<extra></extra>"}]


def cell_figure(plan: Plan, scene: Scene | None = None, graph: Graph | None = None,
                check: CheckReport | None = None) -> dict:
    """The cell in 3D (see the module's contract); without a scene, the trajectory alone.

    Parameters
    ----------
    plan : Plan
    scene : Scene, optional
        Workspace, zones, points; without it only the plan's waypoints are drawn.
    graph : Graph, optional
        The scene's graph: its reachable and blocked moves (needs ``scene``).
    check : CheckReport, optional
        An execution judged against ``plan``.

    Returns
    -------
    dict
        ``{"data": [...], "layout": {...}}``.
    """
    data: list[dict] = []
    path = np.array([w.at for w in plan.waypoints], float).reshape(-1, 3)
    if scene is not None:
        positions = scene.positions.reshape(-1, 3)
        names = list(scene.names)
        frame = drawing_frame(scene, positions)
        outline = kind_of(scene.workspace).outline(scene.workspace, frame)
        x, y, z = _polylines(outline.lines)
        data.append({"type": "scatter3d", "mode": "lines", "name": "workspace", "x": x, "y": y, "z": z,
                     "line": {"color": WORKSPACE_COLOUR, "width": 1}, "hoverinfo": "skip"})
        for k, zone in enumerate(scene.zones):
            kind = kind_of(zone.shape)
            note = "" if kind.describe is None else f": {kind.describe(zone.shape)}"
            legend = f"{zone.name} ({kind.name}{note})"
            data += _shape_traces(zone.shape, frame, zone.name, zone_colour(k), 0.45, legend)
    else:  # the points the trajectory visits, each once
        first = {w.name: w.at for w in reversed(plan.waypoints)}
        names = list(dict.fromkeys(w.name for w in plan.waypoints))
        positions = np.array([first[n] for n in names], float).reshape(-1, 3)
    if graph is not None and scene is not None:
        off = ~np.eye(graph.n, dtype=bool)
        data.append(_pairs_trace(graph, graph.arcs & off, "reachable moves", MOVE_COLOUR, 1))
        codes = graph.blocked_by
        for b, blocker in enumerate(graph.blockers):
            mask = (codes == b) & off & ~graph.arcs
            if mask.any():
                data.append(_pairs_trace(graph, mask, f"blocked by {blocker}",
                                         _blocker_colour(blocker, scene), 1))
    data.append(_points_trace(names, positions, plan))
    if len(path) > 1:
        data += _trajectory_traces(plan, path)
    if len(path):
        data.append(_end_trace("start", plan.path[0], path[0], START_COLOUR, "circle"))
    if len(path) > 1:
        data.append(_end_trace("end", plan.path[-1], path[-1], END_COLOUR, "square"))
    if check is not None:
        data += _check_traces(check, path)
    layout = {
        "title": {"text": "The cell: workspace, zones, points and the trajectory"},
        "height": 720,
        "margin": {"l": 0, "r": 0, "t": 40, "b": 0},
        "legend": {"itemsizing": "constant", "x": 0.0, "y": 1.0},
        "uirevision": "cell",
        "scene": {"aspectmode": "data", "xaxis": {"title": {"text": "x (mm)"}},
                  "yaxis": {"title": {"text": "y (mm)"}}, "zaxis": {"title": {"text": "z (mm)"}},
                  "camera": {"eye": {"x": 1.4, "y": -1.6, "z": 0.9}}},
    }
    return {"data": data, "layout": layout}


def _points_trace(names, positions: np.ndarray, plan: Plan) -> dict:
    visits: dict[str, list[int]] = {}
    for k, name in enumerate(plan.path):
        visits.setdefault(name, []).append(k)
    hover = [f"{n}" + (f"<br>visit {', '.join(map(str, visits[n]))}" if n in visits else "<br>not visited")
             for n in names]
    named = len(names) <= NAME_LIMIT
    return {"type": "scatter3d", "mode": "markers+text" if named else "markers", "name": "points",
            "x": _f32(positions[:, 0]), "y": _f32(positions[:, 1]), "z": _f32(positions[:, 2]),
            "text": list(names), "hovertext": hover, "textposition": "top center",
            "marker": {"size": 3 if len(names) > 100 else 4, "color": "#000000"},
            "hovertemplate": "%{hovertext}<br>(%{x:.1f}, %{y:.1f}, %{z:.1f}) mm<extra></extra>"}


def _trajectory_traces(plan: Plan, path: np.ndarray) -> list[dict]:
    """The trajectory coloured by step, and its legend entry.

    plotly.js's legend cannot draw a line whose colour is an array (it warns
    and draws black), so the legend shows a one-colour stand-in of the same
    legend group: clicking it hides or shows the trajectory all the same.
    """
    hover = [f"step {k}: {name}" for k, name in enumerate(plan.path)]
    width = 6 if len(path) <= 50 else 3
    name = f"trajectory ({len(path) - 1} moves)"
    line = {"type": "scatter3d", "mode": "lines", "name": name, "legendgroup": "trajectory",
            "showlegend": False, "x": _f32(path[:, 0]), "y": _f32(path[:, 1]), "z": _f32(path[:, 2]),
            "hovertext": hover,
            "line": {"color": list(range(len(path))), "colorscale": order_scale(), "width": width,
                     "cmin": 0, "cmax": max(len(path) - 1, 1),
                     "colorbar": {"title": {"text": "step"}, "len": 0.5, "thickness": 12,
                                  "dtick": max(1, math.ceil((len(path) - 1) / 8))}},
            "hovertemplate": "%{hovertext}<extra></extra>"}
    legend = {"type": "scatter3d", "mode": "lines", "name": name, "legendgroup": "trajectory",
              "x": [None], "y": [None], "z": [None], "hoverinfo": "skip",
              "line": {"color": order_colours(3)[1], "width": width}}
    return [line, legend]


def _end_trace(label: str, name: str, at: np.ndarray, colour: str, symbol: str) -> dict:
    return {"type": "scatter3d", "mode": "markers", "name": f"{label} ({name})",
            "x": _f32([at[0]]), "y": _f32([at[1]]), "z": _f32([at[2]]),
            "marker": {"size": 8, "color": colour, "symbol": symbol, "line": {"color": "#000000", "width": 1}},
            "hovertemplate": f"{label}: {name}<extra></extra>"}


def _check_traces(check: CheckReport, path: np.ndarray) -> list[dict]:
    """The observed path (thinned), the failed moves along the ideal path, the missed points."""
    observed = check.positions_mm
    stride = _thinned(len(observed), SAMPLE_LIMIT * 4)
    shown = observed[::stride]
    traces = [{"type": "scatter3d", "mode": "lines", "name": "observed (log)",
               "x": _f32(shown[:, 0]), "y": _f32(shown[:, 1]), "z": _f32(shown[:, 2]),
               "line": {"color": OBSERVED_COLOUR, "width": 2}, "hoverinfo": "skip"}]
    failed = check.failed_moves
    if failed and len(path) > 1:
        starts = np.array([path[m.index - 1] for m in failed])
        ends = np.array([path[m.index] for m in failed])
        x, y, z = _segments(starts, ends)
        hover = []
        for m in failed:
            worst = "-" if m.max_mm is None else f"{m.max_mm:.3f} mm"
            hover += [f"move {m.index}: {m.start} -> {m.end}, max {worst}"] * 3
        traces.append({"type": "scatter3d", "mode": "lines", "name": f"failed moves ({len(failed)})",
                       "x": x, "y": y, "z": z, "hovertext": hover[:-1],
                       "line": {"color": FAIL_COLOUR, "width": 10}, "opacity": 0.8,
                       "hovertemplate": "%{hovertext}<extra></extra>"})
    missed = [p for p in check.points if not p.passed]
    if missed:
        at = np.array([path[p.index] for p in missed])
        hover = [f"{p.name}: " + ("; ".join(p.problems(check.thresholds)) or "failed") for p in missed]
        traces.append({"type": "scatter3d", "mode": "markers", "name": f"failed points ({len(missed)})",
                       "x": _f32(at[:, 0]), "y": _f32(at[:, 1]), "z": _f32(at[:, 2]), "hovertext": hover,
                       "marker": {"size": 7, "color": FAIL_COLOUR, "symbol": "x"},
                       "hovertemplate": "%{hovertext}<extra></extra>"})
    return traces


# -- the moves along the trajectory -------------------------------------------------

def moves_figure(plan: Plan, scene: Scene | None = None) -> dict:
    """Each move's cost (with a scene: its cost matrix) or length (without), in order.

    Returns
    -------
    dict
        A bar chart, the bars coloured by the order as the trajectory is.
    """
    path = np.array([w.at for w in plan.waypoints], float).reshape(-1, 3)
    count = len(path) - 1
    if scene is not None:
        index = {name: k for k, name in enumerate(scene.names)}
        rows = [index[n] for n in plan.path]
        values = scene.cost[rows[:-1], rows[1:]]
        what = "cost"
    else:
        values = np.linalg.norm(np.diff(path, axis=0), axis=1)
        what = "length (mm)"
    hover = [f"move {k + 1}: {plan.path[k]} -> {plan.path[k + 1]}" for k in range(count)]
    data = [{"type": "bar", "name": f"{what} per move", "x": np.arange(1, count + 1, dtype=np.int32),
             "y": np.asarray(values, float), "hovertext": hover,
             "marker": {"color": order_colours(count)},
             "hovertemplate": "%{hovertext}<br>" + what + " %{y:.3f}<extra></extra>"}]
    layout = {"title": {"text": f"The {what.split()[0]} of each move, in order"}, "height": 320,
              "margin": {"l": 60, "r": 20, "t": 40, "b": 50}, "bargap": 0.1 if count < 100 else 0.0,
              "xaxis": {"title": {"text": "move"}}, "yaxis": {"title": {"text": what}}}
    return {"data": data, "layout": layout}


# -- joints ------------------------------------------------------------------------------

def joints_figure(joints: JointPath) -> dict:
    """One panel per joint: its angle along the path, its limits dashed, the rows beyond them marked."""
    angles = np.asarray(joints.angles_deg, float)
    rows, count = angles.shape
    steps = np.arange(rows, dtype=np.int32)
    labels = list(joints.labels) if joints.labels is not None else [str(k) for k in range(rows)]
    data, layout = [], {"title": {"text": "The joint path against the joint limits"},
                        "height": 140 * count + 80, "showlegend": False,
                        "margin": {"l": 70, "r": 20, "t": 40, "b": 40}}
    gap = 0.03
    height = (1.0 - gap * (count - 1)) / count
    for j in range(count):
        axis = "" if j == 0 else str(j + 1)
        low = None if joints.lower_deg is None else float(joints.lower_deg[j])
        high = None if joints.upper_deg is None else float(joints.upper_deg[j])
        data.append({"type": "scatter", "mode": "lines+markers" if rows <= 100 else "lines",
                     "name": f"J{j + 1}", "x": steps, "y": angles[:, j], "xaxis": f"x{axis}",
                     "yaxis": f"y{axis}", "text": labels, "line": {"color": IDEAL_COLOUR, "width": 1.5},
                     "marker": {"size": 4},
                     "hovertemplate": f"J{j + 1} " + "%{y:.2f} deg at %{text}<extra></extra>"})
        beyond = np.zeros(rows, bool)
        for limit, sign in ((low, -1.0), (high, 1.0)):
            if limit is None:
                continue
            beyond |= sign * (angles[:, j] - limit) > 0
            data.append({"type": "scatter", "mode": "lines", "name": f"J{j + 1} limit",
                         "x": np.array([0, max(rows - 1, 1)], np.int32), "y": np.array([limit, limit]),
                         "xaxis": f"x{axis}", "yaxis": f"y{axis}", "hoverinfo": "skip",
                         "line": {"color": FAIL_COLOUR, "dash": "dash", "width": 1}})
        if beyond.any():
            data.append({"type": "scatter", "mode": "markers", "name": f"J{j + 1} beyond its limits",
                         "x": steps[beyond], "y": angles[beyond, j], "xaxis": f"x{axis}",
                         "yaxis": f"y{axis}", "text": [labels[k] for k in np.flatnonzero(beyond)],
                         "marker": {"color": FAIL_COLOUR, "size": 8 if rows <= 100 else 4, "symbol": "x"},
                         "hovertemplate": f"J{j + 1} " + "%{y:.2f} deg at %{text}: beyond the limit"
                                          "<extra></extra>"})
        top = 1.0 - j * (height + gap)
        layout[f"yaxis{axis}"] = {"domain": [top - height, top], "title": {"text": f"J{j + 1} (deg)"},
                                  "anchor": f"x{axis}"}
        layout[f"xaxis{axis}"] = {"anchor": f"y{axis}", "showticklabels": j == count - 1,
                                  **({"matches": "x"} if j else {}),
                                  **({"title": {"text": "point along the path"}} if j == count - 1 else {})}
    return {"data": data, "layout": layout}


# -- an execution ---------------------------------------------------------------------------

def deviation_figure(check: CheckReport) -> dict:
    """Top: the deviation over time (each bin's largest), the threshold and the failed moves
    shaded; bottom: each move's largest deviation, red where the move failed."""
    times, deviation = peak_samples(check.times_s, check.deviation_mm, SAMPLE_LIMIT)
    threshold = check.thresholds.max_deviation_mm
    moves = check.moves
    worst = np.array([np.nan if m.max_mm is None else m.max_mm for m in moves], float)
    colours = [PASS_COLOUR if m.passed else FAIL_COLOUR for m in moves]
    hover = [f"move {m.index}: {m.start} -> {m.end}<br>"
             f"{'pass' if m.passed else 'FAIL: ' + '; '.join(m.problems(check.thresholds))}" for m in moves]
    label = "deviation" if len(times) == len(check.times_s) else \
        f"deviation (largest of every {len(check.times_s) // len(times)} samples)"
    data = [
        {"type": "scatter", "mode": "lines", "name": label, "x": times, "y": deviation,
         "line": {"color": OBSERVED_COLOUR, "width": 1}, "xaxis": "x", "yaxis": "y",
         "hovertemplate": "%{x:.3f} s: %{y:.3f} mm<extra></extra>"},
        {"type": "scatter", "mode": "lines", "name": f"threshold {threshold:g} mm",
         "x": np.array([times[0], times[-1]]), "y": np.array([threshold, threshold]),
         "line": {"color": FAIL_COLOUR, "dash": "dash", "width": 1}, "xaxis": "x", "yaxis": "y",
         "hoverinfo": "skip"},
        {"type": "bar", "name": "largest deviation per move", "x": np.array([m.index for m in moves], np.int32),
         "y": worst, "marker": {"color": colours}, "hovertext": hover, "xaxis": "x2", "yaxis": "y2",
         "hovertemplate": "%{hovertext}<br>max %{y:.3f} mm<extra></extra>"},
        {"type": "scatter", "mode": "lines", "name": f"threshold {threshold:g} mm (per move)",
         "x": np.array([0.5, len(moves) + 0.5]), "y": np.array([threshold, threshold]),
         "line": {"color": FAIL_COLOUR, "dash": "dash", "width": 1}, "xaxis": "x2", "yaxis": "y2",
         "hoverinfo": "skip", "showlegend": False},
    ]
    shapes = []
    for move in check.failed_moves:
        mine = check.times_s[check.move == move.index]
        if mine.size:
            shapes.append({"type": "rect", "xref": "x", "yref": "y domain", "x0": float(mine.min()),
                           "x1": float(mine.max()), "y0": 0, "y1": 1, "fillcolor": FAIL_COLOUR,
                           "opacity": 0.12, "line": {"width": 0}, "layer": "below"})
    verdict = "PASS" if check.passed else f"FAIL ({len(check.failed_moves)} of {len(moves)} moves)"
    layout = {
        "title": {"text": f"The deviation along the path: {verdict}"}, "height": 560,
        "margin": {"l": 70, "r": 20, "t": 80, "b": 50}, "shapes": shapes,
        "bargap": 0.1 if len(moves) < 100 else 0.0,
        "legend": {"orientation": "h", "x": 1.0, "xanchor": "right", "y": 1.02, "yanchor": "bottom"},
        "xaxis": {"anchor": "y", "title": {"text": "time (s)"}},
        "yaxis": {"domain": [0.55, 1.0], "title": {"text": "deviation (mm)"}, "rangemode": "tozero"},
        "xaxis2": {"anchor": "y2", "title": {"text": "move"}},
        "yaxis2": {"domain": [0.0, 0.4], "title": {"text": "largest (mm)"}, "rangemode": "tozero"},
    }
    return {"data": data, "layout": layout}
