"""The plan's path in joint space, timed within the arm's joint limits.

Contract:

- **Path.** The TCP follows the path of :mod:`.motion` (straight moves,
  parabolic corner paths at zones). Its orientation turns on each move from
  one point's orientation to the next by the fraction of the move's length
  covered (a slerp, as a MoveL interpolates it); in a corner path, as its
  position, it is the superposition of the two moves: the arriving move's
  rotation at the fraction its braking part has covered, then the leaving
  move's at the fraction its starting part has.
- **Joints.** Inverse kinematics along the path on the plan's branch (the
  slot of the plan's joints at the start; every point of a plan of MoveL is
  on it) and winding: the joint path is continuous from the plan's start
  joints, sampled densely enough that no joint moves more than
  :data:`MAX_STEP_DEG` between samples. A sample with no solution on the
  branch, a jump (a singularity crossed), or points whose planned joints are
  a turn away from where the motion gets raise
  :class:`~robtest.errors.MotionError`.
- **Time.** The path parameter is the time ``tau`` of the TCP's own ideal
  motion (:mod:`.motion`: within the programmed speed and acceleration). The
  arm's clock ``t`` runs with ``d tau / d t <= 1``: never faster than the
  programmed motion. Where every joint keeps within :data:`PLANNING_SHARE`
  of its speed and acceleration limits at ``d tau / d t = 1``, the arm's
  motion is the TCP's, exactly. Elsewhere (near a singularity, a large
  reorientation, a fast move of a slow joint) toppra (time-optimal path
  parameterisation by reachability analysis) finds the fastest ``tau(t)``
  within every joint's speed and acceleration, the TCP's acceleration along
  the path within the programmed one, and ``d tau / d t <= 1``: the TCP
  slows down as a controller's does. toppra runs on windows around those
  places, entered and left at the programmed motion's pace. Jerk is not
  limited (toppra's parameterisation is of second order; the arms' sources
  state no jerk).
- **Accelerations.** The catalog's sources state no joint accelerations
  (:attr:`~robtest.arm.model.Arm.max_accel_dps2` is None): the model then
  lets each joint reach its speed limit from rest in :data:`DEFAULT_RAMP_S`
  (acceleration = speed limit / 0.25 s). It is a model, said in every
  report; an arm given with ``accelerations`` uses its own.
- **Where the arm limits the speed**: :attr:`ArmTrajectory.limits`, one
  :class:`SpeedLimit` per slowed move (the joint and limit at its slowest
  instant, the share of the programmed speed left there, both durations).

:class:`ArmTrajectory` answers what :class:`~.motion.IdealTrajectory` does
(positions, arrivals, crossings on the arm's clock), so the judging code
takes either; it also gives orientations and joints at any instant.

Units: mm, s, degrees; quaternions ``[w, x, y, z]``.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np

from ..arm.kinematics import (BRANCH_LABELS, ArmKinematics, pose_matrices, poses_from_matrices,
                              wrap_deg)
from ..arm.model import JOINTS, ArmSetup
from ..errors import ArmError, InternalError, MotionError, PlanFileError
from ..plan import Plan
from .motion import IdealTrajectory

__all__ = [
    "ArmModel",
    "arm_model_of",
    "joint_model_of",
    "DEFAULT_RAMP_S",
    "PLANNING_SHARE",
    "MAX_STEP_DEG",
    "JointDynamics",
    "joint_dynamics",
    "SpeedLimit",
    "TimeMap",
    "ArmTrajectory",
    "arm_trajectory",
    "plan_arm_trajectory",
    "plan_joints_of",
    "plan_orientations_of",
    "POINT_TOLERANCE_MM",
]

#: Without stated accelerations, each joint reaches its speed limit from rest in this time, s.
DEFAULT_RAMP_S = 0.25
#: The share of each joint limit the timing keeps to: toppra holds the limits at its grid
#: points, between them a joint may go a hair beyond; and a controller keeps a margin too.
PLANNING_SHARE = 0.98
#: Largest joint step between grid points, deg: one continuous path, unwrapped without doubt.
MAX_STEP_DEG = 2.0
#: Largest grid spacing on the TCP's clock, s, and in TCP travel, mm (finer where a joint
#: steps more than MAX_STEP_DEG, or needs more than FINE_FROM of a limit).
MAX_GRID_S = 0.25
MAX_GRID_MM = 50.0
#: Where a joint needs more than this share of a limit, the grid is at most FINE_GRID_S apart.
FINE_FROM = 0.5
FINE_GRID_S = 0.002
#: Where the grid's own differences give a joint more than this share of a limit, its
#: derivatives are computed exactly (the grid's are good to far better than this).
SCREEN_FROM = 0.25
#: A joint step over MAX_STEP_DEG on a grid this fine is a jump, s.
MIN_GRID_S = 1e-6
#: The step of the joints' finite differences along the TCP's clock, s.
DIFF_S = 1e-4
#: A window of toppra reaches this far (TCP clock, s) beyond where the limits are exceeded,
#: doubled until the programmed motion can be left and rejoined there.
WINDOW_PAD_S = 0.5
#: A clock rate below 1 by more than this is a slowed motion (toppra itself shaves 1e-4
#: off the rate at each of its steps, for its numbers' sake).
SLOWED = 1e-3
#: Stands for no limit in toppra's constraints.
_UNLIMITED = 1e12


# --- joint limits -------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class JointDynamics:
    """The joint limits the timing keeps: speeds ``(6,)`` deg/s, accelerations ``(6,)`` deg/s^2.

    ``accel_source`` says where the accelerations come from (the model's
    default is a model, and says so).
    """

    speed_deg_s: np.ndarray
    accel_deg_s2: np.ndarray
    accel_source: str

    def with_speed(self, joint: int, factor: float) -> "JointDynamics":
        """The same limits with joint ``joint`` (1-based) at ``factor`` of its speed."""
        speed = self.speed_deg_s.copy()
        speed[joint - 1] *= factor
        return replace(self, speed_deg_s=speed)

    def to_dict(self) -> dict:
        return {"speed_deg_s": [round(float(v), 6) for v in self.speed_deg_s],
                "accel_deg_s2": [round(float(v), 6) for v in self.accel_deg_s2],
                "accelerations": self.accel_source}


def joint_dynamics(arm, accelerations=None) -> JointDynamics:
    """The joint limits of ``arm``: its speeds, and accelerations as given, stated, or modelled.

    Examples
    --------
    >>> from robtest.arm.catalog import arm_by_name
    >>> d = joint_dynamics(arm_by_name("abb_irb2400"))
    >>> d.accel_deg_s2.tolist()[:3], d.accel_source.split(":")[0]
    ([600.0, 600.0, 600.0], 'model')
    """
    speed = np.asarray(arm.max_speed_dps, dtype=float)
    if accelerations is not None:
        return JointDynamics(speed, np.asarray(accelerations, dtype=float), "given")
    if arm.max_accel_dps2 is not None:
        return JointDynamics(speed, np.asarray(arm.max_accel_dps2, dtype=float),
                             "the arm's own")
    return JointDynamics(speed, speed / DEFAULT_RAMP_S,
                         f"model: each joint reaches its speed limit from rest in "
                         f"{DEFAULT_RAMP_S:g} s (the arm's sources state no accelerations)")


#: A plan's joints whose forward kinematics is this far from its points belong to another
#: arm, base or tool, mm.
POINT_TOLERANCE_MM = 0.01


@dataclass(frozen=True, eq=False)
class ArmModel:
    """An arm as a plan uses it: placed (base, tool), with the joint limits the timing keeps."""

    setup: ArmSetup
    dynamics: JointDynamics

    @cached_property
    def kinematics(self) -> ArmKinematics:
        return ArmKinematics.of(self.setup)

    @property
    def name(self) -> str:
        return self.setup.arm.name

    def tcp_from_joints(self, joints) -> tuple[np.ndarray, np.ndarray]:
        """Positions ``(k, 3)`` mm and quaternions ``(k, 4)`` of joints ``(k, 6)`` deg (FK)."""
        joints = np.asarray(joints, dtype=float)
        positions, quaternions = np.empty((len(joints), 3)), np.empty((len(joints), 4))
        step = 1 << 16
        for lo in range(0, len(joints), step):
            part = slice(lo, lo + step)
            positions[part], quaternions[part] = poses_from_matrices(
                self.kinematics.tcp(joints[part]))
        return positions, quaternions

    def slots(self, joints) -> np.ndarray:
        """``(k,) int`` branch slot of each joint vector ``(k, 6)``."""
        joints = np.asarray(joints, dtype=float)
        return np.concatenate([self.kinematics.slots(joints[lo:lo + (1 << 16)])
                               for lo in range(0, len(joints), 1 << 16)] or [np.zeros(0, int)])


def arm_model_of(plan: Plan, setup: ArmSetup | None = None,
                 dynamics: JointDynamics | None = None) -> ArmModel | None:
    """The arm of ``plan`` (None when it has none), checked against its joints.

    ``setup`` places the arm (its base and tool): by default the plan's own
    (``arm_setup`` of the result file), else its catalog arm with no base
    offset and the flange as the TCP. ``dynamics``: :func:`joint_dynamics`
    of the arm by default.

    Raises
    ------
    PlanFileError
        An unknown arm, waypoints without joints, or joints whose forward
        kinematics is not the waypoint (another arm, base or tool).
    """
    if setup is None:
        setup = getattr(plan, "arm_setup", None)
    if setup is None:
        if plan.arm is None:
            return None
        from ..arm.catalog import arm_by_name

        try:
            setup = ArmSetup(arm_by_name(plan.arm))
        except ArmError as exc:
            raise PlanFileError(f"arm: {exc}") from None
    model = ArmModel(setup, dynamics or joint_dynamics(setup.arm))
    joints = plan_joints_of(plan)
    at = np.array([w.at for w in plan.waypoints], dtype=float)
    reached = model.kinematics.tcp(joints)[:, :3, 3]
    off = np.linalg.norm(reached - at, axis=1)
    for k in np.flatnonzero(off > POINT_TOLERANCE_MM)[:1].tolist():
        raise PlanFileError(
            f"waypoints[{k}].joints: {setup.arm.name}'s forward kinematics puts the TCP "
            f"{off[k]:.3f} mm from the point {plan.waypoints[k].name} (another arm, base or "
            "tool than the plan's joints were made with)")
    return model


def joint_model_of(plan: Plan, setup: ArmSetup | None = None,
                   dynamics: JointDynamics | None = None):
    """The :class:`~.joints.JointModel` of ``plan``'s arm (None without one): see :func:`arm_model_of`."""
    from .joints import JointModel

    model = arm_model_of(plan, setup, dynamics)
    return None if model is None else JointModel.of_arm(model)


def plan_joints_of(plan: Plan) -> np.ndarray:
    """``(m, 6)`` the plan's joints at its points.

    Raises
    ------
    PlanFileError
        A waypoint without joints.
    """
    for k, w in enumerate(plan.waypoints):
        if w.joints is None:
            raise PlanFileError(f"waypoints[{k}].joints: required with an arm (the plan's "
                                "branch and windings)")
    return np.array([w.joints for w in plan.waypoints], dtype=float).reshape(-1, JOINTS)


def plan_orientations_of(plan: Plan) -> np.ndarray:
    """``(m, 4)`` the TCP's orientation at each point: its own, else the program's."""
    default = plan.program.orientation
    return np.array([w.orientation or default for w in plan.waypoints], dtype=float)


def plan_arm_trajectory(plan: Plan, model: ArmModel, tcp: IdealTrajectory | None = None,
                        keep=None, dynamics: JointDynamics | None = None) -> ArmTrajectory:
    """:func:`arm_trajectory` of ``plan`` (its points ``keep`` only, when given)."""
    from .motion import ideal_trajectory, trajectory_through

    joints, orientations = plan_joints_of(plan), plan_orientations_of(plan)
    if keep is None:
        tcp = tcp or ideal_trajectory(plan)
    else:
        base = tcp or ideal_trajectory(plan)
        keep = list(keep)
        tcp = trajectory_through([base.names[i] for i in keep], base.points[keep],
                                 base.speed_mm_s, base.acceleration_mm_s2, base.zone_mm)
        joints, orientations = joints[keep], orientations[keep]
    return arm_trajectory(tcp, orientations, joints, model.kinematics, dynamics or model.dynamics)


# --- the arm's clock ----------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class TimeMap:
    """The arm's clock ``t`` against the TCP's ``tau``: piecewise constant ``d2 tau / dt2``.

    Attributes
    ----------
    tau, t : (n,) float
        Matching instants (grid points), both increasing.
    rate : (n,) float
        ``d tau / d t`` at each (> 0).
    accel : (n - 1,) float
        ``d2 tau / d t2`` on each interval.
    """

    tau: np.ndarray
    t: np.ndarray
    rate: np.ndarray
    accel: np.ndarray

    @classmethod
    def identity(cls, end: float) -> "TimeMap":
        return cls(np.array([0.0, end]), np.array([0.0, end]), np.ones(2), np.zeros(1))

    def tau_of(self, t) -> np.ndarray:
        """``tau`` at the arm's times ``t`` (before 0 and after the end: one for one)."""
        t = np.asarray(t, dtype=float)
        i = np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, len(self.t) - 2)
        dt = t - self.t[i]
        inside = (dt >= 0) & (t <= self.t[-1])
        out = self.tau[i] + dt * (self.rate[i] + 0.5 * self.accel[i] * dt)
        # Outside the motion the clocks run side by side (nothing moves there).
        before = t < self.t[0]
        out = np.where(before, self.tau[0] + (t - self.t[0]), out)
        return np.where(~inside & ~before, self.tau[-1] + (t - self.t[-1]), out)

    def t_of(self, tau) -> np.ndarray:
        """The arm's time at TCP clock instants ``tau``."""
        tau = np.asarray(tau, dtype=float)
        i = np.clip(np.searchsorted(self.tau, tau, side="right") - 1, 0, len(self.tau) - 2)
        d = tau - self.tau[i]
        inside = (d >= 0) & (tau <= self.tau[-1])
        end_rate = np.sqrt(np.maximum(self.rate[i] ** 2 + 2.0 * self.accel[i] * d, 0.0))
        out = self.t[i] + 2.0 * d / (self.rate[i] + end_rate)
        before = tau < self.tau[0]
        out = np.where(before, self.t[0] + (tau - self.tau[0]), out)
        return np.where(~inside & ~before, self.t[-1] + (tau - self.tau[-1]), out)

    def rate_at(self, t) -> np.ndarray:
        """``d tau / d t`` at the arm's times ``t``."""
        t = np.asarray(t, dtype=float)
        i = np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, len(self.t) - 2)
        dt = np.clip(t - self.t[i], 0.0, None)
        return np.where((t < self.t[0]) | (t > self.t[-1]), 1.0, self.rate[i] + self.accel[i] * dt)


# --- where the arm limits the speed -----------------------------------------------------


@dataclass(frozen=True)
class SpeedLimit:
    """A move the arm makes slower than programmed.

    ``move`` (1-based) from point ``start`` to ``end``; at ``at_s`` (the
    arm's clock) the TCP moves at ``share`` of the programmed motion's speed
    there, held back by ``joint`` (1-based; None: the TCP's own programmed
    acceleration, braking for or leaving a slower stretch) and its ``limit``
    (``speed`` or ``acceleration``); the move lasts ``arm_s`` instead of the
    programmed ``tcp_s``.
    """

    move: int
    start: str
    end: str
    joint: int | None
    limit: str
    share: float
    at_s: float
    tcp_s: float
    arm_s: float

    def text(self) -> str:
        by = (f"joint {self.joint} {self.limit}" if self.joint is not None
              else "the programmed acceleration (braking for, or leaving, a joint's limit nearby)")
        return (f"move {self.move} ({self.start} -> {self.end}): {by} holds the TCP to "
                f"{100 * self.share:.1f} % of its programmed speed at {self.at_s:.3f} s; the "
                f"move takes {self.arm_s:.3f} s instead of {self.tcp_s:.3f} s "
                f"({self.arm_s - self.tcp_s:+.3f} s)")

    def to_dict(self) -> dict:
        return {"move": self.move, "from": self.start, "to": self.end, "joint": self.joint,
                "limit": self.limit if self.joint is not None else "tcp acceleration",
                "speed_share": round(self.share, 6), "at_s": round(self.at_s, 6),
                "programmed_s": round(self.tcp_s, 6), "arm_s": round(self.arm_s, 6)}


# --- the path's poses ---------------------------------------------------------------------


class _Poses:
    """TCP poses along the TCP ideal's path, with the orientation model of the contract."""

    def __init__(self, tcp: IdealTrajectory, orientations: np.ndarray):
        from scipy.spatial.transform import Rotation  # scipy.spatial takes 0.4 s: only logs with joints

        self.tcp = tcp
        rotations = Rotation.from_quat(np.asarray(orientations, dtype=float), scalar_first=True)
        self.matrices = rotations.as_matrix()                        # (m, 3, 3)
        # Move j's rotation, as a rotation vector in the scene frame and in point j's frame.
        self.world = (rotations[1:] * rotations[:-1].inv()).as_rotvec()
        self.body = (rotations[:-1].inv() * rotations[1:]).as_rotvec()

    def at(self, phase: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """``(k, 4, 4)`` TCP poses at ``tau`` in the given phases (continued beyond them)."""
        from scipy.spatial.transform import Rotation

        position = self.tcp.motion_in(phase, tau, order=0)[0]
        arriving, f_in, leaving, f_out = self.tcp.move_fractions(phase, tau)
        turn = Rotation.from_rotvec(f_in[:, None] * self.world[arriving]).as_matrix()
        rotation = turn @ self.matrices[arriving]
        corner = np.flatnonzero(leaving >= 0)
        if corner.size:
            leave = Rotation.from_rotvec(f_out[corner, None]
                                         * self.body[leaving[corner]]).as_matrix()
            rotation[corner] = rotation[corner] @ leave
        out = np.zeros((len(tau), 4, 4))
        out[:, :3, :3] = rotation
        out[:, :3, 3] = position
        out[:, 3, 3] = 1.0
        return out


# --- the trajectory -----------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class ArmTrajectory:
    """The plan's motion as the arm makes it (see the module docstring).

    Attributes
    ----------
    tcp : IdealTrajectory
        The programmed TCP motion: the path, and the clock ``tau``.
    clock : TimeMap
        The arm's time against ``tau``.
    kinematics : ArmKinematics
    dynamics : JointDynamics
    slot : int
        The branch slot the whole path is on.
    grid_tau : (n,) float
        The grid along ``tau``.
    grid_joints, grid_rates : (n, 6) float
        Joints (deg, unwrapped) and their derivatives along ``tau`` (deg/s) there.
    limits : tuple of SpeedLimit
        The moves the arm makes slower than programmed.
    """

    tcp: IdealTrajectory
    clock: TimeMap
    kinematics: ArmKinematics
    dynamics: JointDynamics
    slot: int
    grid_tau: np.ndarray
    grid_joints: np.ndarray
    grid_rates: np.ndarray
    limits: tuple[SpeedLimit, ...]
    poses: _Poses

    # What IdealTrajectory answers, on the arm's clock.

    @property
    def names(self) -> tuple[str, ...]:
        return self.tcp.names

    @property
    def points(self) -> np.ndarray:
        return self.tcp.points

    @property
    def speed_mm_s(self) -> float:
        return self.tcp.speed_mm_s

    @property
    def acceleration_mm_s2(self) -> float:
        return self.tcp.acceleration_mm_s2

    @property
    def zone_mm(self) -> float:
        return self.tcp.zone_mm

    @property
    def radii_mm(self) -> np.ndarray:
        return self.tcp.radii_mm

    @property
    def lengths_mm(self) -> np.ndarray:
        return self.tcp.lengths_mm

    @property
    def directions(self) -> np.ndarray:
        return self.tcp.directions

    @property
    def stretch_starts(self) -> np.ndarray:
        return self.tcp.stretch_starts

    @property
    def stretch_ends(self) -> np.ndarray:
        return self.tcp.stretch_ends

    @property
    def closest_mm(self) -> np.ndarray:
        return self.tcp.closest_mm

    @property
    def arrival_along_mm(self) -> np.ndarray:
        return self.tcp.arrival_along_mm

    def along(self, k, positions, approaching) -> np.ndarray:
        return self.tcp.along(k, positions, approaching)

    @cached_property
    def arrival_s(self) -> np.ndarray:
        """``(m,) float`` when the TCP is nearest each point, on the arm's clock."""
        return self.clock.t_of(self.tcp.arrival_s)

    @cached_property
    def knots_s(self) -> np.ndarray:
        return self.clock.t_of(self.tcp.knots_s)

    @property
    def duration_s(self) -> float:
        return float(self.arrival_s[-1])

    def position_at(self, times_s) -> np.ndarray:
        """``(k, 3) float`` TCP positions at the arm's times."""
        return self.tcp.position_at(self.clock.tau_of(times_s))

    def crossing_s(self, k, level_mm, approaching) -> np.ndarray:
        """:meth:`IdealTrajectory.crossing_s` on the arm's clock (the same path, another pace)."""
        return self.clock.t_of(self.tcp.crossing_s(k, level_mm, approaching))

    def approach_s(self, k, level_mm) -> np.ndarray:
        return self.crossing_s(k, level_mm, True)

    def leave_s(self, k, level_mm) -> np.ndarray:
        return self.crossing_s(k, level_mm, False)

    # What the arm adds.

    def tcp_poses_at(self, times_s) -> np.ndarray:
        """``(k, 4, 4)`` TCP poses at the arm's times (at the ends before and after)."""
        tau = np.clip(self.clock.tau_of(times_s), 0.0, self.tcp.knots_s[-1])
        return self.poses.at(self.tcp.phase_of(tau), tau)

    def orientation_at(self, times_s) -> np.ndarray:
        """``(k, 4)`` TCP orientations ``[w, x, y, z]`` at the arm's times."""
        return poses_from_matrices(self.tcp_poses_at(times_s))[1]

    def joints_at(self, times_s) -> np.ndarray:
        """``(k, 6)`` joints (deg) at the arm's times: inverse kinematics on the path's branch."""
        times_s = np.asarray(times_s, dtype=float)
        return self.joints_for(self.tcp_poses_at(times_s), self.clock.tau_of(times_s))

    def joints_for(self, poses: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Joints of TCP poses ``(k, 4, 4)`` on the path's branch, on the winding of ``tau``.

        The poses need not be on the path (an overshoot): each solution is
        unwrapped next to the path's joints at ``tau`` on the TCP's clock.

        Raises
        ------
        MotionError
            A pose the branch does not reach.
        """
        out = np.empty((len(poses), JOINTS))
        step = 1 << 15
        for lo in range(0, len(poses), step):
            part = slice(lo, lo + step)
            near = self._near(np.clip(tau[part], 0.0, self.tcp.knots_s[-1]))
            found = self.kinematics.solve(poses[part])[:, self.slot]
            if np.isnan(found[:, 0]).any():
                at = lo + int(np.flatnonzero(np.isnan(found[:, 0]))[0])
                raise MotionError(f"the pose at {at} ({np.round(poses[at, :3, 3], 3).tolist()} "
                                  f"mm) is out of the arm's reach on its branch "
                                  f"({BRANCH_LABELS[self.slot]})")
            out[part] = near + wrap_deg(found - near)
        return out

    def _near(self, tau: np.ndarray) -> np.ndarray:
        """The grid's joints at ``tau``: cubic Hermite between grid points (their winding)."""
        g = self.grid_tau
        i = np.clip(np.searchsorted(g, tau, side="right") - 1, 0, len(g) - 2)
        h = (g[i + 1] - g[i])[:, None]
        s = ((tau - g[i])[:, None] / h)
        q0, q1 = self.grid_joints[i], self.grid_joints[i + 1]
        d0, d1 = self.grid_rates[i] * h, self.grid_rates[i + 1] * h
        s2, s3 = s * s, s * s * s
        return ((2 * s3 - 3 * s2 + 1) * q0 + (s3 - 2 * s2 + s) * d0 + (-2 * s3 + 3 * s2) * q1
                + (s3 - s2) * d1)

    def to_dict(self) -> dict:
        """What the JSON reports say of the arm's timing."""
        return {"arm": self.kinematics.arm.name, "branch": BRANCH_LABELS[self.slot],
                "limits": self.dynamics.to_dict(), "planning_share": PLANNING_SHARE,
                "programmed_s": round(float(self.tcp.duration_s), 6),
                "arm_s": round(self.duration_s, 6),
                "slowed_moves": [limit.to_dict() for limit in self.limits]}


def arm_trajectory(tcp: IdealTrajectory, orientations, plan_joints, kinematics: ArmKinematics,
                   dynamics: JointDynamics) -> ArmTrajectory:
    """The arm's motion along ``tcp`` (see the module docstring).

    Parameters
    ----------
    tcp : IdealTrajectory
        The programmed motion (at least two points).
    orientations : (m, 4) float
        The TCP's orientation at each point, ``[w, x, y, z]``.
    plan_joints : (m, 6) float
        The plan's joints at each point (deg): the branch and windings.
    kinematics : ArmKinematics
    dynamics : JointDynamics

    Raises
    ------
    MotionError
        The path cannot be followed on the plan's branch (see the contract).
    """
    plan_joints = np.asarray(plan_joints, dtype=float)
    poses = _Poses(tcp, orientations)
    slot = _branch(kinematics, plan_joints, tcp.names)
    grid = _Grid(tcp, poses, kinematics, slot, dynamics, plan_joints)
    clock, windows = _timing(grid, tcp, dynamics)
    arm = ArmTrajectory(tcp, clock, kinematics, dynamics, slot, grid.tau, grid.q, grid.dq,
                        (), poses)
    return replace(arm, limits=_limits(grid, tcp, clock, windows, dynamics))


def _branch(kinematics: ArmKinematics, plan_joints: np.ndarray, names) -> int:
    """The one slot of every point of the plan (a MoveL keeps its branch)."""
    slots = kinematics.slots(plan_joints)
    for k in np.flatnonzero(slots != slots[0]).tolist():
        raise MotionError(
            f"point {k} ({names[k]}): the plan's joints are on the branch "
            f"{BRANCH_LABELS[slots[k]]}, the start's on {BRANCH_LABELS[slots[0]]}: straight "
            "moves (MoveL) keep the arm's branch")
    return int(slots[0])


class _Grid:
    """The joint path sampled along the TCP clock: joints and their derivatives at grid points.

    Each grid point belongs to one phase of the TCP motion (its polynomial
    gives the pose and derivatives there); at every phase change the grid
    has a point just before it (the old phase) and one at it (the new one),
    so that each side's acceleration is held.
    """

    def __init__(self, tcp, poses, kinematics, slot, dynamics, plan_joints):
        self.tcp, self.poses, self.kin, self.slot = tcp, poses, kinematics, slot
        self.share_v = dynamics.speed_deg_s * PLANNING_SHARE
        self.share_a = dynamics.accel_deg_s2 * PLANNING_SHARE
        tau, phase = self._initial()
        columns = {"tau": tau, "phase": phase, "wrapped": self._solve(phase, tau)}
        columns = self._refine(columns, with_rates=False)
        # Derivatives from the grid itself first; exact ones (by inverse kinematics a step on
        # either side) where a joint may need a fair share of a limit.
        columns["dq"], columns["ddq"] = _grid_derivatives(columns["tau"], columns["phase"],
                                                          columns["wrapped"])
        close = self._ratio(columns["dq"], columns["ddq"]) > SCREEN_FROM
        if close.any():
            exact = self._derivatives(columns["phase"][close], columns["tau"][close],
                                      columns["wrapped"][close])
            columns["dq"][close], columns["ddq"][close] = exact
        columns = self._refine(columns, with_rates=True)
        self.tau, self.phase = columns["tau"], columns["phase"]
        self.dq, self.ddq = columns["dq"], columns["ddq"]
        self.q = self._unwrap(columns["wrapped"], plan_joints)
        self.ds, self.dds = self._tcp_derivatives()
        self._check_points(plan_joints)

    def _initial(self) -> tuple[np.ndarray, np.ndarray]:
        tcp = self.tcp
        table = tcp.phases
        starts = table["start"]
        ends = self._phase_end(np.arange(len(starts)))
        rows = np.arange(len(starts))
        speeds = [np.linalg.norm(v, axis=1) for v in
                  (tcp.motion_in(rows, starts, 1)[1], tcp.motion_in(rows, ends, 1)[1])]
        durations = ends - starts
        travel = np.maximum(speeds[0], speeds[1]) * durations
        count = np.maximum.reduce([np.full(len(rows), 2), np.ceil(durations / MAX_GRID_S),
                                   np.ceil(travel / MAX_GRID_MM)]).astype(int)
        tau = [starts[i] + durations[i] * np.arange(count[i]) / count[i] for i in rows]
        # Just before each phase change, a point of the phase that ends there.
        before = ends - np.minimum(MIN_GRID_S, durations * 1e-3)
        before[-1] = ends[-1]
        tau = np.concatenate([np.append(t, b) for t, b in zip(tau, before)])
        phase = np.repeat(rows, count + 1)
        return tau, phase

    def _solve(self, phase: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Joints (wrapped) on the branch at ``tau`` in ``phase``."""
        found = self.kin.solve(self.poses.at(phase, tau))[:, self.slot]
        missing = np.flatnonzero(np.isnan(found[:, 0]))
        if missing.size:
            at = float(tau[missing[0]])
            move = self._move(at)
            raise MotionError(
                f"move {move} ({self.tcp.names[move - 1]} -> {self.tcp.names[move]}): the arm "
                f"cannot reach the path on its branch ({BRANCH_LABELS[self.slot]}) at "
                f"{at:.3f} s of the programmed motion")
        return found

    def _move(self, tau: float) -> int:
        arrival = self.tcp.arrival_s
        return int(np.clip(np.searchsorted(arrival, tau, side="left"), 1, len(arrival) - 1))

    def _refine(self, columns: dict, with_rates: bool) -> dict:
        """Bisect where a joint steps too far, or (with rates) nears a limit on a coarse grid."""
        for _ in range(64):
            tau, wrapped = columns["tau"], columns["wrapped"]
            gap = np.diff(tau)
            step = np.abs(wrap_deg(np.diff(wrapped, axis=0))).max(axis=1)
            need = (step > MAX_STEP_DEG) & (gap > 2 * MIN_GRID_S)
            jump = np.flatnonzero((step > MAX_STEP_DEG) & ~need)
            if jump.size:
                at = float(tau[jump[0]])
                move = self._move(at)
                raise MotionError(
                    f"move {move} ({self.tcp.names[move - 1]} -> {self.tcp.names[move]}): the "
                    f"joints jump at {at:.3f} s of the programmed motion (a singularity on the "
                    f"branch {BRANCH_LABELS[self.slot]}): the arm cannot follow the path there")
            if with_rates:
                ratio = self._ratio(columns["dq"], columns["ddq"])
                near = np.maximum(ratio[:-1], ratio[1:]) > FINE_FROM
                need |= near & (gap > FINE_GRID_S)
            if not need.any():
                return columns
            at = np.flatnonzero(need)
            phase = columns["phase"]
            middle = 0.5 * (tau[at] + tau[at + 1])
            # The middle of an interval is in the phase of its left end, or the next one.
            mid_phase = np.where(middle < self._phase_end(phase[at]), phase[at], phase[at + 1])
            new = {"tau": middle, "phase": mid_phase, "wrapped": self._solve(mid_phase, middle)}
            if with_rates:
                new["dq"], new["ddq"] = self._derivatives(mid_phase, middle, new["wrapped"])
            columns = {key: np.insert(values, at + 1, new[key], axis=0)
                       for key, values in columns.items()}
        raise InternalError("the joint path's grid did not settle in 64 rounds")

    def _phase_end(self, phase: np.ndarray) -> np.ndarray:
        starts = self.tcp.phases["start"]
        ends = np.append(starts[1:], self.tcp.knots_s[-1])
        return ends[phase]

    def _derivatives(self, phase, tau, wrapped) -> tuple[np.ndarray, np.ndarray]:
        """Joint derivatives along tau, deg/s and deg/s^2, by central differences in each phase."""
        h = DIFF_S
        ahead = self._solve(phase, tau + h)
        behind = self._solve(phase, tau - h)
        up, down = wrap_deg(ahead - wrapped), wrap_deg(behind - wrapped)
        return (up - down) / (2 * h), (up + down) / (h * h)

    def _ratio(self, rates, second) -> np.ndarray:
        """``(n,)`` the largest share of a joint limit needed at the programmed pace."""
        return np.maximum(np.abs(rates) / self.share_v, np.abs(second) / self.share_a).max(axis=1)

    def _unwrap(self, wrapped: np.ndarray, plan_joints: np.ndarray) -> np.ndarray:
        first = plan_joints[0] + wrap_deg(wrapped[0] - plan_joints[0])
        steps = wrap_deg(np.diff(wrapped, axis=0))
        return first + np.vstack([np.zeros((1, JOINTS)), np.cumsum(steps, axis=0)])

    def _tcp_derivatives(self) -> tuple[np.ndarray, np.ndarray]:
        """Speed along the path and acceleration along it, on the TCP clock (mm/s, mm/s^2)."""
        tcp = self.tcp
        _, velocity, acceleration = tcp.motion_in(self.phase, self.tau, order=2)
        corner = tcp.phases["kind"][self.phase] == 1
        ref = tcp.phases["ref"][self.phase]
        direction = tcp.directions[np.where(corner, 0, ref)]
        speed = np.einsum("ij,ij->i", velocity, direction)
        along = np.einsum("ij,ij->i", acceleration, direction)
        if corner.any():
            norm = np.linalg.norm(velocity[corner], axis=1)
            speed[corner] = norm
            along[corner] = np.einsum("ij,ij->i", velocity[corner],
                                      acceleration[corner]) / np.maximum(norm, 1e-300)
        return speed, along

    def _check_points(self, plan_joints: np.ndarray) -> None:
        """The joints where the motion reaches each point against the plan's (winding, value)."""
        tcp = self.tcp
        arrival = tcp.arrival_s
        g = self.tau
        i = np.clip(np.searchsorted(g, arrival, side="right") - 1, 0, len(g) - 1)
        exact = self._solve(tcp.phase_of(arrival, left=True), arrival)
        # q[i] is at or just before the arrival, within MAX_STEP_DEG: its winding is the arrival's.
        reached = self.q[i] + wrap_deg(exact - self.q[i])
        off = reached - plan_joints
        for k in range(len(arrival)):
            worst = int(np.argmax(np.abs(off[k])))
            turned = abs(off[k, worst]) > 180.0
            stop = tcp.radii_mm[k] == 0
            if turned or (stop and abs(off[k, worst]) > 1e-3):
                why = ("a turn away: the plan's windings do not follow one from the other"
                       if turned else "the plan's joints are not the arm's at the point "
                       "(another base or tool?)")
                raise MotionError(
                    f"point {k} ({tcp.names[k]}): the arm's motion gets joint {worst + 1} to "
                    f"{reached[k, worst]:.3f} deg, the plan has {plan_joints[k, worst]:.3f} deg "
                    f"({why})")


def _grid_derivatives(tau: np.ndarray, phase: np.ndarray,
                      wrapped: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Joint derivatives along tau from the grid's own values: three-point differences in each phase.

    Each point takes its neighbours in its phase (one side at a phase's
    ends): the parabola through three grid values, differentiated.
    """
    n = len(tau)
    q = np.vstack([np.zeros((1, JOINTS)), np.cumsum(wrap_deg(np.diff(wrapped, axis=0)), axis=0)])
    i = np.arange(n)
    first = np.r_[True, phase[1:] != phase[:-1]]
    last = np.r_[phase[1:] != phase[:-1], True]
    # The middle of each point's three: itself, or its neighbour at a phase's end.
    middle = np.where(first, i + 1, np.where(last, i - 1, i))
    middle = np.clip(middle, 1, n - 2)
    a, b, c = middle - 1, middle, middle + 1
    h1, h2 = (tau[b] - tau[a])[:, None], (tau[c] - tau[b])[:, None]
    slope1, slope2 = (q[b] - q[a]) / h1, (q[c] - q[b]) / h2
    second = 2.0 * (slope2 - slope1) / (h1 + h2)
    # The parabola's slope at the point's own place.
    first_order = slope1 + second * ((tau[i] - tau[a])[:, None] - 0.5 * h1)
    return first_order, second


def _timing(grid: _Grid, tcp: IdealTrajectory, dynamics: JointDynamics):
    """The arm's clock: the programmed pace, and toppra where the limits need more time."""
    n = len(grid.tau)
    ratio = grid._ratio(grid.dq, grid.ddq)
    tcp_ratio = np.abs(grid.dds) / (tcp.acceleration_mm_s2 * (1 + 1e-9))
    bad = np.flatnonzero((ratio > 1.0) | (tcp_ratio > 1.0))
    rate = np.ones(n)
    accel = np.zeros(n - 1)
    windows: list[tuple[int, int]] = []
    groups: list[tuple[int, int]] = []
    for lo, hi in (_groups(grid.tau, bad) if bad.size else []):
        window = _toppra_window(grid, tcp, lo, hi, rate, accel)
        # A window that reaches into the one before is timed again with it, as one.
        while windows and window[0] <= windows[-1][1]:
            windows.pop()
            lo = groups.pop()[0]
            window = _toppra_window(grid, tcp, lo, hi, rate, accel)
        windows.append(window)
        groups.append((lo, hi))
    steps = np.diff(grid.tau)
    dt = 2.0 * steps / (rate[:-1] + rate[1:])
    # t = tau + the time lost so far: exact where nothing is slowed.
    lost = np.concatenate([[0.0], np.cumsum(np.where(dt == steps, 0.0, dt - steps))])
    return TimeMap(grid.tau, grid.tau + lost, rate, accel), windows


def _groups(tau: np.ndarray, bad: np.ndarray) -> list[tuple[int, int]]:
    """Runs of grid points over a limit, those closer than two pads joined."""
    groups = []
    lo = hi = int(bad[0])
    for i in bad[1:].tolist():
        if tau[i] - tau[hi] > 2 * WINDOW_PAD_S:
            groups.append((lo, hi))
            lo = i
        hi = i
    groups.append((lo, hi))
    return groups


def _window(grid: _Grid, lo: int, hi: int, pad: float) -> tuple[int, int]:
    """The grid points from ``pad`` before point ``lo`` to ``pad`` after point ``hi``."""
    tau = grid.tau
    start = int(np.searchsorted(tau, tau[lo] - pad, side="left"))
    stop = int(np.searchsorted(tau, tau[hi] + pad, side="right")) - 1
    return max(start, 0), min(stop, len(tau) - 1)


def _toppra_window(grid: _Grid, tcp: IdealTrajectory, lo: int, hi: int, rate: np.ndarray,
                   accel: np.ndarray) -> tuple[int, int]:
    """Time grid points ``lo .. hi`` and a pad around them with toppra; fills ``rate``, ``accel``.

    The window is entered and left at the programmed pace (rate 1), except at
    the ends of the motion, where the arm is at rest and any rate it can
    hold there will do. Returns the window's grid range.
    """
    tau = grid.tau
    pad = WINDOW_PAD_S
    while True:
        start, stop = _window(grid, lo, hi, pad)
        sd = _toppra(grid, tcp, start, stop)
        if sd is not None:
            break
        if start == 0 and stop == len(tau) - 1:
            raise InternalError("toppra found no timing of the whole path within the joint "
                                "limits, though the arm can always go slower")
        pad *= 2.0
    rate[start:stop + 1] = sd
    d = np.diff(tau[start:stop + 1])
    accel[start:stop] = (sd[1:] ** 2 - sd[:-1] ** 2) / (2.0 * d)
    return start, stop


def _end_rate(grid: _Grid, tcp: IdealTrajectory, i: int) -> float:
    """The highest rate the arm can hold where it is at rest (the motion's ends): from accelerations."""
    need = np.concatenate([np.abs(grid.ddq[i]) / grid.share_a,
                           [abs(grid.dds[i]) / tcp.acceleration_mm_s2]])
    worst = float(need.max())
    return 1.0 if worst <= 1.0 else math.sqrt(1.0 / worst) * (1 - 1e-9)


def _toppra(grid: _Grid, tcp: IdealTrajectory, start: int, stop: int) -> np.ndarray | None:
    """toppra on grid points ``start .. stop``: the rate at each, or None when it finds none."""
    import toppra
    import toppra.algorithm as algorithm
    import toppra.constraint as constraint

    logging.getLogger("toppra").setLevel(logging.ERROR)  # it logs each numerical retry
    part = slice(start, stop + 1)
    m = stop - start + 1
    first = np.column_stack([grid.dq[part], np.ones(m), grid.ds[part]])
    second = np.column_stack([grid.ddq[part], np.zeros(m), grid.dds[part]])
    values = np.column_stack([grid.q[part], grid.tau[part], np.zeros(m)])
    path = _GridPath(grid.tau[part], values, first, second)
    speed = np.concatenate([grid.share_v, [1.0, _UNLIMITED]])
    acceleration = np.concatenate([grid.share_a, [_UNLIMITED, tcp.acceleration_mm_s2]])
    solver = algorithm.TOPPRA(
        [constraint.JointVelocityConstraint(speed),
         constraint.JointAccelerationConstraint(acceleration)],
        path, gridpoints=grid.tau[part], solver_wrapper="seidel")
    sd_start = 1.0 if start > 0 else _end_rate(grid, tcp, 0)
    sd_end = 1.0 if stop < len(grid.tau) - 1 else _end_rate(grid, tcp, stop)
    _, sd, _ = solver.compute_parameterization(sd_start, sd_end)
    if sd is None or np.isnan(sd).any() or np.any(sd <= 0):
        return None
    return np.minimum(sd, 1.0)


class _GridPath:
    """A geometric path known at its grid points only: what toppra evaluates there."""

    def __init__(self, tau, values, first, second):
        self.tau = tau
        self._orders = (values, first, second)

    def __call__(self, positions, order=0):
        at = np.atleast_1d(np.asarray(positions, dtype=float))
        i = np.clip(np.searchsorted(self.tau, at), 0, len(self.tau) - 1)
        if not np.allclose(self.tau[i], at, rtol=0, atol=1e-12):
            raise InternalError("toppra asked for the path between its grid points")
        out = self._orders[order][i]
        return out if np.ndim(positions) else out[0]

    @property
    def dof(self) -> int:
        return self._orders[0].shape[1]

    @property
    def path_interval(self) -> np.ndarray:
        return np.array([self.tau[0], self.tau[-1]])

    @property
    def duration(self) -> float:
        return float(self.tau[-1] - self.tau[0])


def _limits(grid: _Grid, tcp: IdealTrajectory, clock: TimeMap, windows, dynamics) -> tuple:
    """One SpeedLimit per move with a slowed grid point."""
    if not windows:
        return ()
    arrival_tau = tcp.arrival_s
    arrival_t = clock.t_of(arrival_tau)
    move = np.clip(np.searchsorted(arrival_tau, grid.tau, side="left"), 1, len(arrival_tau) - 1)
    out = []
    for k in np.unique(move[clock.rate < 1.0 - SLOWED]).tolist():
        mine = np.flatnonzero((move == k) & (clock.rate < 1.0 - SLOWED))
        i = int(mine[np.argmin(clock.rate[mine])])
        x = clock.rate[i] ** 2
        u = clock.accel[min(i, len(clock.accel) - 1)]
        shares = np.concatenate([
            np.abs(grid.dq[i]) * clock.rate[i] / grid.share_v,
            np.abs(grid.ddq[i] * x + grid.dq[i] * u) / grid.share_a,
            [abs(grid.dds[i] * x + grid.ds[i] * u) / tcp.acceleration_mm_s2]])
        worst = int(np.argmax(shares))
        joint = None if worst == 2 * JOINTS else worst % JOINTS + 1
        limit = "speed" if worst < JOINTS else "acceleration"
        out.append(SpeedLimit(
            move=k, start=tcp.names[k - 1], end=tcp.names[k], joint=joint, limit=limit,
            share=float(clock.rate[i]), at_s=float(clock.t[i]),
            tcp_s=float(arrival_tau[k] - arrival_tau[k - 1]),
            arm_s=float(arrival_t[k] - arrival_t[k - 1])))
    return tuple(out)
