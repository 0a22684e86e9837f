"""Judge an execution: the observed trace against the timed ideal trajectory.

Contract:

- **Reaching a point.** The points are looked for in the plan's order, each
  from the sample nearest the previous reached one on. Point k is reached
  when the trace comes within ``reach_radius_mm`` of its ideal closest
  approach (``IdealTrajectory.closest_mm``: 0 at a stop, the corner path's
  distance at a zone); its closest approach is the nearest sample before the
  trace goes more than twice that away. Its *level* is the closest approach
  plus ``arrival_margin_mm``: the trace **arrives** with its first sample
  within the level, and **departs** with its last one before going away;
  noise, a stop or an overshoot and return move neither. The ideal motion
  is at that sample's distance from the point at a known time before
  (after) it is there, so the sample gives the moment the TCP was at the
  point on the log's clock: observed arrival = the sample's time + the ideal
  time from its distance to the point (departure: minus the ideal time from
  the point to its distance). On a perfect log both are exact.
- **Time origin** (``align``): samples before the robot is first at the start
  point (its way there) are not judged. ``departure`` (default): the moment
  the robot leaves the start point is the ideal 0 s, so a wait there before
  the program runs is no delay; ``start``: the moment it first arrives there
  is (for logs that begin with the program).
- **Time** (``timing``): ``move`` (default): move k's duration, from its
  observed departure from point k-1 to its observed arrival at point k,
  against the ideal one; a move whose start or end point was never reached is
  not timed. One late or skipped point fails its own moves, not every later
  one. ``cumulative``: each point's arrival against its ideal time from the
  origin. ``delay_s`` of a point is always the cumulative one;
  ``move_delay_s`` the per-move one.
- **Deviation** of a sample: its distance to the ideal path, straight
  stretches and corner paths (:func:`.deviation.path_distance`). The samples
  after the closest approach to point k-1, up to that to point k, belong to
  move k (the closest sample itself goes to whichever of the arriving and
  leaving moves it is nearer); where points in between were never reached,
  to the moves in between, the nearest taking the sample; after the last
  reached point, to the moves after it. Per move and overall: max, mean and
  95th percentile (linear interpolation).
- **Verdicts** per move (k >= 1, from point k-1 to point k), each True,
  False or None (not judged): ``position`` (every sample within
  ``max_deviation_mm`` of the path, point k reached, its closest approach
  within ``max_deviation_mm`` of the ideal one; move 1 also needs point 0),
  ``time`` (``|delay| <= max_delay_s`` of the timing chosen),
  ``joint_limits``, ``configuration``, ``joint_position``, ``joint_speed``
  (:mod:`.joints`: judged when the log has joints and the plan or the arm
  gives what they need). A move passes when every judged verdict does; the
  execution when every move does.
- **With the arm** (a :class:`~.joints.JointModel` that has it): the ideal
  motion is the arm's (:mod:`.jointpath`): the same path, slowed where a
  joint's limits need it, so a move the arm must make slower is timed
  against what the arm can do; the joints at the points are the ideal's
  where it passes nearest them.
- **Whole path**: the discrete Hausdorff and Frechet distances
  (:mod:`.distances`) between the judged samples and the ideal trajectory
  re-timed to them (each move's ideal motion mapped onto the observed one
  between matching arrivals and departures) at the same instants.
"""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from ..errors import LogFormatError
from ..io import rounded
from ..plan import Plan
from ..scene.model import CheckSpec
from .deviation import path_distance
from .distances import Bracket, frechet, hausdorff
from .joints import JOINT_CHECKS, JointChecks, JointModel, judge_joints
from .motion import CORNER_MODEL, IdealTrajectory, ideal_trajectory
from .trace import Trace, with_tcp
from .units import LogUnits

__all__ = [
    "DEFAULT_MAX_DEVIATION_MM",
    "DEFAULT_MAX_DELAY_S",
    "DEFAULT_REACH_RADIUS_MM",
    "DEFAULT_ARRIVAL_MARGIN_MM",
    "DEFAULT_MAX_JOINT_DEVIATION_DEG",
    "DEFAULT_JOINT_LIMIT_MARGIN_DEG",
    "DEFAULT_MAX_JOINT_SPEED_PCT",
    "DEFAULT_MAX_JOINT_NOISE_DEG",
    "ALIGNMENTS",
    "TIMINGS",
    "VERDICTS",
    "Thresholds",
    "thresholds_for",
    "PointVerdict",
    "MoveVerdict",
    "CheckReport",
    "check_execution",
    "compare_trace",
    "plan_joints",
]

#: Position threshold when neither the command line nor the scene gives one, mm.
DEFAULT_MAX_DEVIATION_MM = 1.0
#: Time threshold when neither the command line nor the scene gives one, s.
DEFAULT_MAX_DELAY_S = 0.1
#: A point the trace never comes this much nearer than its ideal closest
#: approach was skipped, not merely missed by a little, mm.
DEFAULT_REACH_RADIUS_MM = 10.0
#: Where a point's time is measured: this far beyond its closest approach, mm.
#: Far enough out for noise, near enough that the approach is still the move's.
DEFAULT_ARRIVAL_MARGIN_MM = 0.5
#: Largest difference of a logged joint from the planned one at a point, degrees: a
#: calibration or tool error shows; a controller's own rounding does not.
DEFAULT_MAX_JOINT_DEVIATION_DEG = 1.0
#: How far inside its limits every joint must stay, degrees.
DEFAULT_JOINT_LIMIT_MARGIN_DEG = 0.0
#: Largest joint speed allowed, in % of the joint's limit.
DEFAULT_MAX_JOINT_SPEED_PCT = 100.0
#: Largest reading noise of a joint, degrees (standard deviation): a log rounded to 0.01
#: degree reads 0.003.
DEFAULT_MAX_JOINT_NOISE_DEG = 0.01
ALIGNMENTS = ("departure", "start")
TIMINGS = ("move", "cumulative")
#: Every verdict of a move, in the order reports list them.
VERDICTS = ("position", "time", *JOINT_CHECKS)


@dataclass(frozen=True)
class Thresholds:
    """What an execution is judged against; each is its own setting (mm, s, deg, %)."""

    max_deviation_mm: float
    max_delay_s: float
    reach_radius_mm: float = DEFAULT_REACH_RADIUS_MM
    arrival_margin_mm: float = DEFAULT_ARRIVAL_MARGIN_MM
    max_joint_deviation_deg: float = DEFAULT_MAX_JOINT_DEVIATION_DEG
    joint_limit_margin_deg: float = DEFAULT_JOINT_LIMIT_MARGIN_DEG
    max_joint_speed_pct: float = DEFAULT_MAX_JOINT_SPEED_PCT
    max_joint_noise_deg: float = DEFAULT_MAX_JOINT_NOISE_DEG

    def to_dict(self) -> dict:
        return {"max_deviation_mm": rounded(self.max_deviation_mm),
                "max_delay_s": rounded(self.max_delay_s),
                "reach_radius_mm": rounded(self.reach_radius_mm),
                "arrival_margin_mm": rounded(self.arrival_margin_mm),
                "max_joint_deviation_deg": rounded(self.max_joint_deviation_deg),
                "joint_limit_margin_deg": rounded(self.joint_limit_margin_deg),
                "max_joint_speed_pct": rounded(self.max_joint_speed_pct),
                "max_joint_noise_deg": rounded(self.max_joint_noise_deg)}


def thresholds_for(check: CheckSpec | None = None, max_deviation_mm: float | None = None,
                   max_delay_s: float | None = None, reach_radius_mm: float | None = None,
                   **others: float | None) -> Thresholds:
    """Thresholds from the command line, else the scene's ``check``, else the defaults.

    ``others`` are the other fields of :class:`Thresholds` (None: the
    default). No threshold follows another: each has its own default.

    Examples
    --------
    >>> thresholds_for(CheckSpec(max_deviation_mm=2.0), max_delay_s=0.5).reach_radius_mm
    10.0
    """
    check = check or CheckSpec()

    def pick(given, from_scene, default):
        return float(given if given is not None else from_scene if from_scene is not None
                     else default)

    unknown = set(others) - set(Thresholds.__dataclass_fields__)
    if unknown:
        raise TypeError(f"thresholds_for: unknown threshold(s) {', '.join(sorted(unknown))}")
    return Thresholds(
        pick(max_deviation_mm, check.max_deviation_mm, DEFAULT_MAX_DEVIATION_MM),
        pick(max_delay_s, check.max_delay_s, DEFAULT_MAX_DELAY_S),
        pick(reach_radius_mm, None, DEFAULT_REACH_RADIUS_MM),
        **{name: float(value) for name, value in others.items() if value is not None},
    )


@dataclass(frozen=True)
class PointVerdict:
    """How one point of the path was reached.

    ``index`` is its place in the path (0 = start). Times are on the aligned
    clock (0 s: the ideal start). ``observed_s`` / ``departure_s`` are when
    the TCP was at the point arriving / leaving (None: never reached, or never
    left); ``delay_s`` is ``observed_s - ideal_s`` (cumulative);
    ``move_delay_s`` the arrival against its own move's departure (None when
    that move is not timed); ``closest_mm`` the closest approach of a sample
    and ``closest_s`` when (None when never reached); ``ideal_closest_mm``
    the ideal motion's closest approach (0 at a stop). ``timing`` says which
    delay ``time_ok`` judged.
    """

    index: int
    name: str
    ideal_s: float
    observed_s: float | None
    delay_s: float | None
    closest_mm: float
    reached: bool
    position_ok: bool
    time_ok: bool
    closest_s: float | None = None
    departure_s: float | None = None
    move_delay_s: float | None = None
    ideal_closest_mm: float = 0.0
    timing: str = "move"

    @property
    def passed(self) -> bool:
        return self.reached and self.position_ok and self.time_ok

    def problems(self, thresholds: Thresholds) -> list[str]:
        """One sentence per failed check."""
        if not self.reached:
            beyond = (f" beyond the ideal {self.ideal_closest_mm:.3f} mm"
                      if self.ideal_closest_mm else "")
            return [f"point {self.name} never reached: the closest sample is "
                    f"{self.closest_mm:.3f} mm away (reach radius "
                    f"{thresholds.reach_radius_mm:g} mm{beyond})"]
        out = []
        if not self.position_ok:
            ideal = f", ideal {self.ideal_closest_mm:.3f} mm" if self.ideal_closest_mm else ""
            out.append(f"point {self.name} missed by {self.closest_mm:.3f} mm{ideal} "
                       f"(max {thresholds.max_deviation_mm:g} mm)")
        if not self.time_ok:
            if self.timing == "move":
                delay = self.move_delay_s
                word = "late" if delay > 0 else "early"
                out.append(f"point {self.name} reached {abs(delay):.3f} s {word} after its "
                           f"move's departure (max {thresholds.max_delay_s:g} s)")
            else:
                word = "late" if self.delay_s > 0 else "early"
                out.append(f"point {self.name} reached {abs(self.delay_s):.3f} s {word} at "
                           f"{self.observed_s:.3f} s instead of {self.ideal_s:.3f} s "
                           f"(max {thresholds.max_delay_s:g} s)")
        return out


@dataclass(frozen=True)
class MoveVerdict:
    """Move ``index`` (>= 1) from point ``index - 1`` to point ``index``.

    ``max_mm``, ``mean_mm``, ``p95_mm`` are None when no sample counts to it;
    ``worst_s`` is the time of its worst sample; ``position_ok`` says its
    samples are within the threshold. ``ideal_s`` is its ideal duration,
    ``observed_s`` the observed one (None when not timed), ``delay_s`` their
    difference. ``verdicts`` maps each of :data:`VERDICTS` to True, False or
    None (not judged); ``joint_problems`` says what failed in joint space.
    """

    index: int
    start: str
    end: str
    ideal_s: float
    samples: int
    max_mm: float | None
    mean_mm: float | None
    p95_mm: float | None
    worst_s: float | None
    position_ok: bool
    points: tuple[PointVerdict, ...]
    observed_s: float | None = None
    delay_s: float | None = None
    verdicts: dict = field(default_factory=dict)
    joint_problems: tuple[str, ...] = ()

    @cached_property
    def passed(self) -> bool:
        joints_ok = all(self.verdicts.get(name) is not False for name in JOINT_CHECKS)
        return self.position_ok and all(p.passed for p in self.points) and joints_ok

    def problems(self, thresholds: Thresholds) -> list[str]:
        """One sentence per failed check, its points' first (a skipped point explains the rest)."""
        out = [problem for point in self.points for problem in point.problems(thresholds)]
        if not self.position_ok:
            out.append(f"deviation {self.max_mm:.3f} mm at {self.worst_s:.3f} s "
                       f"(max {thresholds.max_deviation_mm:g} mm)")
        return out + list(self.joint_problems)

    @property
    def failed(self) -> tuple[str, ...]:
        """The verdicts that failed, in :data:`VERDICTS` order."""
        return tuple(name for name in VERDICTS if self.verdicts.get(name) is False)


@dataclass(frozen=True)
class PathDistances:
    """Whole-path distances of the judged samples to the re-timed ideal trajectory, mm."""

    hausdorff: Bracket
    frechet: Bracket

    def to_dict(self) -> dict:
        return {"hausdorff_mm": self.hausdorff.to_dict(), "frechet_mm": self.frechet.to_dict(),
                "curves": "the judged samples against the ideal trajectory re-timed to the "
                          "log's moves, sampled at the same instants"}


@dataclass(frozen=True, eq=False)
class CheckReport:
    """The whole judgement of one execution.

    ``times_s`` ``(k,) float`` (aligned to the ideal time), ``positions_mm``
    ``(k, 3)``, ``deviation_mm`` ``(k,) float``, ``move`` ``(k,) int``
    (1-based), ``ideal_mm`` ``(k, 3)`` (the re-timed ideal trajectory at the
    same instants) and ``joints_deg`` ``(k, 6)`` or None are per judged
    sample, for plots; ``time_shift_s`` is what was subtracted from the log's
    times; ``unjudged_samples`` how many samples came before the robot was
    first at the start point (its way there is not part of the trajectory).
    """

    scene: str
    source: str
    thresholds: Thresholds
    align: str
    time_shift_s: float
    points: tuple[PointVerdict, ...]
    moves: tuple[MoveVerdict, ...]
    times_s: np.ndarray
    positions_mm: np.ndarray
    deviation_mm: np.ndarray
    move: np.ndarray
    warnings: tuple[str, ...] = ()
    unjudged_samples: int = 0
    timing: str = "move"
    ideal: IdealTrajectory | None = None
    ideal_mm: np.ndarray | None = None
    joints_deg: np.ndarray | None = None
    distances: PathDistances | None = None
    not_judged: dict = field(default_factory=dict)
    units: LogUnits | None = None
    joint_model: JointModel | None = None
    plan_joints: np.ndarray | None = None
    ideal_times_s: np.ndarray | None = None

    @property
    def passed(self) -> bool:
        return all(m.passed for m in self.moves)

    @property
    def failed_moves(self) -> tuple[MoveVerdict, ...]:
        return tuple(m for m in self.moves if not m.passed)

    @property
    def max_mm(self) -> float:
        return float(self.deviation_mm.max())

    @property
    def mean_mm(self) -> float:
        return float(self.deviation_mm.mean())

    @property
    def p95_mm(self) -> float:
        return float(np.percentile(self.deviation_mm, 95))

    def to_dict(self) -> dict:
        """The ``--json`` report: thresholds, overall figures, every point and move."""
        r = rounded
        out = {
            "robtest": 1,
            "scene": self.scene,
            "log": self.source,
            "passed": self.passed,
            "thresholds": self.thresholds.to_dict(),
            "align": self.align,
            "timing": self.timing,
            "time_shift_s": r(self.time_shift_s),
            "samples": int(len(self.times_s)),
            "unjudged_samples": self.unjudged_samples,
            "deviation_mm": {"max": r(self.max_mm), "mean": r(self.mean_mm),
                             "p95": r(self.p95_mm)},
            "path_distances": self.distances.to_dict() if self.distances else None,
            "points": [
                {"index": p.index, "name": p.name, "passed": p.passed, "reached": p.reached,
                 "ideal_s": r(p.ideal_s), "observed_s": r(p.observed_s),
                 "delay_s": r(p.delay_s), "closest_mm": r(p.closest_mm),
                 "departure_s": r(p.departure_s), "move_delay_s": r(p.move_delay_s),
                 "ideal_closest_mm": r(p.ideal_closest_mm)}
                for p in self.points
            ],
            "moves": [
                {"index": m.index, "from": m.start, "to": m.end, "passed": m.passed,
                 "samples": m.samples, "max_mm": r(m.max_mm), "mean_mm": r(m.mean_mm),
                 "p95_mm": r(m.p95_mm), "problems": m.problems(self.thresholds),
                 "verdicts": {name: m.verdicts.get(name) for name in VERDICTS},
                 "ideal_duration_s": r(m.ideal_s), "observed_duration_s": r(m.observed_s),
                 "duration_delay_s": r(m.delay_s)}
                for m in self.moves
            ],
            "not_judged": dict(self.not_judged),
            "warnings": list(self.warnings),
        }
        if self.ideal is not None:
            out["zone"] = {"radius_mm": r(self.ideal.zone_mm),
                           "corner_path": CORNER_MODEL if self.ideal.zone_mm > 0 else None}
        timing = getattr(self.ideal, "to_dict", None)
        out["arm_timing"] = timing() if timing is not None else None
        out["log_units"] = self.units.to_dict() if self.units is not None else None
        return out


def plan_joints(plan: Plan) -> np.ndarray | None:
    """``(m, 6)`` the plan's joint values at its points, degrees, or None when it has none.

    A plan made with an arm has them (``waypoints[i].joints``); one without
    does not, and its joint verdicts are then not judged.
    """
    values = [getattr(w, "joints", None) for w in plan.waypoints]
    if not values or any(v is None for v in values):
        return None
    return np.asarray(values, dtype=float).reshape(len(values), -1)


def check_execution(plan: Plan, trace: Trace, thresholds: Thresholds | None = None,
                    align: str = "departure", timing: str = "move",
                    joint_model: JointModel | None = None) -> CheckReport:
    """Judge ``trace`` against ``plan``; thresholds default to :func:`thresholds_for` the plan.

    With ``joint_model.arm`` (:meth:`JointModel.of_arm`, as
    :func:`.jointpath.joint_model_of` builds it from the plan) the ideal
    motion is the arm's.

    Raises
    ------
    PlanFileError
        The plan has no move, or a speed or zone that cannot be timed.
    LogFormatError
        The log has joints alone and no forward kinematics is given.
    MotionError
        The plan's arm cannot follow its path.

    Examples
    --------
    >>> from robtest.check.simulate import parse_fault, simulate
    >>> from robtest.plan import Plan, Waypoint
    >>> from robtest.scene.model import ProgramSpec, SearchSpec
    >>> plan = Plan("line", "optimal", 500.0, 500.0, ("a", "b"),
    ...             (Waypoint("a", (0.0, 0.0, 0.0)), Waypoint("b", (500.0, 0.0, 0.0))),
    ...             ProgramSpec(speed="v500"), SearchSpec())
    >>> report = check_execution(plan, simulate(plan, [parse_fault("stop:0.3")]))
    >>> report.passed, round(report.moves[0].delay_s, 2), round(report.max_mm, 6)
    (False, 0.3, 0.0)
    """
    thresholds = thresholds or thresholds_for(plan.check)
    if trace.positions_mm is None:
        if joint_model is None or joint_model.tcp_from_joints is None:
            raise LogFormatError(f"{trace.source or 'log'}: the log has joints and no TCP "
                                 "positions; judging it needs forward kinematics of the "
                                 "scene's arm")
        trace = with_tcp(trace, joint_model.tcp_from_joints)
    ideal = ideal_trajectory(plan)
    if joint_model is not None and joint_model.arm is not None:
        from .jointpath import plan_arm_trajectory

        ideal = plan_arm_trajectory(plan, joint_model.arm, ideal)
    report = compare_trace(ideal, trace, thresholds, align, timing,
                           joint_model=joint_model, plan_joints=plan_joints(plan))
    return replace(report, scene=plan.scene)


def compare_trace(ideal: IdealTrajectory, trace: Trace, thresholds: Thresholds,
                  align: str = "departure", timing: str = "move",
                  joint_model: JointModel | None = None,
                  plan_joints: np.ndarray | None = None) -> CheckReport:
    """Judge ``trace`` against ``ideal`` (see the module docstring).

    Parameters
    ----------
    ideal : IdealTrajectory or ArmTrajectory
        At least two points.
    trace : Trace
        With positions.
    thresholds : Thresholds
    align : {"departure", "start"}
    timing : {"move", "cumulative"}
    joint_model : JointModel, optional
    plan_joints : (m, 6) float, optional

    Returns
    -------
    CheckReport
    """
    if align not in ALIGNMENTS:
        raise ValueError(f"align must be one of {ALIGNMENTS}, got {align!r}")
    if timing not in TIMINGS:
        raise ValueError(f"timing must be one of {TIMINGS}, got {timing!r}")
    begin, start_arrival, warnings = _start(ideal, trace, thresholds)
    positions = trace.positions_mm[begin:]
    raw = trace.times_s[begin:]
    found, instants = _find_points(ideal, raw, positions, thresholds)
    shift = start_arrival
    if align == "departure":
        if found[0].get("departure") is not None:
            shift = found[0]["departure"]
        else:
            warnings.append("the robot never leaves the start point: time counts from when "
                            "it is first there (--align start)")
    times = raw - shift
    with ThreadPoolExecutor(max_workers=1) as pool:
        # The whole path's distances need nothing of the moves' verdicts: on another core.
        whole_path = pool.submit(_whole_path, ideal, positions, times, instants, shift)
        points = _point_verdicts(ideal, found, shift, start_arrival, thresholds, timing)
        deviation, move = _deviation_by_move(ideal, positions, points, found)
        slices = _by_move(move, len(ideal.points) - 1)
        joints = trace.joints_deg[begin:] if trace.joints_deg is not None else None
        reference = None
        if plan_joints is not None and hasattr(ideal, "joints_at") and joints is not None:
            reference = ideal.joints_at(ideal.arrival_s)  # where the arm passes nearest each point
        checks = judge_joints(times, joints, slices, points, plan_joints, joint_model,
                              thresholds, reference)
        moves = _move_verdicts(ideal, points, deviation, times, slices, checks, thresholds,
                               timing)
        ideal_times, ideal_mm, distances = whole_path.result()
    return CheckReport(
        scene="", source=trace.source, thresholds=thresholds, align=align,
        time_shift_s=shift, points=tuple(points), moves=tuple(moves), times_s=times,
        positions_mm=positions, deviation_mm=deviation, move=move,
        warnings=trace.warnings + tuple(warnings), unjudged_samples=begin, timing=timing,
        ideal=ideal, ideal_mm=ideal_mm, joints_deg=joints, distances=distances,
        not_judged=checks.not_judged, units=trace.units, joint_model=joint_model,
        plan_joints=plan_joints, ideal_times_s=ideal_times,
    )


def _whole_path(ideal: IdealTrajectory, positions: np.ndarray, times: np.ndarray,
                instants: np.ndarray, shift: float):
    """The ideal motion re-timed to the samples, its positions, and the path distances to it."""
    ideal_times = _retimed(times, instants, shift)
    ideal_mm = ideal.position_at(ideal_times)
    h = hausdorff(positions, ideal_mm)
    return ideal_times, ideal_mm, PathDistances(h, frechet(positions, ideal_mm, h.lower))


def _first_approach(positions: np.ndarray, point: np.ndarray, start: int,
                    radius: float) -> tuple[np.ndarray, int | None, int]:
    """Distances to ``point`` from sample ``start`` on, and where its first approach lies.

    Returns ``(distance, first, end)``: ``distance[first:end]`` (offsets from
    ``start``) is the first stretch that comes within ``radius`` and ends
    where the trace is more than twice that away (noise may flicker across
    the radius itself). ``first`` is None when no sample comes that close;
    ``distance`` then covers the rest of the log. Distances are computed in
    growing blocks only as far as needed: a long log is not scanned once per
    point.
    """
    parts: list[np.ndarray] = []
    first = None
    offset, size = 0, 1024
    while start + offset < len(positions):
        block = _distances(positions[start + offset:start + offset + size], point)
        parts.append(block)
        if first is None:
            inside = block <= radius
            at = int(inside.argmax())  # the first True (a boolean argmax stops there)
            if inside[at]:
                first = offset + at
        if first is not None:
            local = max(first - offset, 0)
            away = block[local:] > 2.0 * radius
            at = int(away.argmax())
            if away[at]:
                distance = block if len(parts) == 1 else np.concatenate(parts)
                return distance, first, offset + local + at
        offset += block.size
        size *= 2
    distance = np.concatenate(parts) if parts else np.empty(0)
    return distance, first, distance.size


def _distances(positions: np.ndarray, point: np.ndarray) -> np.ndarray:
    """``(k,)`` distances of ``positions`` ``(k, 3)`` to ``point`` (one or one per row).

    By element-wise operations only (a quarter faster than ``einsum`` on a
    block of samples, and the same bits whichever way the samples are cut).
    """
    gap = positions - point
    gap *= gap
    return np.sqrt(gap[:, 0] + gap[:, 1] + gap[:, 2])


def _crossing(times: np.ndarray, distance: np.ndarray, before: int, after: int,
              level: float) -> float:
    """When the trace crossed ``level`` between samples ``before`` and ``after`` (straight)."""
    if before < 0 or after >= len(distance):
        return float(times[min(max(before, after, 0), len(times) - 1)])
    a, b = distance[before], distance[after]
    if a == b:
        return float(times[after])
    share = min(max((level - a) / (b - a), 0.0), 1.0)
    return float(times[before] + share * (times[after] - times[before]))


def _start(ideal: IdealTrajectory, trace: Trace,
           thresholds: Thresholds) -> tuple[int, float, list[str]]:
    """The first sample judged, and when the robot got to the start point (log clock).

    The first judged sample is the first one at the start point (within its
    level, on its first approach). Already there at the log's start: that
    sample's time. Coming from elsewhere (the program's first move): the
    level's crossing, then braking the rest of the way at the program's
    acceleration, as every modelled move does. A log that never reaches the
    start point is judged whole from its first sample.
    """
    radius = thresholds.reach_radius_mm
    distance, first, end = _first_approach(trace.positions_mm, ideal.points[0], 0, radius)
    if first is None:
        return 0, float(trace.times_s[0]), []
    approach = distance[first:end]
    closest = float(approach.min())
    level = closest + thresholds.arrival_margin_mm
    begin = first + int(np.flatnonzero(approach <= level)[0])
    if begin == 0 or distance[begin - 1] <= level:
        return begin, float(trace.times_s[begin]), []
    braking_s = math.sqrt(2.0 * max(level - closest, 0.0) / ideal.acceleration_mm_s2)
    crossed = _crossing(trace.times_s, distance, begin - 1, begin, level)
    return begin, crossed + braking_s, []


def _find_points(ideal: IdealTrajectory, times: np.ndarray, positions: np.ndarray,
                 thresholds: Thresholds) -> tuple[list[dict], np.ndarray]:
    """How the trace passes each point (log clock), and the matching instants.

    Returns one dict per point (reached, closest approach, timing samples,
    arrival and departure) and the ``(n, 2)`` pairs of :func:`_ideal_instants`.

    Reaching and the closest approach are by distance to the point, one
    point after the other (each approach is looked for from the previous
    point's nearest sample on); the samples that time it are then found for
    every point at once (:func:`_timing_samples`).
    """
    cursor = 0
    radii = (thresholds.reach_radius_mm + ideal.closest_mm).tolist()
    out = []
    approaches = []  # (point, first sample, end, whether the log goes on after it)
    for k, point in enumerate(ideal.points):
        distance, first, end = _first_approach(positions, point, cursor, radii[k])
        if first is None:
            closest = float(distance.min()) if distance.size else math.inf
            out.append({"reached": False, "closest": closest})
            continue
        lowest = int(np.argmin(distance[first:end]))
        nearest = cursor + first + lowest
        out.append({"reached": True, "closest": float(distance[first + lowest]), "nearest": nearest,
                    "closest_s": float(times[nearest])})
        approaches.append((k, cursor + first, cursor + end, end < len(distance)))
        cursor = nearest
    _timing_samples(ideal, times, positions, thresholds, out, approaches)
    return out, _ideal_instants(ideal, out)


def _timing_samples(ideal: IdealTrajectory, times: np.ndarray, positions: np.ndarray,
                    thresholds: Thresholds, found: list[dict], approaches: list[tuple]) -> None:
    """Set the samples that time each approach, all approaches at once.

    The samples are by distance along the arriving (leaving) move
    (:meth:`IdealTrajectory.along`), which a sideways offset does not change
    and which the next move cannot bring nearer. Each is ``(time,
    measure)``: ``in`` the first within the approach's least measure (never
    below the ideal one at the point: going past it, as an overshoot does,
    does not count) plus the arrival margin, ``out`` the last within that of
    the departure, ``in_far`` / ``out_far`` the first and last within the
    reach radius. The first point has no ``in``; the last, and a point whose
    approach the log ends in, no ``out``.
    """
    if not approaches:
        return
    k, lo, hi, left = (np.array(column) for column in zip(*approaches))
    m = len(ideal.points)
    for arriving, key in ((True, "in"), (False, "out")):
        use = k > 0 if arriving else (k < m - 1) & left
        if not use.any():
            continue
        ks, lengths = k[use], hi[use] - lo[use]
        starts = np.cumsum(lengths) - lengths         # each approach in the concatenation
        ends = starts + lengths
        seg = np.repeat(np.arange(ks.size), lengths)
        sample = np.arange(ends[-1]) - starts[seg] + lo[use][seg]
        point = ideal.points[ks][seg]
        # IdealTrajectory.along: what is left of the arriving move, or how far the leaving
        # one has gone, along its direction.
        direction = ideal.directions[ks - 1] if arriving else -ideal.directions[ks]
        measure = np.einsum("ij,ij->i", point - positions[sample], direction[seg])
        at_point = ideal.arrival_along_mm[ks]
        level = np.maximum(np.minimum.reduceat(measure, starts), at_point) + thresholds.arrival_margin_mm
        near = np.flatnonzero(measure <= level[seg])  # every approach has one: its least measure
        at = near[np.searchsorted(near, starts)] if arriving else near[np.searchsorted(near, ends) - 1]
        # Past the point already (or not yet left it): the sample on the other side of the
        # level is the one the ideal motion passes too.
        past = measure[at] < at_point
        at = np.where(past, np.maximum(at - 1, starts) if arriving else np.minimum(at + 1, ends - 1), at)
        if arriving:
            far = starts  # an approach starts within the reach radius
        else:
            radius = thresholds.reach_radius_mm + ideal.closest_mm[ks]
            inside = np.flatnonzero(_distances(positions[sample], point) <= radius[seg])
            far = np.maximum(inside[np.searchsorted(inside, ends) - 1], starts)
        rows = zip(ks.tolist(), times[sample[at]].tolist(), measure[at].tolist(),
                   times[sample[far]].tolist(), measure[far].tolist())
        for point_k, t, along, t_far, along_far in rows:
            found[point_k][key] = (t, along)
            found[point_k][key + "_far"] = (t_far, along_far)


def _ideal_instants(ideal: IdealTrajectory, found: list[dict]) -> np.ndarray:
    """The ideal motion's instants at the measures of the samples found, all at once.

    Sets each reached point's observed ``arrival`` (its ``in`` sample's time,
    plus the ideal time from that measure to the point) and ``departure`` (its
    ``out`` sample's, minus the ideal time from the point to that measure).
    Returns the pairs (log time, ideal time) where the trace
    and the ideal motion are as far along from a point, at every point's
    first and last sample within its reach radius and (at a stop) within its
    level. They map each move's ideal motion onto the observed one
    (:func:`_retimed`).
    """
    keys = (("in", True), ("in_far", True), ("out", False), ("out_far", False))
    queries = [(k, key, approaching) for k, f in enumerate(found) if f["reached"]
               for key, approaching in keys if f.get(key) is not None]
    for f in found:
        f.setdefault("departure", None)
    if not queries:
        return np.empty((0, 2))
    ks = np.array([q[0] for q in queries])
    seen = np.array([found[k][key] for k, key, _ in queries])
    forward = np.array([q[2] for q in queries])
    near = np.array([not key.endswith("_far") for _, key, _ in queries])
    when = ideal.crossing_s(ks, seen[:, 1], forward)
    at_point = ideal.arrival_s[ks]
    # The sample's time, plus (minus) the ideal time from its measure to the point.
    moment = np.where(forward, seen[:, 0] + (at_point - when), seen[:, 0] - (when - at_point))
    for i in np.flatnonzero(near).tolist():
        found[queries[i][0]]["arrival" if forward[i] else "departure"] = float(moment[i])
    # Near a corner's middle the distance to its point hardly changes: a time read there
    # is loose, so corners are matched only at the reach radius.
    matched = ~near | (ideal.radii_mm[ks] == 0)
    return np.column_stack([seen[matched, 0], when[matched]])


def _point_verdicts(ideal: IdealTrajectory, found: list[dict], shift: float,
                    start_arrival: float, thresholds: Thresholds,
                    timing: str) -> list[PointVerdict]:
    verdicts = []
    for k, f in enumerate(found):
        ideal_s = float(ideal.arrival_s[k])
        ideal_closest = float(ideal.closest_mm[k])
        if not f["reached"]:
            verdicts.append(PointVerdict(k, ideal.names[k], ideal_s, None, None, f["closest"],
                                         reached=False, position_ok=False, time_ok=False,
                                         ideal_closest_mm=ideal_closest, timing=timing))
            continue
        arrival = (start_arrival if k == 0 else f.get("arrival", start_arrival)) - shift
        departure = None if f["departure"] is None else f["departure"] - shift
        move_delay = None
        if k > 0 and found[k - 1]["reached"] and found[k - 1]["departure"] is not None:
            observed = f["arrival"] - found[k - 1]["departure"]
            move_delay = observed - (ideal_s - float(ideal.arrival_s[k - 1]))
        delay = arrival - ideal_s
        judged = delay if timing == "cumulative" else move_delay
        verdicts.append(PointVerdict(
            k, ideal.names[k], ideal_s, arrival, delay, f["closest"], reached=True,
            position_ok=bool(abs(f["closest"] - ideal_closest) <= thresholds.max_deviation_mm),
            time_ok=bool(k == 0 or judged is None or abs(judged) <= thresholds.max_delay_s),
            closest_s=f["closest_s"] - shift, departure_s=departure, move_delay_s=move_delay,
            ideal_closest_mm=ideal_closest, timing=timing,
        ))
    return verdicts


def _deviation_by_move(ideal: IdealTrajectory, positions: np.ndarray,
                       points: list[PointVerdict], found: list[dict]) -> tuple[np.ndarray,
                                                                               np.ndarray]:
    """Each sample's deviation and its move (1-based), by the windows of reached points."""
    last = len(ideal.points) - 1
    k = len(positions)
    reached = [(p.index, found[p.index]["nearest"]) for p in points if p.reached]
    # Window edges: (first sample after it opens, first move, last move).
    edges = [(0, 1, max(1, reached[0][0]) if reached else last)]
    for (before, at), after in zip(reached, reached[1:] + [None]):
        first = min(before + 1, last)
        final = after[0] if after is not None else last
        edges.append((at + 1, first, max(first, final)))
    opens = np.array([e[0] for e in edges] + [k])
    sizes = np.diff(np.maximum.accumulate(np.minimum(opens, k)))
    first = np.repeat([e[1] for e in edges], sizes)
    final = np.repeat([e[2] for e in edges], sizes)
    deviation, move = path_distance(ideal, positions, first, final)
    # The closest sample to a point may be just before or just after it: it
    # belongs to whichever of the arriving and the leaving move it is nearer.
    inner = np.array([at for index, at in reached if 0 < index < last], dtype=int)
    if inner.size:
        index = np.array([i for i, _ in reached if 0 < i < last])
        d, m = path_distance(ideal, positions[inner], index, index + 1)
        deviation[inner], move[inner] = d, m
    return deviation, move


def _by_move(move: np.ndarray, moves: int) -> list[np.ndarray]:
    """The sample indices of each move (1 .. moves), each in time order."""
    order = np.argsort(move, kind="stable") if np.any(np.diff(move) < 0) else np.arange(len(move))
    bounds = np.searchsorted(move[order], np.arange(1, moves + 2))
    return [order[bounds[j]:bounds[j + 1]] for j in range(moves)]


def _percentile(values: np.ndarray, q: float) -> float:
    """numpy's default (linear) percentile, by partial sorting."""
    h = (len(values) - 1) * q / 100.0
    lo = int(math.floor(h))
    hi = min(lo + 1, len(values) - 1)
    part = np.partition(values, [lo, hi])
    return float(part[lo] + (h - lo) * (part[hi] - part[lo]))


def _move_verdicts(ideal, points, deviation, times, slices, checks: JointChecks,
                   thresholds, timing) -> list[MoveVerdict]:
    moves = []
    all_stats = _deviation_stats(deviation, times, slices)
    for k in range(1, len(ideal.points)):
        stats = all_stats[k - 1]
        samples = slices[k - 1].size
        own = (points[0], points[1]) if k == 1 else (points[k],)
        samples_ok = not samples or stats[0] <= thresholds.max_deviation_mm
        end = points[k]
        ideal_s = float(ideal.arrival_s[k] - ideal.arrival_s[k - 1])
        observed = None if end.move_delay_s is None else ideal_s + end.move_delay_s
        if timing == "move":
            timed = end.reached and end.move_delay_s is not None
            time_verdict = end.time_ok if timed else None
        else:
            time_verdict = end.time_ok if end.reached else None
        verdicts = {"position": bool(samples_ok and all(p.reached and p.position_ok
                                                        for p in own)),
                    "time": time_verdict}
        for name in JOINT_CHECKS:
            verdicts[name] = checks.verdicts[name][k - 1]
        moves.append(MoveVerdict(
            index=k, start=ideal.names[k - 1], end=ideal.names[k], ideal_s=ideal_s,
            samples=int(samples), max_mm=stats[0], mean_mm=stats[1], p95_mm=stats[2],
            worst_s=stats[3], position_ok=bool(samples_ok), points=own,
            observed_s=observed, delay_s=end.move_delay_s, verdicts=verdicts,
            joint_problems=checks.problems[k - 1],
        ))
    return moves


def _deviation_stats(deviation: np.ndarray, times: np.ndarray,
                     slices: list[np.ndarray]) -> list[tuple]:
    """Each move's (max, mean, 95th percentile, time of the max), all Nones without samples.

    The max (its first sample) and the mean for every move at once; the
    percentile by a partial sort of each move's own values.
    """
    sizes = np.array([mine.size for mine in slices], dtype=np.int64)
    order = np.concatenate(slices) if slices else np.empty(0, dtype=np.int64)
    values = deviation[order]
    starts = (np.cumsum(sizes) - sizes)[sizes > 0]
    if not starts.size:
        return [(None, None, None, None)] * len(slices)
    largest = np.maximum.reduceat(values, starts)
    means = np.add.reduceat(values, starts) / sizes[sizes > 0]
    at_max = np.flatnonzero(values == np.repeat(largest, sizes[sizes > 0]))
    worst_s = times[order[at_max[np.searchsorted(at_max, starts)]]]
    rows = iter(zip(largest.tolist(), means.tolist(), starts.tolist(), worst_s.tolist()))
    out = []
    for size in sizes.tolist():
        if not size:
            out.append((None, None, None, None))
            continue
        top, mean, lo, when = next(rows)
        out.append((top, mean, _percentile(values[lo:lo + size], 95), when))
    return out


def _retimed(times: np.ndarray, knots: np.ndarray, shift: float) -> np.ndarray:
    """The ideal time matching each judged sample's time (``times`` aligned).

    Piecewise linear through ``knots``, the matching (log time, ideal time)
    pairs of the reached points (:func:`_ideal_instants`); before the first and after the last, the
    clocks run side by side.
    """
    if not len(knots):
        return times
    knots = knots[np.lexsort((knots[:, 1], knots[:, 0]))]
    seen, ideal_t = [], []
    for observed, wanted in zip((knots[:, 0] - shift).tolist(), knots[:, 1].tolist()):
        # Both clocks must run forward: a pair out of order (noise) is dropped.
        if not seen or (observed > seen[-1] and wanted >= ideal_t[-1]):
            seen.append(observed)
            ideal_t.append(wanted)
    seen_a, ideal_a = np.array(seen), np.array(ideal_t)
    out = np.interp(times, seen_a, ideal_a)
    out = np.where(times < seen_a[0], times - seen_a[0] + ideal_a[0], out)
    return np.where(times > seen_a[-1], times - seen_a[-1] + ideal_a[-1], out)
