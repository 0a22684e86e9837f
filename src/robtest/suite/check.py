"""Checking a suite's executions: one log per trajectory, one verdict for the suite.

Contract: :func:`check_suite` judges log k against trajectory k of a suite
file (:func:`robtest.check.check_execution`, each with the thresholds
its result file carries unless the caller's override them) and returns the
reports in order; the suite passes when every trajectory does.
:func:`suite_junit_xml` is the JUnit XML of them all: one ``<testsuites>``
holding one ``<testsuite>`` per trajectory (``robtest check <scene>
trajectory <k>``, its testcases those of :func:`robtest.check.junit_xml`
with classname ``robtest.check.<scene>.trajectory<k>``), the totals summed;
the same reports give the same bytes. :func:`suite_check_dict` is the
``--json`` report.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

from ..check.compare import CheckReport, check_execution, thresholds_for
from ..check.junit import junit_xml
from ..errors import SuiteError
from .result import SuiteFile

__all__ = ["SuiteCheck", "check_suite", "suite_junit_xml", "suite_check_dict"]


@dataclass(frozen=True)
class SuiteCheck:
    """Each trajectory's report, in suite order; ``passed`` when all passed."""

    scene: str
    reports: tuple[CheckReport, ...]

    @property
    def passed(self) -> bool:
        return all(r.passed for r in self.reports)


def check_suite(suite: SuiteFile, traces, align: str = "departure", timing: str = "move",
                **thresholds) -> SuiteCheck:
    """Judge ``traces`` (one :class:`~robtest.check.Trace` per trajectory, in order).

    Parameters
    ----------
    suite : SuiteFile
    traces : sequence of Trace
    align, timing : str
        As :func:`robtest.check.check_execution`.
    **thresholds
        Overrides of :func:`robtest.check.thresholds_for` (None: the result file's, else the default).

    Raises
    ------
    SuiteError
        Not one log per trajectory.
    """
    if len(traces) != len(suite.trajectories):
        raise SuiteError(
            f"the suite of {suite.scene!r} has {len(suite.trajectories)} trajectories: give "
            f"{len(suite.trajectories)} logs, one per trajectory in order (got {len(traces)}); "
            "a single trajectory is checked alone against its trajectory-K.json")
    reports = []
    for plan, trace in zip(suite.trajectories, traces):
        limits = thresholds_for(plan.check, **thresholds)
        reports.append(check_execution(plan, trace, limits, align=align, timing=timing))
    return SuiteCheck(suite.scene, tuple(reports))


def suite_junit_xml(check: SuiteCheck) -> str:
    """The JUnit XML of the suite (see the module's contract)."""
    scene = check.scene or "suite"
    root = ET.Element("testsuites", {"name": f"robtest check {scene}"})
    tests = failures = 0
    total = 0.0
    for k, report in enumerate(check.reports, start=1):
        one = ET.fromstring(junit_xml(report).split("\n", 1)[1])
        for suite in one.findall("testsuite"):
            suite.set("name", f"robtest check {scene} trajectory {k}")
            for case in suite.findall("testcase"):
                case.set("classname", f"robtest.check.{scene}.trajectory{k}")
            root.append(suite)
        tests += int(one.get("tests", "0"))
        failures += int(one.get("failures", "0"))
        total += float(one.get("time", "0"))
    root.set("tests", str(tests))
    root.set("failures", str(failures))
    root.set("errors", "0")
    root.set("time", f"{total:.3f}")
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def suite_check_dict(check: SuiteCheck) -> dict:
    """The ``--json`` report: the verdict and each trajectory's report."""
    return {
        "robtest": 1,
        "scene": check.scene,
        "passed": check.passed,
        "trajectories": [report.to_dict() for report in check.reports],
    }
