"""Verdicts in joint space: limits, configuration, joint values and speeds, each judged when its inputs are there.

Contract: with joints in the log (``Trace.joints_deg``, degrees), each move
(its samples, as the judging attributes them) gets four verdicts, True,
False or None (not judged, with the reason in :attr:`JointChecks.not_judged`):

- ``joint_limits`` (needs the arm's limits, :class:`JointModel`): every
  sample's every joint within [lower + margin, upper - margin];
- ``configuration`` (needs the plan's joints at its points): the arm stayed
  in the planned configuration: with the arm's kinematics, the samples on
  the plan's branch (shoulder, elbow and wrist on the planned sides: ABB's
  ``cfx``), one every :data:`BRANCH_EVERY_S` and the last of each move (the
  branch changes only through a singularity, and back through it again
  takes longer); and at each reached point every joint on the planned winding
  (within half a turn of the planned value: ABB's ``cf1``, ``cf4``, ``cf6``
  count quadrants, winding included). No threshold: another configuration
  of the arm is another inverse kinematics solution;
- ``joint_position`` (needs the plan's joints): at each point the TCP
  reached where it should (its closest approach within ``max_deviation_mm``
  of the ideal one: where the TCP is elsewhere its joints are too, and that
  is the position's verdict) in the planned configuration (another one's
  joints are another solution: the configuration's verdict), every joint within ``max_joint_deviation_deg``
  of the ideal value there (joints interpolated between samples; the plan's
  joints at a stop, with the arm's motion its joints where it passes
  nearest a zone's point), up to whole turns (those are the
  configuration's): the TCP on target with joints elsewhere is a
  calibration or kinematic model offset, or another tool;
- ``joint_speed`` (needs the arm's speed limits): each joint's speed, the
  slope of a least-squares line through the samples of
  :data:`SPEED_WINDOW_S` from each (at least two; noise of the readings
  averages out, a real over-speed lasts longer), at most
  ``max_joint_speed_pct`` % of its limit;
- ``joint_noise`` (needs joints only): each joint's reading noise, at most
  ``max_joint_noise_deg``: the standard deviation that the median absolute
  deviation of its third divided differences over the move gives (scaled
  to the median sampling step; a smooth motion's are far smaller, and the
  few at a sudden change of acceleration, a stop, do not move a median).
  Needs :data:`NOISE_MIN_SAMPLES` samples in the move.

Move k judges its end point, move 1 its start point too (configuration and
joint_position).

:class:`JointModel` is what judging joints needs of an arm; the arm
package builds it (forward kinematics ``tcp_from_joints`` turns a log of
joints alone into TCP poses; ``slots`` gives a joint vector's branch; ``arm``
the motion the arm makes, for the timing and the joints at the points).
Every part may be missing.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

__all__ = ["JointModel", "JointChecks", "JOINT_CHECKS", "SPEED_WINDOW_S", "judge_joints",
           "joint_speeds"]

#: The joint verdicts, in the order reports list them.
JOINT_CHECKS = ("joint_limits", "configuration", "joint_position", "joint_speed",
                "joint_noise")
#: A joint this far from its planned value is on another winding, deg.
HALF_TURN_DEG = 180.0
#: The branch of the logged joints is read at samples this far apart, s (and at each
#: move's last sample).
BRANCH_EVERY_S = 0.05
#: Joint speeds are least-squares slopes over this span of the log (noise averages out), s.
SPEED_WINDOW_S = 0.05
#: Fewer samples in a move than this leave its noise not judged.
NOISE_MIN_SAMPLES = 12
#: The standard deviation of a third difference of independent noise of deviation 1:
#: sqrt(1 + 9 + 9 + 1).
_THIRD_DIFFERENCE_SD = math.sqrt(20.0)
#: The median absolute deviation of a normal distribution, in standard deviations.
_MAD_SD = 0.6744897501960817


@dataclass(frozen=True, eq=False)
class JointModel:
    """What judging joints needs of an arm; None: not known.

    Attributes
    ----------
    name : str
    lower_deg, upper_deg : (6,) float or None
        Joint limits, degrees.
    speed_deg_s : (6,) float or None
        Joint speed limits, degrees per second.
    tcp_from_joints : callable or None
        ``q (k, 6) deg -> (positions (k, 3) mm, quaternions (k, 4))``.
    slots : callable or None
        ``q (k, 6) deg -> (k,) int``: the branch slot of each joint vector
        (:data:`robtest.arm.kinematics.BRANCH_LABELS` names them).
    arm : ArmModel or None
        The arm placed as the plan has it (:mod:`.jointpath`): the motion it
        makes is then the ideal one, its timing and its joints.
    """

    name: str = "arm"
    lower_deg: np.ndarray | None = None
    upper_deg: np.ndarray | None = None
    speed_deg_s: np.ndarray | None = None
    tcp_from_joints: Callable | None = None
    slots: Callable | None = None
    arm: object = None

    @classmethod
    def of_arm(cls, model) -> "JointModel":
        """Everything judging joints needs, from an :class:`~.jointpath.ArmModel`."""
        arm = model.setup.arm
        return cls(arm.name, arm.lower_deg, arm.upper_deg, arm.max_speed_dps,
                   model.tcp_from_joints, model.slots, model)


@dataclass(frozen=True)
class JointChecks:
    """The joint verdicts of every move (index 0 is move 1) and why some are not judged."""

    verdicts: dict[str, tuple[bool | None, ...]]
    problems: tuple[tuple[str, ...], ...]
    not_judged: dict[str, str] = field(default_factory=dict)


def joint_speeds(times_s: np.ndarray, joints_deg: np.ndarray) -> np.ndarray:
    """``(k, 6)`` joint speeds, deg/s: the least-squares slope from each sample over SPEED_WINDOW_S.

    The window holds the sample and the next ones up to SPEED_WINDOW_S on
    (at least two samples); the last samples take the slope of the last full window.

    Examples
    --------
    >>> t = np.arange(10) * 0.01
    >>> q = np.column_stack([30.0 * t] * 6)
    >>> np.round(joint_speeds(t, q)[[0, -1], 0], 9).tolist()
    [30.0, 30.0]
    """
    k = len(times_s)
    steps = np.diff(times_s)
    count = max(2, int(round(SPEED_WINDOW_S / float(np.median(steps)))) + 1) if steps.size else 2
    count = min(count, k)
    out = np.empty(joints_deg.shape)
    starts = k - count + 1
    if steps.size and np.ptp(steps) <= 1e-6 * float(np.median(steps)) * count:
        # Evenly sampled (to a microsecond in a second): every window has the same weights.
        t = times_s[:count] - times_s[:count].mean()
        weights = t / float(t @ t)
        windows = np.lib.stride_tricks.sliding_window_view(joints_deg, count, axis=0)
        out[:starts] = windows @ weights
        out[starts:] = out[starts - 1]
        return out
    chunk = max(1, (1 << 20) // count)
    for lo in range(0, starts, chunk):
        hi = min(starts, lo + chunk)
        rows = np.arange(lo, hi)[:, None] + np.arange(count)       # (c, count)
        t = times_s[rows]
        t = t - t.mean(axis=1, keepdims=True)
        weights = t / np.einsum("ij,ij->i", t, t)[:, None]
        for a in range(joints_deg.shape[1]):
            out[lo:hi, a] = np.einsum("ij,ij->i", weights, joints_deg[rows, a])
    out[starts:] = out[starts - 1]
    return out


def joint_noise(times_s: np.ndarray, joints_deg: np.ndarray) -> np.ndarray:
    """``(6,)`` each joint's reading noise, deg (see the module docstring; NaN below 4 samples).

    Examples
    --------
    >>> rng = np.random.default_rng(1)
    >>> t = np.arange(20000) * 0.01
    >>> q = np.column_stack([30 * np.sin(t)] * 6) + rng.normal(0, 0.05, (20000, 6))
    >>> bool(np.all(np.abs(joint_noise(t, q) - 0.05) < 0.0025))
    True
    """
    if len(times_s) < 4:
        return np.full(joints_deg.shape[1], np.nan)
    return _spread(_third_differences(times_s, joints_deg))


def _third_differences(times_s: np.ndarray, joints_deg: np.ndarray) -> np.ndarray:
    """``(k - 3, 6)`` third divided differences, scaled to a third difference at the median step."""
    h = float(np.median(np.diff(times_s)))
    d = joints_deg
    for order in (1, 2, 3):
        d = np.diff(d, axis=0) / (times_s[order:] - times_s[:-order])[:, None]
    return 6.0 * h**3 * d


def _spread(third: np.ndarray) -> np.ndarray:
    """The noise's standard deviation from third differences: their median absolute deviation."""
    deviation = np.median(np.abs(third - np.median(third, axis=0)), axis=0)
    return deviation / _MAD_SD / _THIRD_DIFFERENCE_SD


def judge_joints(times_s: np.ndarray, joints_deg: np.ndarray | None, slices: list[np.ndarray],
                 points: list, plan_joints: np.ndarray | None, model: JointModel | None,
                 thresholds, reference: np.ndarray | None = None) -> JointChecks:
    """The joint verdicts of every move (see the module docstring).

    Parameters
    ----------
    times_s : (k,) float
        Judged sample times.
    joints_deg : (k, 6) float or None
    slices : list of (n_j,) int
        The samples of each move (move 1 first).
    points : list of PointVerdict
        How each point was reached (``closest_s`` on the same clock as ``times_s``).
    plan_joints : (m, 6) float or None
        The plan's joints at its points.
    model : JointModel or None
    thresholds : Thresholds
    reference : (m, 6) float, optional
        The ideal joints where the motion passes nearest each point (default
        ``plan_joints``: the same at stops).
    """
    moves = len(slices)
    verdicts: dict[str, list[bool | None]] = {name: [None] * moves for name in JOINT_CHECKS}
    problems: list[list[str]] = [[] for _ in range(moves)]
    not_judged: dict[str, str] = {}
    if joints_deg is None:
        reason = "the log has no joints"
        return JointChecks({k: tuple(v) for k, v in verdicts.items()},
                           tuple(tuple(p) for p in problems),
                           {name: reason for name in JOINT_CHECKS})
    has_limits = model is not None and model.lower_deg is not None and model.upper_deg is not None
    if has_limits:
        _limits(times_s, joints_deg, slices, model, thresholds, verdicts, problems)
    else:
        not_judged["joint_limits"] = "no joint limits (the scene has no arm)"
    if plan_joints is not None:
        reference = plan_joints if reference is None else reference
        seen = _at_points(times_s, joints_deg, points)
        slots = model.slots if model is not None else None
        other = _configuration(times_s, joints_deg, slices, points, seen, plan_joints, reference,
                               slots, verdicts, problems)
        _joint_position(points, seen, reference, other, thresholds, verdicts, problems)
    else:
        not_judged["configuration"] = not_judged["joint_position"] = \
            "the plan has no joint values"
    if model is not None and model.speed_deg_s is not None:
        _speeds(times_s, joints_deg, slices, model, thresholds, verdicts, problems)
    else:
        not_judged["joint_speed"] = "no joint speed limits (the scene has no arm)"
    _noise(times_s, joints_deg, slices, thresholds, verdicts, problems)
    return JointChecks({k: tuple(v) for k, v in verdicts.items()},
                       tuple(tuple(p) for p in problems), not_judged)


def _judged_points(move: int, points: list) -> list:
    """The points move ``move`` (0-based) judges: its end, and for the first its start too."""
    return [points[0], points[1]] if move == 0 else [points[move + 1]]


def _at_points(times, joints, points) -> dict[int, np.ndarray]:
    """The logged joints at each reached point's closest approach (interpolated)."""
    reached = [p for p in points if p.reached]
    if not reached:
        return {}
    at = np.array([p.closest_s for p in reached])
    i = np.clip(np.searchsorted(times, at, side="right"), 1, len(times) - 1)
    span = times[i] - times[i - 1]
    share = np.clip(np.divide(at - times[i - 1], span, out=np.zeros_like(at), where=span > 0),
                    0.0, 1.0)[:, None]
    values = joints[i - 1] + share * (joints[i] - joints[i - 1])
    return {p.index: v for p, v in zip(reached, values)}


def _limits(times, joints, slices, model, thresholds, verdicts, problems) -> None:
    margin = thresholds.joint_limit_margin_deg
    low = np.asarray(model.lower_deg, dtype=float) + margin
    high = np.asarray(model.upper_deg, dtype=float) - margin
    beyond = np.maximum(low - joints, joints - high)                      # (k, 6), > 0 outside
    for j, mine in enumerate(slices):
        if not mine.size:
            continue
        worst = beyond[mine]
        at = np.unravel_index(int(np.argmax(worst)), worst.shape)
        verdicts["joint_limits"][j] = bool(worst[at] <= 0)
        if worst[at] > 0:
            i, axis = mine[at[0]], at[1]
            limit = high[axis] if joints[i, axis] > high[axis] else low[axis]
            problems[j].append(f"joint {axis + 1} at {joints[i, axis]:.2f} deg at "
                               f"{times[i]:.3f} s, beyond its limit {limit:g} deg"
                               + (f" (margin {margin:g} deg)" if margin else ""))


def _configuration(times, joints, slices, points, seen, plan_joints, reference, slots,
                   verdicts, problems) -> set[int]:
    """Judge the configuration; returns the points where the arm is in another one."""
    from ..arm.kinematics import BRANCH_LABELS

    planned_slot = logged_slot = None
    other_points = set()
    if slots is not None:
        planned_slot = np.asarray(slots(plan_joints[:1]))[0]
        step = max(1, int(round(BRANCH_EVERY_S / float(np.median(np.diff(times)))))) \
            if len(times) > 1 else 1
        read = np.zeros(len(times), dtype=bool)
        read[::step] = True
        read[[int(mine[-1]) for mine in slices if mine.size]] = True
        logged_slot = np.full(len(times), planned_slot)
        logged_slot[read] = np.asarray(slots(joints[read]))
        if seen:
            indices = list(seen)
            at_points = np.asarray(slots(np.array([seen[k] for k in indices])))
            other_points.update(k for k, slot in zip(indices, at_points) if slot != planned_slot)
    for j in range(len(verdicts["configuration"])):
        judged = [p for p in _judged_points(j, points) if p.reached]
        ok = True
        if logged_slot is not None and slices[j].size:
            other = slices[j][logged_slot[slices[j]] != planned_slot]
            if other.size:
                ok = False
                i = int(other[0])
                problems[j].append(
                    f"at {times[i]:.3f} s the arm is {BRANCH_LABELS[logged_slot[i]]}, planned "
                    f"{BRANCH_LABELS[planned_slot]} ({other.size} of the move's samples read): "
                    "another configuration")
        for point in judged:
            off = seen[point.index] - reference[point.index]
            axis = int(np.argmax(np.abs(off)))
            if abs(off[axis]) > HALF_TURN_DEG:
                ok = False
                other_points.add(point.index)
                problems[j].append(
                    f"at {point.name} joint {axis + 1} is {seen[point.index][axis]:.2f} deg, "
                    f"planned {plan_joints[point.index, axis]:.2f} deg: "
                    f"{abs(off[axis]) / 360:.1f} turns away, another winding")
        judged_something = judged or (logged_slot is not None and slices[j].size)
        verdicts["configuration"][j] = ok if judged_something else None
    return other_points


def _joint_position(points, seen, reference, other, thresholds, verdicts, problems) -> None:
    tolerance = thresholds.max_joint_deviation_deg
    for j in range(len(verdicts["joint_position"])):
        # Another configuration's joints are another solution: the configuration's verdict.
        judged = [p for p in _judged_points(j, points)
                  if p.reached and p.position_ok and p.index not in other]
        ok = True
        for point in judged:
            # Whole turns are the configuration's verdict.
            off = 180.0 - np.mod(180.0 - (seen[point.index] - reference[point.index]), 360.0)
            axis = int(np.argmax(np.abs(off)))
            if abs(off[axis]) > tolerance:
                ok = False
                problems[j].append(
                    f"at {point.name} joint {axis + 1} is {off[axis]:+.2f} deg from its ideal "
                    f"value ({seen[point.index][axis]:.2f} deg, ideal "
                    f"{reference[point.index, axis]:.2f} deg; max {tolerance:g} deg): a "
                    "calibration or kinematic model offset?")
        verdicts["joint_position"][j] = ok if judged else None


def _speeds(times, joints, slices, model, thresholds, verdicts, problems) -> None:
    allowed = np.asarray(model.speed_deg_s, dtype=float) * thresholds.max_joint_speed_pct / 100.0
    share = np.abs(joint_speeds(times, joints)) / allowed                  # (k, 6), > 1 too fast
    for j, mine in enumerate(slices):
        if not mine.size:
            continue
        worst = share[mine]
        at = np.unravel_index(int(np.argmax(worst)), worst.shape)
        verdicts["joint_speed"][j] = bool(worst[at] <= 1.0)
        if worst[at] > 1.0:
            i, axis = mine[at[0]], at[1]
            problems[j].append(f"joint {axis + 1} at {worst[at] * allowed[axis]:.1f} deg/s at "
                               f"{times[i]:.3f} s, above {allowed[axis]:g} deg/s "
                               f"({thresholds.max_joint_speed_pct:g} % of its limit)")


def _noise(times, joints, slices, thresholds, verdicts, problems) -> None:
    tolerance = thresholds.max_joint_noise_deg
    if len(times) < 4:
        return
    # Each third difference counts to the move of its first sample.
    third = _third_differences(times, joints)
    for j, mine in enumerate(slices):
        own = mine[mine < len(third)]
        if own.size < NOISE_MIN_SAMPLES:
            continue
        noise = _spread(third[own])
        axis = int(np.argmax(noise))
        verdicts["joint_noise"][j] = bool(noise[axis] <= tolerance)
        if noise[axis] > tolerance:
            problems[j].append(f"joint {axis + 1} reads with noise of {noise[axis]:.4f} deg "
                               f"(standard deviation; max {tolerance:g} deg): an encoder or "
                               "its cabling?")
