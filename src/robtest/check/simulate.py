"""A simulated execution of a plan, with faults injected on purpose.

Contract: without faults the trace is the ideal motion sampled every
``period_s`` from 0 s to the first sample at or after the final stop: the
TCP's (:mod:`.motion`: stops at ``fine`` points, corner paths at zones), or,
when the plan has an arm, the arm's (:mod:`.jointpath`: the same path in
joint space, slowed where a joint's speed or acceleration limit needs it),
with the TCP's orientation and the joints in the trace. Each fault changes
it in one documented way, is seeded (same plan, faults and seed: the same
trace, byte for byte once written) and draws from its own random stream, so
adding a fault never changes what another one does. Faults are applied in
the fixed order of :data:`FAULT_KINDS`, whatever the order they are given
in; each kind at most once.

Faults that change the motion (the arm follows them: joints and TCP alike)
and faults of a measurement (the log's TCP column, or its joint readings,
alone), ``KIND:AMOUNT`` (the amount's unit in brackets):

- ``miss[:INDEX]`` (index into the plan's path, 0 = start; default the
  middle one, ``len(path) // 2``): the robot skips that point and goes
  straight from the one before to the one after.
- ``slow[:FACTOR]`` (factor in (0, 1], default 0.8): the whole motion is
  played at FACTOR of its speed (speeds x FACTOR, accelerations x FACTOR^2):
  the path is the same, every point is reached later.
- ``lag[:S]`` (seconds, default 0.2): the motion starts S late; the robot
  waits at the first point, every later point is reached S late.
- ``stop[:S]`` (seconds, default 1): the robot halts S seconds half way (in
  time) through move ``len(path) // 2`` (the one arriving at the middle
  point), then goes on: that move lasts S longer, the path is unchanged.
- ``overshoot[:MM]`` (mm, default 3): at each point after the start the TCP
  goes on past it along the direction it arrived from, up to MM and back,
  over :data:`OVERSHOOT_S` (a half sine), while the next move starts.
- ``offset[:MM]`` (mm, default 2; measurement): the whole TCP trace is
  shifted by MM in one direction drawn from the seed (uniform on the
  sphere), as by a base frame calibrated wrong; the joints are as planned.
- ``noise[:MM]`` (mm, default 0.1; measurement): independent Gaussian noise
  of standard deviation MM on each TCP coordinate of each sample.

With an arm (joint J is 1 ... 6):

- ``joint-slow:J[:FACTOR]`` (default 0.5): joint J's speed limit is FACTOR of
  the arm's: the arm keeps the path, and moves where that joint limits the
  pace last longer.
- ``joint-lag:J[:S]`` (default 0.05): joint J follows its command S late
  (a servo lag); the TCP is where the joints put it, off the path while
  joint J moves.
- ``joint-offset:J[:DEG]`` (default 2; a reading): joint J reads DEG more
  than the plan's model has it (a calibration offset: the controller's
  model reaches the planned poses with that joint elsewhere); the TCP is on
  the path.
- ``joint-noise[:DEG]`` (default 0.02; a reading): independent Gaussian
  noise of standard deviation DEG on every joint reading (encoder noise);
  the TCP is on the path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import FaultError, MotionError
from ..plan import Plan
from .motion import IdealTrajectory, ideal_trajectory, trajectory_through
from .trace import Trace

__all__ = [
    "FaultError",
    "Fault",
    "FAULT_KINDS",
    "OVERSHOOT_S",
    "Simulation",
    "parse_fault",
    "simulate",
    "simulation",
    "simulate_trajectory",
]

#: How long an overshoot lasts (out past the point and back), s.
OVERSHOOT_S = 0.1


@dataclass(frozen=True)
class FaultKind:
    """What a fault's amount means: its unit, default and valid range."""

    unit: str
    default: float
    minimum: float
    maximum: float = math.inf
    minimum_included: bool = True
    #: Names a joint first (``KIND:J:AMOUNT``).
    joint: bool = False
    #: Needs the plan's arm.
    arm: bool = False


#: Every fault kind, in the order they are applied.
FAULT_KINDS: dict[str, FaultKind] = {
    "miss": FaultKind("index", math.nan, 0.0),
    "joint-slow": FaultKind("factor", 0.5, 0.0, 1.0, minimum_included=False, joint=True,
                            arm=True),
    "slow": FaultKind("factor", 0.8, 0.0, 1.0, minimum_included=False),
    "lag": FaultKind("s", 0.2, 0.0),
    "stop": FaultKind("s", 1.0, 0.0),
    "overshoot": FaultKind("mm", 3.0, 0.0),
    "joint-lag": FaultKind("s", 0.05, 0.0, joint=True, arm=True),
    "offset": FaultKind("mm", 2.0, 0.0),
    "noise": FaultKind("mm", 0.1, 0.0),
    "joint-offset": FaultKind("deg", 2.0, -math.inf, joint=True, arm=True),
    "joint-noise": FaultKind("deg", 0.02, 0.0, arm=True),
}


@dataclass(frozen=True)
class Fault:
    """One injected fault: a kind of :data:`FAULT_KINDS`, its joint (1-6) if it names one, its amount (NaN: default)."""

    kind: str
    amount: float = math.nan
    joint: int | None = None

    def __str__(self) -> str:
        head = self.kind if self.joint is None else f"{self.kind}:{self.joint}"
        if math.isnan(self.amount):
            return head
        return f"{head}:{self.amount:g}"


def parse_fault(text: str) -> Fault:
    """Read ``KIND``, ``KIND:AMOUNT``, or for a joint's fault ``KIND:J`` and ``KIND:J:AMOUNT``.

    Raises
    ------
    FaultError
        Unknown kind, a joint that is not 1 ... 6, an amount that is not a
        number, out of range, or not a whole number for ``miss``.

    Examples
    --------
    >>> parse_fault("noise:0.5")
    Fault(kind='noise', amount=0.5, joint=None)
    >>> str(parse_fault("joint-lag:2:0.1"))
    'joint-lag:2:0.1'
    """
    kind, _, rest = text.partition(":")
    kind = kind.strip()
    if kind not in FAULT_KINDS:
        raise FaultError(f"--fault {text}: unknown kind {kind!r} "
                         f"(one of {', '.join(FAULT_KINDS)})")
    spec = FAULT_KINDS[kind]
    joint = None
    if spec.joint:
        joint_text, _, rest = rest.partition(":")
        if joint_text.strip() not in ("1", "2", "3", "4", "5", "6"):
            raise FaultError(f"--fault {text}: {kind} names a joint first, 1 to 6 "
                             f"({kind}:J:{spec.unit.upper()}), got {joint_text.strip()!r}")
        joint = int(joint_text)
    amount_text = rest
    if not amount_text.strip():
        return Fault(kind, joint=joint)
    try:
        amount = float(amount_text)
    except ValueError:
        raise FaultError(f"--fault {text}: amount {amount_text!r} is not a number") from None
    too_low = amount < spec.minimum or (amount == spec.minimum and not spec.minimum_included)
    if not math.isfinite(amount) or too_low or amount > spec.maximum:
        low = "[" if spec.minimum_included else "("
        high = f"{spec.maximum:g}]" if math.isfinite(spec.maximum) else "inf)"
        raise FaultError(f"--fault {text}: {kind} amount must be in {low}{spec.minimum:g}, "
                         f"{high} {spec.unit}, got {amount_text}")
    if kind == "miss" and amount != int(amount):
        raise FaultError(f"--fault {text}: miss takes a point index, got {amount_text}")
    return Fault(kind, amount, joint)


def _amount(fault: Fault) -> float:
    return FAULT_KINDS[fault.kind].default if math.isnan(fault.amount) else fault.amount


def simulate(plan: Plan, faults=(), seed: int = 0, period_s: float = 0.01,
             arm=None) -> Trace:
    """Simulate an execution of ``plan``; see the module docstring for faults.

    Parameters
    ----------
    plan : Plan
    faults : iterable of Fault
    seed : int
        Seeds every random draw (noise, the offset's direction).
    period_s : float
        Sampling period, s (the paper's controllers sample every 10 ms).
    arm : ArmModel, optional
        The arm to simulate (default: the plan's, :func:`.jointpath.arm_model_of`).

    Returns
    -------
    Trace

    Raises
    ------
    PlanFileError
        The plan has no move or a speed that cannot be simulated.
    FaultError
        A kind given twice, ``miss`` of a point the path does not have, a
        joint's fault without an arm.
    MotionError
        The plan's arm cannot follow its path.

    Examples
    --------
    >>> from robtest.plan import Plan, Waypoint
    >>> from robtest.scene.model import ProgramSpec, SearchSpec
    >>> plan = Plan("line", "optimal", 500.0, 500.0, ("a", "b"),
    ...             (Waypoint("a", (0.0, 0.0, 0.0)), Waypoint("b", (500.0, 0.0, 0.0))),
    ...             ProgramSpec(speed="v500", acceleration_mm_s2=1000.0), SearchSpec())
    >>> trace = simulate(plan, [parse_fault("lag:0.3")])
    >>> len(trace), round(trace.duration_s, 2)  # 1.5 s of motion, 0.3 s late
    (181, 1.8)
    """
    return simulation(plan, faults, seed, period_s, arm).trace


@dataclass(frozen=True, eq=False)
class Simulation:
    """A simulated execution: its trace, and the arm's motion when the plan has an arm."""

    trace: Trace
    faults: tuple[Fault, ...]
    seed: int
    arm: object = None

    def summary(self) -> list[str]:
        """Lines for a terminal: the arm, its accelerations, where it limits the speed."""
        if self.arm is None:
            return []
        from .jointpath import PLANNING_SHARE

        arm = self.arm
        lines = [f"arm {arm.kinematics.arm.name}: joint accelerations "
                 f"{arm.dynamics.accel_source}; motion planned within "
                 f"{100 * PLANNING_SHARE:g} % of each joint limit"]
        if not arm.limits:
            lines.append("the arm keeps the programmed speed everywhere "
                         f"({arm.duration_s:.3f} s)")
        else:
            lines.append(f"the arm limits the speed on {len(arm.limits)} of "
                         f"{len(arm.points) - 1} moves ({arm.duration_s:.3f} s instead of "
                         f"{arm.tcp.duration_s:.3f} s):")
            lines.extend("  " + limit.text() for limit in arm.limits)
        return lines

    def to_dict(self) -> dict:
        """The ``--json`` of ``robtest simulate``."""
        trace = self.trace
        return {"robtest": 1, "samples": len(trace), "duration_s": round(trace.duration_s, 6),
                "faults": [str(f) for f in self.faults], "seed": self.seed,
                "arm": None if self.arm is None else self.arm.to_dict()}


def simulation(plan: Plan, faults=(), seed: int = 0, period_s: float = 0.01,
               arm=None) -> Simulation:
    """:func:`simulate`, with the arm's motion it followed (see :class:`Simulation`)."""
    from .jointpath import arm_model_of, plan_arm_trajectory

    faults = tuple(faults)
    by_kind = _by_kind(faults)
    model = arm if arm is not None else arm_model_of(plan)
    needing = [f for f in faults if FAULT_KINDS[f.kind].arm]
    if model is None and needing:
        raise FaultError(f"--fault {needing[0]}: needs a plan with an arm (its joints); "
                         "this plan has none")
    ideal = ideal_trajectory(plan)
    keep = list(range(len(ideal.points)))
    if "miss" in by_kind:
        keep = _without_point(ideal, by_kind["miss"].amount)
    dynamics = None
    if model is not None and "joint-slow" in by_kind:
        fault = by_kind["joint-slow"]
        dynamics = model.dynamics.with_speed(fault.joint, _amount(fault))
    if model is None:
        moving = ideal if len(keep) == len(ideal.points) else _through(ideal, keep)
    else:
        try:
            moving = plan_arm_trajectory(plan, model, ideal,
                                         None if len(keep) == len(ideal.points) else keep,
                                         dynamics)
        except MotionError as exc:
            if "miss" not in by_kind:
                raise
            raise FaultError(f"--fault {by_kind['miss']}: {exc}") from None
    trace = _sampled(moving, by_kind, seed, period_s)
    return Simulation(trace, faults, seed, moving if model is not None else None)


def simulate_trajectory(ideal: IdealTrajectory, faults=(), seed: int = 0,
                        period_s: float = 0.01) -> Trace:
    """:func:`simulate` from an already timed ideal trajectory (of the TCP, or the arm's)."""
    by_kind = _by_kind(faults)
    moving = ideal
    if "miss" in by_kind:
        moving = _through(ideal, _without_point(ideal, by_kind["miss"].amount))
    return _sampled(moving, by_kind, seed, period_s)


def _by_kind(faults) -> dict[str, Fault]:
    by_kind: dict[str, Fault] = {}
    for fault in faults:
        if fault.kind in by_kind:
            raise FaultError(f"--fault {fault.kind}: given twice")
        by_kind[fault.kind] = fault
    return by_kind


def _sampled(moving, by_kind: dict[str, Fault], seed: int, period_s: float) -> Trace:
    """Sample ``moving`` (an IdealTrajectory or ArmTrajectory) with the faults of ``by_kind``."""
    if not (math.isfinite(period_s) and period_s > 0):
        raise FaultError(f"--period-ms: must be > 0, got {period_s * 1000:g}")
    amount = {kind: _amount(fault) for kind, fault in by_kind.items()}
    factor = amount.get("slow", 1.0)
    lag_s = amount.get("lag", 0.0)
    overshoot_mm = amount.get("overshoot", 0.0)
    halt_s, halt_at = amount.get("stop", 0.0), math.inf
    if "stop" in amount:
        move = max(1, len(moving.points) // 2)
        halt_at = 0.5 * (moving.arrival_s[move - 1] + moving.arrival_s[move]) / factor + lag_s
    # The real time at which the moving trajectory is at each point.
    stops_s = moving.arrival_s / factor + lag_s
    stops_s = np.where(stops_s > halt_at, stops_s + halt_s, stops_s)
    end_s = stops_s[-1] + (OVERSHOOT_S if overshoot_mm > 0 else 0.0)
    count = int(math.ceil(end_s / period_s - 1e-9)) + 1
    times = np.arange(count) * period_s
    arm = hasattr(moving, "joints_for")

    def motion_time(t: np.ndarray) -> np.ndarray:
        # A halt holds the motion's clock still: after it, everything comes that much later.
        clock = np.where(t < halt_at, t, np.maximum(halt_at, t - halt_s))
        return factor * (clock - lag_s)

    def bump(t: np.ndarray) -> np.ndarray:
        """The overshoot past each point, ``(k, 3)`` mm."""
        out = np.zeros((len(t), 3))
        if overshoot_mm > 0 and len(moving.points) > 1:
            arriving = np.diff(moving.points, axis=0)
            norms = np.linalg.norm(arriving, axis=1, keepdims=True)
            directions = np.divide(arriving, norms, out=np.zeros_like(arriving),
                                   where=norms > 0)
            for stop_s, direction in zip(stops_s[1:], directions):
                phase = (t - stop_s) / OVERSHOOT_S
                shape = np.where((phase > 0) & (phase < 1), np.sin(np.pi * phase), 0.0)
                out += overshoot_mm * shape[:, None] * direction
        return out

    def commanded(t: np.ndarray):
        """Positions, orientations and joints (None without an arm) the motion has at ``t``."""
        m = motion_time(t)
        if not arm:
            return moving.position_at(m) + bump(t), None, None
        poses = moving.tcp_poses_at(m)
        poses[:, :3, 3] += bump(t)
        joints = moving.joints_for(poses, moving.clock.tau_of(m))
        positions, quaternions = _poses(poses)
        return positions, quaternions, joints

    positions, orientations, joints = commanded(times)
    if "joint-lag" in amount:
        j = by_kind["joint-lag"].joint - 1
        joints[:, j] = commanded(times - amount["joint-lag"])[2][:, j]
        positions, orientations = _fk(moving, joints)
    # Measurements: the TCP column, then the joint readings.
    if "offset" in amount:
        direction = _stream(seed, "offset").normal(size=3)
        positions = positions + amount["offset"] * direction / np.linalg.norm(direction)
    if "noise" in amount:
        positions = positions + _stream(seed, "noise").normal(0.0, amount["noise"],
                                                              positions.shape)
    if "joint-offset" in amount:
        joints[:, by_kind["joint-offset"].joint - 1] += amount["joint-offset"]
    if "joint-noise" in amount:
        joints = joints + _stream(seed, "joint-noise").normal(0.0, amount["joint-noise"],
                                                              joints.shape)
    return Trace(times, positions, source="simulate", joints_deg=joints,
                 orientations=orientations)


def _poses(matrices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    from ..arm.kinematics import poses_from_matrices

    return poses_from_matrices(matrices)


def _fk(moving, joints: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    step = 1 << 16
    parts = [_poses(moving.kinematics.tcp(joints[lo:lo + step]))
             for lo in range(0, len(joints), step)]
    return np.vstack([p[0] for p in parts]), np.vstack([p[1] for p in parts])


#: Each kind's random stream number: fixed, so that a kind added later (stop) does not
#: change what the others draw for a seed.
_STREAMS = ("miss", "slow", "lag", "overshoot", "offset", "noise", "stop", "joint-slow",
            "joint-lag", "joint-offset", "joint-noise")


def _stream(seed: int, kind: str) -> np.random.Generator:
    """A random stream of its own for each fault kind, all from one seed."""
    return np.random.default_rng([int(seed), _STREAMS.index(kind)])


def _without_point(ideal, index: float) -> list[int]:
    """The path's indices without point ``index`` (NaN: the middle one)."""
    m = len(ideal.points)
    k = m // 2 if math.isnan(index) else int(index)
    if not 0 <= k < m:
        raise FaultError(f"--fault miss:{k}: the path has points 0 to {m - 1}")
    if m < 3:
        raise FaultError(f"--fault miss:{k}: the path has {m} points; "
                         "skipping one would leave no move")
    return [i for i in range(m) if i != k]


def _through(ideal: IdealTrajectory, keep: list[int]) -> IdealTrajectory:
    return trajectory_through([ideal.names[i] for i in keep], ideal.points[keep],
                              ideal.speed_mm_s, ideal.acceleration_mm_s2, ideal.zone_mm)
