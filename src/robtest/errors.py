"""Every error robtest raises on purpose, in one hierarchy, each with its exit status.

Contract: :class:`RobtestError` is the base of every error class of the
package. Its subclasses fall in two families, told apart by
``exit_status``:

- the user's: bad input or a request that is refused (a scene, a result
  file, a log, an option, an output file that would be overwritten). The
  command line prints the message, which says where and what, and exits
  with status 2;
- robtest's own (:class:`InternalError`): a broken promise inside robtest,
  such as a solver's answer that breaks its contract. The command line
  prints the message with a request for a report and exits with status 3.

Interruptions are not errors: SIGTERM raises :class:`Terminated`, a
:class:`KeyboardInterrupt` like Ctrl-C's, so that code which handles one
handles both (see :mod:`robtest.interrupt`).
"""

from __future__ import annotations

__all__ = [
    "RobtestError",
    "SceneError",
    "ExpressionError",
    "InfeasibleError",
    "EmitError",
    "LogFormatError",
    "PlanFileError",
    "OutputError",
    "LimitError",
    "BuildStopped",
    "FaultError",
    "BenchConfigError",
    "PathError",
    "InternalError",
    "SolutionError",
    "SolverError",
    "JointPathError",
    "Terminated",
    "MissingExtraError",
    "ArmError",
    "CampaignError",
    "GraphFileError",
    "MotionError",
    "MeshError",
    "SuiteError",
]


class RobtestError(Exception):
    """Base of every error robtest raises on purpose; by default the user's (status 2)."""

    #: The command line's exit status for this error.
    exit_status = 2


class SceneError(RobtestError):
    """A scene file has one or more problems.

    Parameters
    ----------
    problems : list of str
        Every problem found, each starting with where it is
        (``zones[2].radius: must be > 0, got -5``).
    source : str, optional
        The file the problems are in, printed before them.
    """

    def __init__(self, problems: list[str], source: str | None = None):
        self.problems = list(problems)
        self.source = source
        head = f"{source}: " if source else ""
        if len(self.problems) == 1:
            text = head + self.problems[0]
        else:
            text = head + f"{len(self.problems)} problems\n" + "\n".join(
                f"  {p}" for p in self.problems
            )
        super().__init__(text)


class ExpressionError(RobtestError):
    """An inequality's text (an implicit zone's) cannot be read.

    Parameters
    ----------
    column : int
        1-based column of the character where reading failed.
    reason : str
        What was expected or found there.
    """

    def __init__(self, column: int, reason: str):
        self.column = column
        self.reason = reason
        super().__init__(f"col {column}: {reason}")


class InfeasibleError(RobtestError):
    """Search options that no trajectory can meet, found before any search (a start naming no point)."""


class EmitError(RobtestError):
    """A plan cannot be written as a program in the requested language."""


class LogFormatError(RobtestError):
    """An execution log cannot be read (missing column, bad number, ...)."""


class PlanFileError(RobtestError):
    """A result file given to ``simulate`` or ``check`` is not one robtest wrote, or is damaged.

    Parameters
    ----------
    problems : str or list of str
        One message, or every problem found, each starting with where it is
        (``plan.json:12: search.min_cost: must be a number, got 'abc'``).
    """

    def __init__(self, problems: str | list[str]):
        self.problems = [problems] if isinstance(problems, str) else list(problems)
        if len(self.problems) == 1:
            text = self.problems[0]
        else:
            text = f"{len(self.problems)} problems\n" + "\n".join(f"  {p}" for p in self.problems)
        super().__init__(text)


class OutputError(RobtestError):
    """An output file cannot be written (exists and is not ours, no permission, ...)."""


class LimitError(RobtestError):
    """A request that would need more than a limit allows (memory, time): refused before the work.

    The message names the estimate, the limit and the options that change them.
    """


class BuildStopped(RobtestError):
    """Building a graph stopped before its end: its deadline passed (or will: see
    :data:`robtest.graph.build.HOPELESS_FACTOR`), or a stop was asked.

    Attributes
    ----------
    done, total : int
        Unordered pairs decided, of all of them.
    elapsed_s : float
        Time spent building.
    estimate_s : float
        The whole build's time, extrapolated from the pairs done (by default
        from ``elapsed_s``; inf when none were done).
    what : str
        What ``done`` and ``total`` count: ``"pairs"`` of points, or with an
        arm ``"arm moves"`` (the proofs of the moves) or ``"link checks"``
        (the arcs the link filter looks at), the stage the build stopped in.
    """

    def __init__(self, done: int, total: int, elapsed_s: float, estimate_s: float | None = None,
                 what: str = "pairs"):
        self.done, self.total, self.elapsed_s, self.what = done, total, elapsed_s, what
        if estimate_s is None:
            estimate_s = elapsed_s * total / done if done else float("inf")
        self.estimate_s = estimate_s
        super().__init__(f"the graph was stopped after {done} of its {total} {what} "
                         f"({elapsed_s:.1f} s); it needs about {estimate_s:.1f} s in all")


class FaultError(RobtestError):
    """A ``--fault`` that cannot be applied (unknown kind, bad amount, ...)."""


class BenchConfigError(RobtestError):
    """A benchmark's configuration cannot be run (unknown method, bad size, ...)."""


class PathError(RobtestError):
    """A sequence of points is not a trajectory the search options allow."""


class InternalError(RobtestError):
    """robtest broke one of its own promises: a bug to report (status 3)."""

    exit_status = 3


class SolutionError(InternalError):
    """A solver's answer breaks a promise of its status (bound, cost, path)."""


class SolverError(InternalError):
    """A solver returned an answer that fails the solver-agnostic checks of its contract.

    :func:`robtest.plan.plan_scene` raises it, naming the solver, when
    :func:`robtest.solve.validate.check_solution` rejects the solver's own
    answer: the input was fine, the solver is wrong.
    """


class JointPathError(InternalError):
    """A plan's joint path fails the arm's own re-check of its moves (:mod:`robtest.arm.path`).

    The graph promised every move it offered the search; a path that the arm,
    decided again without the graph, does not follow is a bug.
    """


class Terminated(KeyboardInterrupt):
    """The process received SIGTERM; raised in the main thread like Ctrl-C's KeyboardInterrupt."""


class MissingExtraError(RobtestError):
    """A feature needs an optional extra that is not installed (``pip install 'robtest[report]'``)."""


class ArmError(RobtestError):
    """An arm that cannot be used: unknown catalog name, parameters that make no arm, a kind not supported."""


class CampaignError(RobtestError):
    """A campaign cannot run: a missing optional dependency, an unusable store or cluster."""


class GraphFileError(RobtestError):
    """A columnar graph file cannot be read: missing, damaged, or not one robtest wrote."""


class MotionError(RobtestError):
    """A plan's path that its arm cannot follow in joint space.

    Unreachable on the plan's branch, a singularity on the way (the joints
    jump), or joints at the points a turn away from where the continuous
    motion gets: found when the arm's motion is simulated or timed.
    """


class MeshError(RobtestError):
    """A mesh file (STL, OBJ) cannot be read as a triangle mesh: damaged, truncated, empty.

    Parameters
    ----------
    message : str
        What is wrong, without the file's name (the scene adds where).
    line : int, optional
        The 1-based line of a text file where it is wrong, when known.
    """

    def __init__(self, message: str, line: int | None = None):
        self.line = line
        super().__init__(message)


class SuiteError(RobtestError):
    """A test suite cannot be built or checked as asked: a coverage the scene cannot give (zones
    asked for and none near any move), or logs that do not match a suite's trajectories."""
