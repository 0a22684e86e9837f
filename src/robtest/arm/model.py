"""The arm model: frozen dataclasses in internal units.

Contract: lengths in millimetres, joint angles in degrees (the controller's
axis angles), joint speeds in degrees per second, quaternions scalar first
``(w, x, y, z)``. An :class:`Arm` is either OPW (an ortho-parallel arm with a
spherical wrist, Brandstoetter, Angerer and Hofbaur 2014: ``opw`` set) or DH
(standard Denavit-Hartenberg, ``dh`` set, for arms such as the UR5e whose wrist
axes do not meet). Its joint convention is the one of the parameter set:
``opw_angle[i] = sign_corrections[i] * joint[i] - offsets[i]``.

:class:`ArmSetup` is an arm placed in a scene: the base frame in the scene
frame, the tool (TCP) in the flange frame and the singularity margins.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["OpwParameters", "DhParameters", "Arm", "Margins", "Frame", "ArmSetup", "ArmCost", "JOINTS",
           "ARM_COST_KINDS"]

#: Every arm here has six joints.
JOINTS = 6


@dataclass(frozen=True)
class OpwParameters:
    """The seven OPW lengths in mm (``b`` is the lateral shoulder offset)."""

    a1: float
    a2: float
    b: float
    c1: float
    c2: float
    c3: float
    c4: float


@dataclass(frozen=True)
class DhParameters:
    """Standard DH: ``T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``; ``a``, ``d`` mm, ``alpha`` deg."""

    a: tuple[float, ...]
    d: tuple[float, ...]
    alpha_deg: tuple[float, ...]


@dataclass(frozen=True, eq=False)
class Arm:
    """One arm: kinematics, joint limits, speeds and where the numbers come from.

    ``lower_deg``/``upper_deg`` ``(6,) float`` are the joint limits,
    ``max_speed_dps`` ``(6,) float`` the joint speed limits, ``max_accel_dps2``
    ``(6,) float`` or None when the source does not state them. ``source``
    keeps the catalog's provenance (repository, path, how it was checked) as
    plain data; ``notes`` holds the catalog's remarks (FANUC J2/J3 coupling,
    frame notes) by key.
    """

    name: str
    vendor: str
    model: str
    opw: OpwParameters | None
    dh: DhParameters | None
    offsets_deg: np.ndarray
    sign_corrections: np.ndarray
    lower_deg: np.ndarray
    upper_deg: np.ndarray
    max_speed_dps: np.ndarray
    max_accel_dps2: np.ndarray | None = None
    joint_names: tuple[str, ...] = ()
    fixed_frames: dict = field(default_factory=dict)
    notes: dict = field(default_factory=dict)
    source: dict = field(default_factory=dict)

    @property
    def kind(self) -> str:
        """``"opw"`` or ``"dh"``."""
        return "opw" if self.opw is not None else "dh"

    @property
    def limits_deg(self) -> np.ndarray:
        """``(6, 2) float``: lower and upper limit of each joint."""
        return np.stack([self.lower_deg, self.upper_deg], axis=1)

    @property
    def reach_mm(self) -> float:
        """A bound on the distance from the base origin to the flange (for scene checks)."""
        if self.opw is not None:
            p = self.opw
            k = float(np.hypot(p.a2, p.c3))
            return float(np.hypot(abs(p.a1) + p.c2 + k + p.c4, abs(p.b)) + abs(p.c1))
        return float(sum(abs(v) for v in self.dh.a) + sum(abs(v) for v in self.dh.d))


@dataclass(frozen=True)
class Margins:
    """How far every move keeps from limits and singularities (the scene's ``kinematics:``).

    ``joint_deg`` from every joint limit; ``wrist_deg``: axis 5 at least this
    far from 0 (and from +-180); ``shoulder_mm``: the wrist centre at least
    this far from the axis-1 line; ``elbow_deg``: the elbow at least this far
    from stretched (and from folded).
    """

    joint_deg: float = 1.0
    wrist_deg: float = 5.0
    shoulder_mm: float = 50.0
    elbow_deg: float = 5.0


@dataclass(frozen=True, eq=False)
class Frame:
    """A rigid frame: ``at`` ``(3,) float`` mm and ``orientation`` ``(w, x, y, z)``."""

    at: np.ndarray = field(default_factory=lambda: np.zeros(3))
    orientation: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)

    @property
    def matrix(self) -> np.ndarray:
        """``(4, 4) float`` homogeneous transform (child frame in the parent)."""
        from scipy.spatial.transform import Rotation  # scipy.spatial takes 0.4 s: a scene without an arm skips it

        out = np.eye(4)
        out[:3, :3] = Rotation.from_quat(self.orientation, scalar_first=True).as_matrix()
        out[:3, 3] = self.at
        return out


@dataclass(frozen=True, eq=False)
class ArmSetup:
    """An arm in a scene: ``base`` in the scene frame, ``tool`` (TCP) in the flange frame.

    ``slow_down``: a move whose joints would exceed their speed limits at the
    programmed speed is slowed down (the controller's speed reduction; it
    takes longer) instead of blocked with ``joint N speed`` (the scene's
    ``kinematics.joint_speed: slow``; ``block`` by default).
    """

    arm: Arm
    base: Frame = field(default_factory=Frame)
    tool: Frame = field(default_factory=Frame)
    margins: Margins = field(default_factory=Margins)
    slow_down: bool = False


#: The costs an arm gives each move (the scene's ``cost: joint_travel`` and ``cost: time``).
ARM_COST_KINDS = ("joint_travel", "time")


@dataclass(frozen=True)
class ArmCost:
    """A cost of each node-to-node move computed from the arm's joint path.

    ``kind`` one of :data:`ARM_COST_KINDS`; ``weights`` ``(6,)`` the weight of
    each joint's travel (``joint_travel``: cost = sum of ``weights[k] *``
    the total variation of joint k along the move, in degrees).
    """

    kind: str
    weights: tuple[float, ...] = (1.0,) * JOINTS
