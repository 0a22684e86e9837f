"""``robtest demo``: the bundled example cell, end to end, as a list of steps.

Contract: :func:`run_demo` runs :data:`STEPS` in order on one
:class:`DemoRun`; each step reads what earlier steps left in it, adds its
own results, and returns the lines to print. A new stage of the tool joins
the demo by adding a step function to :data:`STEPS`. The search is
deterministic, so two demos write the same files. Files go into the output
folder through the same manifest as ``robtest plan -o``: the demo replaces
what it wrote before and nothing else.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Callable

from .emit import DEFAULT_TARGETS
from .emit.outputs import check_output_dir, output_names, plan_outputs, write_output_dir
from .graph.model import Graph
from .plan import Plan, plan_scene
from .scene.model import Scene

__all__ = ["DemoRun", "STEPS", "run_demo", "DEFAULT_DEMO_DIR", "EXAMPLE_NAME"]

DEFAULT_DEMO_DIR = "robtest-demo"
EXAMPLE_NAME = "cell.yaml"


@dataclass
class DemoRun:
    """What the demo's steps share: the output folder and each stage's result."""

    out_dir: Path
    force: bool = False
    scene: Scene | None = None
    graph: Graph | None = None
    plan: Plan | None = None
    files: dict[str, str | bytes] = field(default_factory=dict)
    written: list[Path] = field(default_factory=list)


def load_example(run: DemoRun) -> list[str]:
    """Read the bundled cell (``robtest/examples/cell.yaml``)."""
    from .scene.load import load_scene

    with resources.as_file(resources.files("robtest") / "examples" / EXAMPLE_NAME) as path:
        run.scene = load_scene(path)
    scene = run.scene
    return [f"scene      {scene.name}: {len(scene.points)} points, {len(scene.zones)} zones "
            f"({', '.join(z.name for z in scene.zones)}), clearance {scene.clearance:g} mm"]


def check_output_folder(run: DemoRun) -> list[str]:
    """Refuse at once, not after the search, when the folder holds files of the user's."""
    names = output_names(run.scene.program.module, DEFAULT_TARGETS) + list(DEMO_CHECK_FILES)
    check_output_dir(run.out_dir, names, run.force)
    return []


def build_reachability_graph(run: DemoRun) -> list[str]:
    """Decide every move of the cell (the paper's CCBG)."""
    from .graph.build import build_graph

    run.graph = build_graph(run.scene)
    g = run.graph
    blocked = ", ".join(f"{name} {count}" for name, count in g.blocked_counts().items() if count)
    return [f"graph      {g.n_arcs} of {g.n * (g.n - 1)} moves reachable (density {g.density:.2f})"
            + (f"; blocked by {blocked}" if blocked else "")]


def search_trajectory(run: DemoRun) -> list[str]:
    """Search the maximum-cost trajectory within the scene's time contract (TCO)."""
    run.plan, _ = plan_scene(run.scene, deterministic=True, graph=run.graph)
    plan = run.plan
    if not plan.path:
        return [f"search     {plan.status}: no trajectory"]
    bound = f", bound {plan.bound:.1f}" if plan.bound is not None else ""
    return [
        f"search     {plan.status}: cost {plan.cost:.1f}{bound} in {plan.solve_s:.2f} s ({plan.solver})",
        f"           {' -> '.join(plan.path)}",
    ]


#: The fault the demo's simulated execution suffers: it skips the middle point.
DEMO_FAULTS = ("miss",)
#: Failed moves the demo prints before it only counts the rest.
DEMO_FAILURES_SHOWN = 4
#: The faulty execution's log, its check picture (Fig. 6 style) and JUnit report.
DEMO_CHECK_FILES = ("execution-miss.csv", "check-miss.png", "check-miss.xml")


def check_simulated_executions(run: DemoRun) -> list[str]:
    """Simulate the program, faultless then with :data:`DEMO_FAULTS`, and judge both."""
    import numpy as np

    from .check import check_execution, parse_fault, simulate
    from .check.junit import junit_xml
    from .check.plot import check_plot
    from .check.trace import csv_from_trace
    from .emit.outputs import RESULT_NAME

    if len(run.plan.path) < 2:
        return ["check      nothing to execute: the trajectory has no move"]
    clean = check_execution(run.plan, simulate(run.plan))
    faults = [parse_fault(text) for text in DEMO_FAULTS]
    faulty_log = simulate(run.plan, faults)
    faulty = check_execution(run.plan, faulty_log)
    points = np.array([w.at for w in run.plan.waypoints], dtype=float)
    log_name, plot_name, junit_name = DEMO_CHECK_FILES
    run.files.update({
        log_name: csv_from_trace(faulty_log),
        plot_name: check_plot(faulty, points),
        junit_name: junit_xml(faulty),
    })
    lines = [
        f"check      simulated execution: {'PASS' if clean.passed else 'FAIL'}, "
        f"{len(clean.times_s)} samples, max deviation {clean.max_mm:.3f} mm",
        f"check      with fault {', '.join(DEMO_FAULTS)}: {'PASS' if faulty.passed else 'FAIL'}, "
        f"{len(faulty.failed_moves)} of {len(faulty.moves)} moves failed; never reached: "
        f"{', '.join(p.name for p in faulty.points if not p.reached) or 'none'}",
    ]
    for move in faulty.failed_moves[:DEMO_FAILURES_SHOWN]:
        lines.append(f"           move {move.index} ({move.start} -> {move.end}): "
                     f"{move.problems(faulty.thresholds)[0]}")
    if len(faulty.failed_moves) > DEMO_FAILURES_SHOWN:
        lines.append(f"           ... and {len(faulty.failed_moves) - DEMO_FAILURES_SHOWN} more")
    lines.append(f"           the picture: {run.out_dir / plot_name}; again: robtest check "
                 f"{run.out_dir / RESULT_NAME} {run.out_dir / log_name} --plot check.png")
    return lines


def write_files(run: DemoRun) -> list[str]:
    """Write the result and graph files, programs, pictures and the faulty execution's check."""
    files = plan_outputs(run.plan, run.graph, run.scene, targets=DEFAULT_TARGETS, deterministic=True)
    run.written = write_output_dir(run.out_dir, {**files, **run.files}, force=run.force)
    return [f"wrote      {path}" for path in run.written]


#: The demo, in order: (what it does, step).
STEPS: list[tuple[str, Callable[[DemoRun], list[str]]]] = [
    ("load the bundled cell", load_example),
    ("check the output folder", check_output_folder),
    ("build the reachability graph", build_reachability_graph),
    ("search the trajectory of maximum cost", search_trajectory),
    ("simulate executions and check them", check_simulated_executions),
    ("write programs, graph, pictures and checks", write_files),
]


def run_demo(out_dir: str | Path = DEFAULT_DEMO_DIR, force: bool = False,
             echo: Callable[[str], None] = print) -> DemoRun:
    """Run every step of :data:`STEPS`, passing each line they report to ``echo``.

    Parameters
    ----------
    out_dir : str or Path
        Folder for the files (created if missing).
    force : bool
        Replace files in ``out_dir`` that robtest did not write.
    echo : callable
        Receives each line of the report.

    Returns
    -------
    DemoRun
        Everything the steps produced.

    Raises
    ------
    RobtestError
        A step failed (for example ``out_dir`` holds a file of the user's with
        a name the demo writes); files are written only by the last step, all
        or nothing.
    """
    run = DemoRun(out_dir=Path(out_dir), force=force)
    for _what, step in STEPS:
        for line in step(run):
            echo(line)
    return run
