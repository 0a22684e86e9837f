"""The timed ideal trajectory of a plan: where the TCP should be, and when.

Contract:

- **Path.** The plan's points in order, joined by straight moves (``MoveL``).
  At a point programmed with a zone (``z0`` ... ``z200``; every point but
  the first and the last) the TCP leaves the straight line where it enters
  the zone, the zone's radius before the point, and rejoins the next move
  the same distance after it, along a **parabolic corner path**: the
  quadratic Bezier curve from that entry to that exit whose control point is
  the programmed point, tangent to both moves. It is the path of a blend by
  superposition, as industrial controllers blend two moves: the arriving move
  brakes to the point while the leaving one starts from it, both at the same
  constant rate, so the velocity turns linearly from one direction to the
  other. The radius is shortened to half of the shorter neighbouring move
  when zones would overlap (as ABB's controllers do). At ``fine`` points,
  and at the first and the last, the TCP stops.
- **Time.** The first point is left at t = 0 s from rest. Each straight
  stretch between corners has the time-optimal profile (ruckig, one axis
  along the path: :mod:`.profile`) within the programmed speed and
  ``acceleration_mm_s2``, jerk unlimited (the program gives none: the
  profile is a trapezoid, triangular when short), from the speed of the
  corner before to the speed of the corner after. A corner of radius r is
  passed in 2 r / u s at entry speed u, the highest that the programmed
  speed, the corner (its acceleration, u^2 |d_out - d_in| / (2 r) for unit
  directions d, at most ``acceleration_mm_s2``) and the stretches on either
  side (accelerating or braking at ``acceleration_mm_s2`` from the next and
  previous corners, a look-ahead both ways) allow.
- ``arrival_s[k]`` is when the TCP is nearest point k: the stop at a
  ``fine`` point, the middle of a corner path; ``closest_mm[k]`` its
  distance then (0 at a stop, r |d_out - d_in| / 4 at a corner). What is
  left of the move arriving at a point, measured along its direction,
  decreases strictly from the start of the stretch before the point to its
  arrival, and how far the leaving move has gone, along its direction,
  increases strictly from the arrival to the end of the stretch after
  (:meth:`IdealTrajectory.crossing_s` relies on it).

Units: mm, s, mm/s, mm/s^2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..errors import PlanFileError
from ..plan import Plan
from ..scene.program import speed_mm_s, zone_radius_mm
from .profile import Profiles, stretch_profiles

__all__ = [
    "IdealTrajectory",
    "ideal_trajectory",
    "trajectory_through",
    "CORNER_MODEL",
]

#: How a corner path is modelled, in words for reports.
CORNER_MODEL = "parabolic corner path (quadratic Bezier, the point as control point)"
#: Bisection steps when timing a level crossing: 2^-42 of a move's duration.
_BISECTIONS = 42
#: Instants evaluated at once by position_at: bounds its temporary arrays.
_CHUNK = 1 << 17

@dataclass(frozen=True, eq=False)
class IdealTrajectory:
    """Straight moves through ``points`` with corner paths at zones, timed.

    Attributes
    ----------
    names : tuple of str
        The points in the order they are visited (a name may repeat).
    points : (m, 3) float
        Their positions, mm; move k goes from point k-1 to point k.
    arrival_s : (m,) float
        When the TCP is nearest each point, s; ``arrival_s[0] == 0``.
    speed_mm_s, acceleration_mm_s2 : float
        The programmed speed and acceleration.
    zone_mm : float
        The programmed zone radius (0: ``fine``, a stop at every point).
    radii_mm : (m,) float
        The corner radius at each point (0: a stop).
    corner_speed_mm_s : (m,) float
        The speed entering each corner (0 at a stop).
    knots_s : (2m - 2,) float
        Times the pieces begin, then the end: stretch 1, corner 1, stretch 2,
        ..., stretch m-1.
    profiles : Profiles
        The speed profile of each straight stretch.
    """

    names: tuple[str, ...]
    points: np.ndarray
    arrival_s: np.ndarray
    speed_mm_s: float
    acceleration_mm_s2: float
    zone_mm: float
    radii_mm: np.ndarray
    corner_speed_mm_s: np.ndarray
    knots_s: np.ndarray
    profiles: Profiles

    @cached_property
    def lengths_mm(self) -> np.ndarray:
        """``(m-1,) float`` length of each move, point to point."""
        return np.linalg.norm(np.diff(self.points, axis=0), axis=1)

    @cached_property
    def directions(self) -> np.ndarray:
        """``(m-1, 3) float`` unit direction of each move (0 for a move of no length)."""
        steps = np.diff(self.points, axis=0)
        lengths = self.lengths_mm[:, None]
        return np.divide(steps, lengths, out=np.zeros_like(steps), where=lengths > 0)

    @cached_property
    def stretch_starts(self) -> np.ndarray:
        """``(m-1, 3) float`` where each straight stretch begins (a corner's exit)."""
        return self.points[:-1] + self.radii_mm[:-1, None] * self.directions

    @cached_property
    def stretch_ends(self) -> np.ndarray:
        """``(m-1, 3) float`` where each straight stretch ends (a corner's entry)."""
        return self.points[1:] - self.radii_mm[1:, None] * self.directions

    @cached_property
    def closest_mm(self) -> np.ndarray:
        """``(m,) float`` how near the TCP comes to each point (0 at a stop)."""
        turn = np.zeros(len(self.points))
        if len(self.points) > 2:
            turn[1:-1] = np.linalg.norm(self.directions[1:] - self.directions[:-1], axis=1)
        return self.radii_mm * turn / 4.0

    @property
    def duration_s(self) -> float:
        """Time from leaving the first point to the stop at the last one."""
        return float(self.arrival_s[-1])

    @cached_property
    def phases(self) -> dict[str, np.ndarray]:
        """Every phase of the motion in time order: when it starts, what it is, its polynomial.

        ``kind`` 0: a phase of straight stretch ``ref`` (distance along it
        ``p + v dt + a dt^2 / 2 + j dt^3 / 6``); 1: the corner at point
        ``ref``, lasting ``span``. One search over these finds any instant's
        piece and phase.
        """
        n = len(self.points) - 1
        durations = self.profiles.phase_s
        starts = self.knots_s[0:-1:2][:, None] + np.cumsum(durations, axis=1) - durations
        corner_k = np.arange(1, n)
        corner_start = self.knots_s[1:-1:2]
        corner_span = self.knots_s[2:-1:2] - corner_start
        start = np.concatenate([starts.ravel(), corner_start])
        # A phase that lasts no time holds no instant: left out, every instant has one phase.
        lasting = np.concatenate([durations.ravel(), corner_span]) > 0
        order = np.flatnonzero(lasting)[np.argsort(start[lasting], kind="stable")]
        zeros = np.zeros((len(corner_k), 4))
        return {
            "start": start[order],
            "kind": np.concatenate([np.zeros(starts.size, int),
                                    np.ones(len(corner_k), int)])[order],
            "ref": np.concatenate([np.repeat(np.arange(n), durations.shape[1]), corner_k])[order],
            "coef": np.vstack([self.profiles.start.reshape(-1, 4), zeros])[order],
            "span": np.concatenate([np.zeros(starts.size), corner_span])[order],
        }

    def position_at(self, times_s: np.ndarray) -> np.ndarray:
        """``(k, 3) float`` ideal TCP position at each of ``times_s`` ``(k,) float``.

        Before 0 s the TCP is at the first point, after the end at the last.
        """
        t = np.asarray(times_s, dtype=float)
        if not len(self.phases["start"]):  # nothing moves
            return np.repeat(self.points[:1], t.shape[0], axis=0)
        if len(t) > _CHUNK:  # a block at a time: the temporaries stay small
            out = np.empty((len(t), 3))
            for lo in range(0, len(t), _CHUNK):
                out[lo:lo + _CHUNK] = self.position_at(t[lo:lo + _CHUNK])
            return out
        clipped = np.clip(t, 0.0, self.knots_s[-1])
        return self.motion_in(self.phase_of(clipped), clipped, order=0)[0]

    def phase_of(self, times_s: np.ndarray, left: bool = False) -> np.ndarray:
        """``(k,) int``: the row of :attr:`phases` each instant is in.

        At the instant one phase ends and the next begins, the next one (the
        one ending there with ``left``); before 0 s the first, after the end
        the last.
        """
        starts = self.phases["start"]
        side = "left" if left else "right"
        found = np.searchsorted(starts, np.asarray(times_s, dtype=float), side=side) - 1
        return np.clip(found, 0, max(len(starts) - 1, 0))

    def motion_in(self, phase: np.ndarray, times_s: np.ndarray, order: int = 2) -> list:
        """Position, velocity and acceleration ``(k, 3)`` of each phase's own motion.

        ``phase`` ``(k,) int`` (rows of :attr:`phases`) and ``times_s`` ``(k,)``:
        the phase's polynomial (a stretch's along its direction, a corner's
        Bezier curve at a parameter linear in time) evaluated at each instant,
        continued beyond the phase's own interval when the instant is outside
        it (derivatives on either side of a phase change are each phase's
        own). Returns ``[position]`` for ``order`` 0, up to ``[position,
        velocity, acceleration]`` for 2; mm, mm/s, mm/s^2.
        """
        table = self.phases
        phase = np.asarray(phase, dtype=int)
        if order == 0:
            return [self._positions_in(phase, np.asarray(times_s, dtype=float))]
        dt = np.asarray(times_s, dtype=float) - table["start"][phase]
        p, v, a, jerk = (c[phase] for c in table["coef"].T)
        values = [p + dt * (v + dt * (0.5 * a + dt * (jerk / 6.0))),
                  v + dt * (a + dt * (0.5 * jerk)), a + dt * jerk][:order + 1]
        ref = table["ref"][phase]
        corner = np.flatnonzero(table["kind"][phase] == 1)
        stretch = ref.copy()
        stretch[corner] = 0  # a corner's rows are written below; any stretch index does here
        direction = self.directions[stretch]
        out = [self.stretch_starts[stretch] + values[0][:, None] * direction]
        out += [value[:, None] * direction for value in values[1:]]
        if corner.size:
            k = ref[corner]
            span = table["span"][phase[corner]]
            u = (dt[corner] / span)[:, None]
            entry, point, exit_ = self.stretch_ends[k - 1], self.points[k], self.stretch_starts[k]
            bezier = [self._corner_position(k, u),
                      (2 * (1 - u) * (point - entry) + 2 * u * (exit_ - point)) / span[:, None],
                      2 * (entry - 2 * point + exit_) / (span**2)[:, None]]
            for n in range(order + 1):
                out[n][corner] = bezier[n]
        return out

    @cached_property
    def _position_rows(self) -> np.ndarray:
        """``(phases, 12)``: what a position in each phase needs, gathered in one take.

        Start, ``p, v, a / 2, j / 6``, the stretch's start and direction (any
        stretch's for a corner), and 1 for a corner.
        """
        table = self.phases
        p, v, a, jerk = table["coef"].T
        stretch = np.where(table["kind"] == 1, 0, table["ref"])
        return np.column_stack([table["start"], p, v, 0.5 * a, jerk / 6.0,
                                self.stretch_starts[stretch], self.directions[stretch],
                                table["kind"] == 1])

    def _positions_in(self, phase: np.ndarray, times_s: np.ndarray) -> np.ndarray:
        """:meth:`motion_in`'s position (the same bits), from one gather of its rows."""
        rows = self._position_rows.take(phase, axis=0)
        dt = times_s - rows[:, 0]
        along = rows[:, 1] + dt * (rows[:, 2] + dt * (rows[:, 3] + dt * rows[:, 4]))
        out = rows[:, 5:8] + along[:, None] * rows[:, 8:11]
        corner = np.flatnonzero(rows[:, 11])
        if corner.size:
            k = self.phases["ref"][phase[corner]]
            span = self.phases["span"][phase[corner]]
            out[corner] = self._corner_position(k, (dt[corner] / span)[:, None])
        return out

    def _corner_position(self, k: np.ndarray, u: np.ndarray) -> np.ndarray:
        """``(c, 3)``: the corner paths at points ``k`` at parameters ``u`` ``(c, 1)``."""
        entry, point, exit_ = self.stretch_ends[k - 1], self.points[k], self.stretch_starts[k]
        return (1 - u) ** 2 * entry + 2 * (1 - u) * u * point + u**2 * exit_

    def move_fractions(self, phase: np.ndarray, times_s: np.ndarray) -> tuple[np.ndarray, ...]:
        """How far along its moves each instant is, for interpolating between the points.

        Returns ``(arriving, f_in, leaving, f_out)``, each ``(k,)``: on the
        straight stretch of move ``j`` (0-based: from point j to point j+1)
        ``arriving = j``, ``f_in`` the fraction of the move's length covered,
        ``leaving = -1`` and ``f_out = 0``; in the corner at point ``k``, the
        superposition of the two moves that the corner path is: ``arriving =
        k - 1`` at ``f_in = 1 - (r / L_in) (1 - u)^2`` (what the braking move
        has covered), ``leaving = k`` at ``f_out = (r / L_out) u^2`` (what the
        starting one has), ``u`` the corner's parameter. Evaluated in each
        given phase (continued beyond it as :meth:`motion_in`). A move of no
        length counts as covered.
        """
        table = self.phases
        phase = np.asarray(phase, dtype=int)
        dt = np.asarray(times_s, dtype=float) - table["start"][phase]
        p, v, a, jerk = (c[phase] for c in table["coef"].T)
        along = p + dt * (v + dt * (0.5 * a + dt * (jerk / 6.0)))
        ref = table["ref"][phase]
        is_corner = table["kind"][phase] == 1
        lengths = self.lengths_mm

        def share(distance, move):
            length = lengths[move]
            return np.divide(distance, length, out=np.ones_like(distance), where=length > 0)

        arriving = np.where(is_corner, ref - 1, ref)
        leaving = np.where(is_corner, ref, -1)
        f_in = share(self.radii_mm[arriving] + along, arriving)
        f_out = np.zeros(len(phase))
        if is_corner.any():
            c = np.flatnonzero(is_corner)
            k = ref[c]
            u = dt[c] / table["span"][phase[c]]
            r = self.radii_mm[k]
            f_in[c] = 1.0 - share(r * (1 - u) ** 2, k - 1)
            f_out[c] = share(r * u**2, k)
        return arriving, f_in, leaving, f_out

    def along(self, k: np.ndarray, positions: np.ndarray, approaching: np.ndarray) -> np.ndarray:
        """How far ``positions`` are from point ``k`` along the move arriving at it (leaving it).

        Approaching: ``(P_k - p) . d_k``, what is left of move k, d_k its
        direction; leaving: ``(p - P_k) . d_(k+1)``, how far move k+1 has
        gone. A sideways offset does not change it. Arrays of one length.
        """
        moves = np.where(approaching, k - 1, k)
        direction = self.directions[np.clip(moves, 0, len(self.directions) - 1)]
        gap = np.where(approaching[:, None], self.points[k] - positions, positions - self.points[k])
        return np.einsum("ij,ij->i", gap, direction)

    @cached_property
    def arrival_along_mm(self) -> np.ndarray:
        """``(m,) float`` :meth:`along` at each point's arrival (0 at a stop; both ways alike)."""
        k = np.arange(len(self.points))
        return self.along(k, self.position_at(self.arrival_s), k > 0)

    def crossing_s(self, k, level_mm, approaching) -> np.ndarray:
        """When the TCP is ``level_mm`` from point ``k`` along its move (:meth:`along`).

        ``k``, ``level_mm`` and ``approaching`` (bool) are arrays of one
        shape (or scalars). Approaching, the search runs from the start of
        the stretch arriving at k (1 <= k < m) to the arrival: a level beyond
        that is reached then, one below the arrival's gives the arrival.
        Leaving (0 <= k < m - 1), from the arrival to the end of the stretch
        leaving k. The measure is monotonic on each (it is the distance on a
        stretch, and on a corner path's half its derivative has one sign):
        bisection, to 2^-42 of the interval.
        """
        k = np.atleast_1d(np.asarray(k, dtype=int))
        level = np.broadcast_to(np.asarray(level_mm, dtype=float), k.shape)
        approaching = np.broadcast_to(np.asarray(approaching, dtype=bool), k.shape)
        lo = np.where(approaching, self.knots_s[np.maximum(2 * (k - 1), 0)], self.arrival_s[k])
        hi = np.where(approaching, self.arrival_s[k],
                      self.knots_s[np.minimum(2 * k + 1, len(self.knots_s) - 1)])
        # along() written out once: measure = (position - P_k) . axis.
        moves = np.clip(np.where(approaching, k - 1, k), 0, len(self.directions) - 1)
        axis = np.where(approaching[:, None], -1.0, 1.0) * self.directions[moves]
        offset = np.einsum("ij,ij->i", self.points[k], axis)
        for _ in range(_BISECTIONS):
            mid = 0.5 * (lo + hi)
            far = np.einsum("ij,ij->i", self.position_at(mid), axis) - offset > level
            # Approaching, the measure falls with time: far means not there yet.
            later = far == approaching
            lo, hi = np.where(later, mid, lo), np.where(later, hi, mid)
        return 0.5 * (lo + hi)

    def approach_s(self, k, level_mm) -> np.ndarray:
        """:meth:`crossing_s` on the way to point ``k`` (1 <= k < m)."""
        return self.crossing_s(k, level_mm, True)

    def leave_s(self, k, level_mm) -> np.ndarray:
        """:meth:`crossing_s` on the way from point ``k`` (0 <= k < m - 1)."""
        return self.crossing_s(k, level_mm, False)


def trajectory_through(names, points: np.ndarray, speed_mm_s: float,
                       acceleration_mm_s2: float, zone_mm: float = 0.0) -> IdealTrajectory:
    """Time the moves through ``points`` ``(m, 3) float`` (see the module docstring).

    Raises
    ------
    PlanFileError
        Fewer than one point, or a speed or acceleration that is not > 0, or
        a zone radius < 0.

    Examples
    --------
    >>> tr = trajectory_through(["a", "b"], np.array([[0.0, 0, 0], [1000, 0, 0]]), 500, 1000)
    >>> round(tr.duration_s, 6)  # 0.5 s up, 1.5 s at 500 mm/s, 0.5 s down
    2.5
    >>> square = np.array([[0.0, 0, 0], [400, 0, 0], [400, 400, 0]])
    >>> corner = trajectory_through("abc", square, 500, 2000, zone_mm=10)
    >>> corner.closest_mm.round(3).tolist()  # 10 * sqrt(2) / 4 from the corner
    [0.0, 3.536, 0.0]
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    if len(pts) == 0:
        raise PlanFileError("waypoints: the plan has no points")
    if not (np.isfinite(acceleration_mm_s2) and acceleration_mm_s2 > 0):
        raise PlanFileError(
            f"program.acceleration_mm_s2: must be > 0, got {acceleration_mm_s2!r}")
    if not (np.isfinite(speed_mm_s) and speed_mm_s > 0):
        raise PlanFileError(f"program.speed: must be > 0 mm/s, got {speed_mm_s!r}")
    if not (np.isfinite(zone_mm) and zone_mm >= 0):
        raise PlanFileError(f"program.zone: radius must be >= 0 mm, got {zone_mm!r}")
    v, a = float(speed_mm_s), float(acceleration_mm_s2)
    m = len(pts)
    lengths = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    steps = np.diff(pts, axis=0)
    directions = np.divide(steps, lengths[:, None], out=np.zeros_like(steps),
                           where=lengths[:, None] > 0)
    radii = np.zeros(m)
    cap = np.zeros(m)
    if m > 2 and zone_mm > 0:
        radii[1:-1] = np.minimum(zone_mm, 0.5 * np.minimum(lengths[:-1], lengths[1:]))
        turn = np.linalg.norm(directions[1:] - directions[:-1], axis=1)
        # The corner's acceleration u^2 |d_out - d_in| / (2 r) stays within a.
        with np.errstate(divide="ignore"):
            cap[1:-1] = np.where(turn > 0, np.sqrt(2.0 * a * radii[1:-1] / turn), v)
        cap = np.where(radii > 0, np.minimum(cap, v), 0.0)
    stretch = np.maximum(lengths - radii[:-1] - radii[1:], 0.0)
    corner_speed = _look_ahead(cap, stretch, a)
    profiles = stretch_profiles(stretch, corner_speed[:-1], corner_speed[1:], v, a)
    corner_s = np.divide(2.0 * radii, corner_speed, out=np.zeros(m), where=corner_speed > 0)
    durations = np.empty(max(2 * m - 3, 0))
    durations[0::2] = profiles.duration_s
    durations[1::2] = corner_s[1:-1]
    knots = np.concatenate([[0.0], np.cumsum(durations)])
    arrival = np.zeros(m)
    if m > 1:
        arrival[1:-1] = knots[1:-2:2] + corner_s[1:-1] / 2.0
        arrival[-1] = knots[-1]
    return IdealTrajectory(tuple(names), pts, arrival, v, a, float(zone_mm), radii,
                           corner_speed, knots, profiles)


def _look_ahead(cap: np.ndarray, stretch: np.ndarray, acceleration: float) -> np.ndarray:
    """Corner speeds within ``cap`` that the stretches between can reach from each other.

    Forward then backward: the speed at corner k is at most what
    accelerating from corner k-1 (braking to corner k+1) over the stretch
    between gives. A hair below the exact bound, so that every profile's
    rounding stays inside its stretch.
    """
    speed = cap.astype(float).copy()
    shrink = 1.0 - 1e-12
    for k in range(1, len(speed)):
        speed[k] = min(speed[k], math.sqrt(speed[k - 1] ** 2 + 2 * acceleration * stretch[k - 1])
                       * shrink)
    for k in range(len(speed) - 2, -1, -1):
        speed[k] = min(speed[k], math.sqrt(speed[k + 1] ** 2 + 2 * acceleration * stretch[k])
                       * shrink)
    return speed


def ideal_trajectory(plan: Plan) -> IdealTrajectory:
    """The timed ideal trajectory of ``plan`` (its waypoints and program settings).

    Raises
    ------
    PlanFileError
        The plan has fewer than two waypoints (nothing moves), or its speed,
        acceleration or zone cannot be simulated (see
        :func:`robtest.scene.program.speed_mm_s` and :func:`~robtest.scene.program.zone_radius_mm`).
    """
    if len(plan.waypoints) < 2:
        raise PlanFileError(
            f"waypoints: the plan has {len(plan.waypoints)} point(s) and no move "
            f"(status {plan.status})"
        )
    return trajectory_through(
        [w.name for w in plan.waypoints],
        np.array([w.at for w in plan.waypoints], dtype=float),
        speed_mm_s(plan.program.speed, PlanFileError),
        plan.program.acceleration_mm_s2,
        zone_radius_mm(plan.program.zone, PlanFileError),
    )
