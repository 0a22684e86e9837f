"""Test suites: several diverse trajectories that together cover the cell.

scene -> graph -> :func:`suite_scene` (the items to cover,
:mod:`.coverage`; the proved bounds, :mod:`.bounds`; the trajectories,
:mod:`.search` and :mod:`.exact`; how they differ, :mod:`.diversity`) ->
:class:`Suite`, the suite file (:mod:`.result`) -> programs
(:mod:`.programs`) -> checks of the logs (:mod:`.check`).

No stage before this one imports it; OR-Tools is loaded only when a
search runs.
"""

from __future__ import annotations

from .coverage import COVERAGES, Coverage, coverage_of
from .result import Suite, SuiteFile, read_suite
from .run import check_suite_request, suite_scene, suite_spec_with

__all__ = [
    "COVERAGES",
    "Coverage",
    "coverage_of",
    "Suite",
    "SuiteFile",
    "read_suite",
    "check_suite_request",
    "suite_scene",
    "suite_spec_with",
]
