"""The suite file: ``robtest suite --json``, written and read back.

Contract: :meth:`Suite.to_dict` is the contract's suite file
``{"robtest": 1, "scene": ..., "trajectories": [RESULT, ...], "coverage":
{"moves": covered, "reachable": total, "bound": at most coverable}}``, each
RESULT a result file of :meth:`robtest.plan.Plan.to_dict` (so that one
trajectory's RESULT alone is what ``robtest check`` takes), with robtest's
additions beside them: ``status``, ``cover``, the weighted and objective
figures in ``coverage``, ``added`` (what each trajectory adds to those
before it), ``quality``, ``diversity``, ``until_covered``, the ``suite`` and
``search`` settings, ``graph``, ``time`` and, when not deterministic,
``stats``. With ``deterministic`` the times are 0 and the stats left out.
:func:`read_suite` reads a suite file back, validating every RESULT as
:func:`robtest.plan.read_plan` does (problems located as ``file:line:
trajectories[k]: field: message``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..errors import PlanFileError, SceneError
from ..io import rounded
from ..plan import RESULT_FORMAT, Plan, plan_from_dict
from ..scene.model import SearchSpec, SuiteSpec
from .diversity import Diversity

__all__ = ["Suite", "Added", "CoverageFigures", "Quality", "UntilCovered", "SuiteFile",
           "read_suite", "suite_from_dict", "is_suite_data", "is_suite_file"]


@dataclass(frozen=True)
class Added:
    """What one trajectory adds to those before it in the suite.

    ``items``/``weight`` of the coverage kind, ``moves`` (segments, or
    directed moves) new to the suite, ``cost`` and ``quality`` its cost over
    the reference's value (None without a reference).
    """

    items: int
    weight: float
    moves: int
    cost: float
    quality: float | None


@dataclass(frozen=True)
class CoverageFigures:
    """What the suite covers, out of what is reachable, and the proved bound on it.

    ``moves``/``reachable``/``bound``: counts of moves (segments; directed
    moves with ``cover: directed-moves``), the bound on what this many
    trajectories cover and the argument that gave it (``bound_by``);
    ``items``/``items_reachable``/``items_bound``: the same for the coverage
    kind's items; ``weight``/``weight_reachable``/``weight_bound``/
    ``weight_bound_by``: the weighted ones; ``zones``: zone name ->
    ``(covered, near)`` moves for ``cover: zones``.
    """

    cover: str
    moves: int
    reachable: int
    bound: int
    bound_by: str
    items: int
    items_reachable: int
    items_bound: int
    weight: float
    weight_reachable: float
    weight_bound: float
    weight_bound_by: str
    zones: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        out = {
            "moves": self.moves,
            "reachable": self.reachable,
            "bound": self.bound,
            "bound_by": self.bound_by,
            "share": rounded(self.moves / self.reachable if self.reachable else 0.0),
            "share_of_bound": rounded(self.moves / self.bound if self.bound else 0.0),
            "weight": rounded(self.weight),
            "weight_reachable": rounded(self.weight_reachable),
            "weight_bound": rounded(self.weight_bound),
            "weight_bound_by": self.weight_bound_by,
        }
        if self.cover not in ("moves", "directed-moves"):
            out["items"] = {
                "kind": self.cover,
                "covered": self.items,
                "reachable": self.items_reachable,
                "bound": self.items_bound,
                "share": rounded(self.items / self.items_reachable if self.items_reachable else 0.0),
            }
        if self.zones:
            out["zones"] = {name: {"covered": c, "near": n} for name, (c, n) in self.zones.items()}
        return out


@dataclass(frozen=True)
class Quality:
    """The quality each trajectory keeps: ``threshold = max(min_cost, min_quality x value)``.

    ``reference`` is ``optimum``, ``bound``, ``best found`` or ``none``
    (see :class:`robtest.suite.search.Reference`); ``best_*`` the single
    search's answer (None without one).
    """

    min_quality: float
    reference: str
    value: float | None
    threshold: float
    best_status: str | None = None
    best_cost: float | None = None
    best_bound: float | None = None

    def to_dict(self) -> dict:
        return {
            "min_quality": rounded(self.min_quality),
            "reference": self.reference,
            "reference_cost": rounded(self.value),
            "threshold": rounded(self.threshold),
            "best": {"status": self.best_status, "cost": rounded(self.best_cost),
                     "bound": rounded(self.best_bound)},
        }


@dataclass(frozen=True)
class UntilCovered:
    """``--until-covered``: the share asked, the count, its proved lower bound, whether reached."""

    share: float
    count: int
    lower_bound: int | None
    covered_share: float
    reached: bool

    def to_dict(self) -> dict:
        return {"share": rounded(self.share), "count": self.count, "lower_bound": self.lower_bound,
                "covered_share": rounded(self.covered_share), "reached": self.reached}


@dataclass(frozen=True)
class Suite:
    """The answer to one ``robtest suite``: the suite file's content."""

    scene: str
    status: str
    trajectories: tuple[Plan, ...]
    coverage: CoverageFigures
    added: tuple[Added, ...]
    quality: Quality
    diversity: Diversity
    settings: SuiteSpec
    search: SearchSpec
    until_covered: UntilCovered | None = None
    stopped: str | None = None
    method: str = ""
    graph_points: int = 0
    graph_arcs: int = 0
    graph_density: float = 0.0
    reach_s: float = 0.0
    solve_s: float = 0.0
    total_s: float = 0.0
    stats: dict = field(default_factory=dict)

    def to_dict(self, deterministic: bool = False) -> dict:
        """The suite file; with ``deterministic`` the times are zeroed and the stats left out."""
        s = self.settings
        out = {
            "robtest": RESULT_FORMAT,
            "scene": self.scene,
            "status": self.status,
            "cover": self.coverage.cover,
            "trajectories": [plan.to_dict(deterministic=deterministic) for plan in self.trajectories],
            "coverage": self.coverage.to_dict(),
            "added": [
                {"trajectory": k + 1, "items": a.items, "weight": rounded(a.weight), "moves": a.moves,
                 "cost": rounded(a.cost), "quality": rounded(a.quality)}
                for k, a in enumerate(self.added)
            ],
            "quality": self.quality.to_dict(),
            "diversity": self.diversity.to_dict(),
        }
        if self.until_covered is not None:
            out["until_covered"] = self.until_covered.to_dict()
        if self.stopped is not None:
            out["stopped"] = self.stopped
        out.update({
            "suite": {
                "trajectories": s.trajectories,
                "until_covered": rounded(s.until_covered),
                "cover": s.cover,
                "near": rounded(s.near_mm),
                "min_quality": rounded(s.min_quality),
                "time_limit": rounded(s.time_limit_s),
            },
            "search": {
                "start": self.search.start,
                "end": self.search.end,
                "min_cost": rounded(self.search.min_cost),
                "max_visits": self.search.max_visits,
                "time_limit": rounded(self.search.time_limit_s),
            },
            "method": self.method,
            "graph": {"points": self.graph_points, "arcs": self.graph_arcs,
                      "density": rounded(self.graph_density)},
            "time": {
                "reach_s": 0.0 if deterministic else rounded(self.reach_s),
                "solve_s": 0.0 if deterministic else rounded(self.solve_s),
                "total_s": 0.0 if deterministic else rounded(self.total_s),
            },
        })
        if not deterministic and self.stats:
            out["stats"] = self.stats
        return out


@dataclass(frozen=True)
class SuiteFile:
    """A suite file read back: what checking its trajectories needs."""

    scene: str
    status: str
    trajectories: tuple[Plan, ...]


def is_suite_data(data) -> bool:
    """True when ``data`` (parsed JSON) is a suite file rather than a result file."""
    return isinstance(data, dict) and "trajectories" in data and "waypoints" not in data


def is_suite_file(path: str | Path) -> bool:
    """True when the file at ``path`` parses as a suite file (False for anything else:
    a result file, a damaged file, no file; reading it says what is wrong).

    Read as every result file is (:func:`robtest.scene.files.read_file_text`): a
    FIFO or a device is never opened for a blocking read, a file is read within
    the size limit.
    """
    import json

    from ..scene.files import read_file_text
    from ..scene.limits import MAX_FILE_BYTES

    text, _ = read_file_text(path, MAX_FILE_BYTES)
    if text is None:
        return False
    try:
        return is_suite_data(json.loads(text))
    except (ValueError, RecursionError):
        return False


def read_suite(path: str | Path) -> SuiteFile:
    """Read and validate the suite file at ``path``.

    Raises
    ------
    PlanFileError
        Every problem, located (``suite.json:40: trajectories[1]: status: ...``),
        or why the file cannot be read.
    """
    from ..scene.yamlsource import parse_document

    name = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise PlanFileError(f"{name}: no such file") from None
    except IsADirectoryError:
        raise PlanFileError(f"{name}: is a folder, not a suite file") from None
    except UnicodeDecodeError:
        raise PlanFileError(f"{name}: not a UTF-8 text file") from None
    except OSError as exc:
        raise PlanFileError(f"{name}: cannot read ({exc.strerror})") from None
    try:
        doc = parse_document(text, name, json_text=True)
    except SceneError as exc:
        raise PlanFileError(exc.problems) from None
    if doc.problems:
        raise PlanFileError([f"{name}:{line}: {message}" for line, message in doc.problems])
    return suite_from_dict(doc.data, name, doc.lines)


def suite_from_dict(data, source: str | None = None, lines: dict | None = None) -> SuiteFile:
    """Validate a suite file's plain data; ``lines`` (path -> line) locate the problems.

    Examples
    --------
    >>> one = {"robtest": 1, "status": "feasible", "cost": 5.0, "bound": 6.0,
    ...        "waypoints": [{"name": "a", "at": [0, 0, 0]}, {"name": "b", "at": [3, 4, 0]}]}
    >>> suite = suite_from_dict({"robtest": 1, "scene": "s", "trajectories": [one, one]})
    >>> len(suite.trajectories), suite.trajectories[1].path
    (2, ('a', 'b'))
    >>> suite_from_dict({"robtest": 1, "trajectories": [{"robtest": 1, "status": "done", "waypoints": []}]})
    Traceback (most recent call last):
    ...
    robtest.errors.PlanFileError: trajectories[0]: status: must be one of optimal, feasible, infeasible, unknown, got 'done'
    """
    lines = lines or {}
    head = f"{source}: " if source else ""
    if not isinstance(data, dict) or "robtest" not in data:
        raise PlanFileError(f"{head}not a robtest suite file (no 'robtest: {RESULT_FORMAT}')")
    if data.get("robtest") != RESULT_FORMAT:
        raise PlanFileError(f"{head}robtest: unsupported suite file version {data.get('robtest')!r} "
                            f"(this robtest reads {RESULT_FORMAT})")
    results = data.get("trajectories")
    if not isinstance(results, list):
        raise PlanFileError(f"{head}trajectories: must be a list of result files "
                            "(is this a suite file of robtest suite --json?)")
    plans, problems = [], []
    for k, result in enumerate(results):
        line = lines.get(("trajectories", k))
        where = f"{source}:{line}: " if source and line else head
        try:
            plans.append(plan_from_dict(result, f"{where}trajectories[{k}]"))
        except PlanFileError as exc:
            problems.extend(exc.problems)
    if problems:
        raise PlanFileError(problems)
    scene = data.get("scene") if isinstance(data.get("scene"), str) else ""
    status = data.get("status") if isinstance(data.get("status"), str) else ""
    return SuiteFile(scene, status, tuple(plans))
