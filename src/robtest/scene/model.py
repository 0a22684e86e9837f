"""The scene: frozen dataclasses, already validated, in internal units.

Contract: lengths in millimetres, times in seconds, quaternions scalar first
``(w, x, y, z)`` and of unit norm, positions as ``(3,) float`` arrays in the
robot's base frame. Nothing here refers to YAML or files; :mod:`.load` builds
these from a scene file and rejects anything that would break them. The
workspace's and the zones' shapes are those of :mod:`robtest.shapes`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..arm.model import ArmCost, ArmSetup
from ..collide.links import LinkSpec
from ..shapes import Shape

__all__ = [
    "Zone",
    "Point",
    "SearchSpec",
    "ProgramSpec",
    "CheckSpec",
    "SuiteSpec",
    "Scene",
    "FrameSpec",
    "Payload",
    "MoveSetting",
    "DEFAULT_ORIENTATION",
]

#: Tool pointing straight down (180 degrees about x), the RAPID default.
DEFAULT_ORIENTATION = (0.0, 1.0, 0.0, 0.0)


@dataclass(frozen=True, eq=False)
class Zone:
    """A forbidden region: no move may cross it or come within clearance."""

    name: str
    shape: Shape


@dataclass(frozen=True, eq=False)
class Point:
    """A named target: ``at`` ``(3,) float`` mm, ``orientation`` (w, x, y, z) or None.

    ``config`` is the arm configuration the target wants, as ABB's confdata
    ``(cf1, cf4, cf6, cfx)`` (a RAPID module's robtarget gives it), or None:
    any configuration. The arm graph keeps, of the point's nodes, those with
    that confdata (:func:`robtest.arm.configurations.wanted_nodes`).
    """

    name: str
    at: np.ndarray
    orientation: tuple[float, float, float, float] | None = None
    config: tuple[int, int, int, int] | None = None


@dataclass(frozen=True)
class SearchSpec:
    """What to search for (the paper's C_max, N_p and N_t).

    ``start``/``end`` are point names or None; ``max_visits`` >= 1 (1 means a
    loop-free path); ``time_limit_s`` > 0.
    """

    start: str | None = None
    end: str | None = None
    min_cost: float = 0.0
    max_visits: int = 1
    time_limit_s: float = 10.0


@dataclass(frozen=True)
class FrameSpec:
    """A frame given in a scene: ``at`` ``(x, y, z)`` mm and ``orientation`` ``(w, x, y, z)`` unit."""

    at: tuple[float, float, float] = (0.0, 0.0, 0.0)
    orientation: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)

    @property
    def is_identity(self) -> bool:
        return self.at == (0.0, 0.0, 0.0) and self.orientation == (1.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Payload:
    """What the tool carries: ``mass_kg`` > 0 and its centre of gravity ``cog_mm`` in the flange frame."""

    mass_kg: float
    cog_mm: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class MoveSetting:
    """Speed and zone of the moves arriving at point ``to`` (from ``from_`` only, when given).

    ``speed``/``zone`` as :class:`ProgramSpec`'s, None to keep the default.
    """

    to: str
    from_: str | None = None
    speed: str | float | None = None
    zone: str | None = None


@dataclass(frozen=True)
class ProgramSpec:
    """How a trajectory becomes a robot program.

    ``speed`` is a RAPID speeddata name (``v5`` ... ``v7000``, ``vmax``) or a
    number in mm/s; ``zone`` a zonedata name (``fine``, ``z0`` ... ``z200``):
    the defaults of every move, which ``moves`` overrides move by move (see
    :func:`robtest.scene.program.move_settings`); ``orientation`` the tool
    orientation for points that have none; ``acceleration_mm_s2`` the TCP
    acceleration used by the simulator and written into programs.
    ``tool``/``wobj`` name the tool and the work object; ``tool_frame`` is
    the TCP in the flange frame when the scene gives it in ``program.tool``
    (a scene with an arm gives it in ``tool:`` instead), ``wobj_frame`` the
    work object's frame in the scene frame (a ``wobj`` given by name alone is
    the scene frame itself). ``payload`` the tool's load, or None.
    """

    module: str = "robtest_trajectory"
    speed: str | float = "v1000"
    zone: str = "fine"
    tool: str = "tool0"
    wobj: str | None = None
    orientation: tuple[float, float, float, float] = DEFAULT_ORIENTATION
    acceleration_mm_s2: float = 2000.0
    tool_frame: FrameSpec | None = None
    wobj_frame: FrameSpec | None = None
    payload: Payload | None = None
    moves: tuple[MoveSetting, ...] = ()


@dataclass(frozen=True)
class CheckSpec:
    """Thresholds an execution is judged against (None: not judged on it)."""

    max_deviation_mm: float | None = None
    max_delay_s: float | None = None


@dataclass(frozen=True)
class SuiteSpec:
    """What a test suite covers (``robtest suite``, the scene's ``suite`` section).

    ``trajectories`` K, or None with ``until_covered`` (the share of the
    reachable items to cover, in (0, 1]) for as many as it takes; both None:
    the default K. ``cover`` the coverage kind (a name of
    :data:`robtest.suite.coverage.COVERAGES`); ``near_mm`` how close a move
    passes to a zone to count for ``cover: zones``; ``min_quality`` each
    trajectory's least cost as a share of the best single trajectory's
    (None: the default of the mode); ``time_limit_s`` the suite's time
    contract (None: the ``search`` section's).
    """

    trajectories: int | None = None
    until_covered: float | None = None
    cover: str = "moves"
    near_mm: float = 100.0
    min_quality: float | None = None
    time_limit_s: float | None = None


@dataclass(frozen=True, eq=False)
class Scene:
    """A whole scene, validated.

    ``cost`` is ``(n, n) float`` in the order of ``points``: the cost of the
    move i -> j, NaN where the cost gives no arc (the diagonal is NaN).
    ``cost_kind`` is ``"distance"``, ``"table"``, ``"matrix"``, or one of the
    arm's costs ``"joint_travel"`` and ``"time"``: then ``arm_cost`` says how
    the arm gives each node-to-node move its cost when the graph is built, and
    ``cost`` is 0 for every move (the points' cost rules no move out).
    ``source`` is the file it was read from, or None; ``lines`` the 1-based
    line of each value's path in it (empty without a file), for checks
    made after loading to say where (``robtest.plan.check_request``).
    ``arm`` the arm the scene names (its base, tool and margins), or None for
    the plain TCP model; ``arm_links`` the scene's adjustments of the arm's
    link capsules (None: the defaults). ``warnings`` are located like problems:
    what was read but left out (targets of a RAPID module that have no value).
    """

    name: str
    workspace: Shape
    zones: tuple[Zone, ...]
    clearance: float
    points: tuple[Point, ...]
    cost: np.ndarray
    cost_kind: str = "distance"
    search: SearchSpec = field(default_factory=SearchSpec)
    program: ProgramSpec = field(default_factory=ProgramSpec)
    check: CheckSpec = field(default_factory=CheckSpec)
    suite: SuiteSpec = field(default_factory=SuiteSpec)
    source: str | None = None
    arm: ArmSetup | None = None
    arm_cost: ArmCost | None = None
    arm_links: LinkSpec | None = None
    lines: dict = field(default_factory=dict, repr=False)
    warnings: tuple[str, ...] = ()

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.points)

    @property
    def positions(self) -> np.ndarray:
        """``(n, 3) float`` positions in the order of ``points``."""
        if not self.points:
            return np.zeros((0, 3))
        return np.stack([p.at for p in self.points])

    @property
    def symmetric_cost(self) -> bool:
        """True when the move i -> j costs what j -> i does (and both exist or not)."""
        c = self.cost
        return bool(np.array_equal(c, c.T, equal_nan=True))
