"""``robtest bench paper``: the paper's Table I and Fig. 7, reproduced side by side.

Contract: the protocol of the paper's Section IV-B. For every size and run
a cloud of points is drawn uniformly in the workspace outside the robot's
unreachable zone (:func:`robtest.bench.instances.paper_scene`, seed
``1000 * size + run``, recorded), its graph is built (the CCBG time and
Rho), and each method searches it with distance costs and free ends:
``dfs`` is :func:`robtest.solve.dfs.solve_dfs` (the paper's revised DFS),
``tco`` the registered ``cpsat`` solver (the paper's TCO). Each search runs
once, up to ``max(timeout, largest cutoff)``, recording every improvement
``(elapsed, cost)`` through ``on_progress``; Table I counts a proof only
within ``timeout``, Fig. 7 reads the best cost within each cutoff from that
record instead of rerunning.

The work is split in four: :mod:`.record` (the configuration, one typed
record per run, ``runs.json``), :mod:`.measure` (one graph build, one timed
search), :mod:`.running` (the runs one after the other, or as campaign
tasks (:mod:`robtest.campaign.paper`) on a dask cluster, resuming either way) and
:mod:`.stats` / :mod:`.writing` (the tables from the runs alone, as
Markdown, CSV and PNG). By default timed searches run one after the other:
CP-SAT uses every core itself, and two searches side by side on a 2-core
machine would slow each other down; graph building takes milliseconds and
gains nothing from parallel processes. On a cluster the runs go N at a
time, for many instances and for resuming long evaluations.
"""

from .record import (
    METHODS,
    QUICK,
    GraphRun,
    PaperConfig,
    SearchRun,
    instance_seed,
    load_runs,
    paper_figures,
    run_from_dict,
    runs_document,
)
from .running import PaperResult, run_paper
from .stats import fig7_rows, table1_rows
from .writing import paper_files, table1_markdown

__all__ = [
    "METHODS",
    "QUICK",
    "PaperConfig",
    "GraphRun",
    "SearchRun",
    "PaperResult",
    "instance_seed",
    "load_runs",
    "paper_figures",
    "paper_files",
    "run_from_dict",
    "run_paper",
    "runs_document",
    "table1_rows",
    "table1_markdown",
    "fig7_rows",
]
