"""Forward and inverse kinematics of a catalog arm, every solution in a stable slot.

Contract: poses are ``(n, 4, 4) float`` homogeneous matrices in mm; joints
are ``(n, 6) float`` controller axis angles in degrees. Inverse kinematics
returns ``(m, 8, 6)``: all solutions of every target, one per branch slot,
NaN rows where a branch does not exist. Limits are never applied here.

Slots follow py-opw-kinematics' ``Robot.reach`` (``4 * wrist + 2 * shoulder +
elbow``): ``shoulder`` 1 when the wrist centre is behind axis 1, ``elbow``
1 when the wrist centre is behind the lower arm (the elbow below the line
shoulder-wrist for a front configuration), ``wrist`` 1 when the OPW axis-5
angle is negative. Along a move that stays away from the shoulder, elbow
and wrist singularities a continuous joint path keeps its slot, since each
of the three signs can only change through its singularity.

- OPW arms: py-opw-kinematics (closed form, Rust). Its flange frame is
  ROS-Industrial's ``tool0`` (ABB's ``tool0`` for the ABB arms).
- DH arms (UR5e): py-ikgeo-kinematics (IK-Geo, closed-form subproblems for
  UR's three parallel axes), the same authors and interface as
  py-opw-kinematics; its solutions come unordered, so this module puts each
  into its slot by the same three signs (UR's: the wrist point in front of
  or behind axis 1 in the arm's plane, the sign of ``sin q3`` and of
  ``sin q5``). The flange is UR's DH frame 6 (the controller's flange).

Frames: the scene frame -> arm base (``base``) -> flange (the solver) ->
TCP (``tool``), so ``tcp = base @ flange @ tool``.

ABB confdata ``[cf1, cf4, cf6, cfx]``: ``cfN = floor(qN / 90 deg)``, the
quadrant of axis N (negative below 0, winding included); ``cfx`` indexes
ABB's table (RAPID reference, ``confdata``): ``4 * behind axis 1 + 2 *
behind lower arm + (axis 5 < 0)``, where "behind axis 1" is the wrist centre
on the negative x side of the frame turned by axis 1 and "behind the lower
arm" the wrist centre on the back side of the line through axes 2 and 3.
:func:`abb_cfx` computes it from these geometric definitions, not from the
slot; the tests check that the two agree (``cfx`` is the slot with its bits
reordered).
"""

from __future__ import annotations

import numpy as np

from ..errors import ArmError
from .model import JOINTS, Arm, ArmSetup, Frame

__all__ = [
    "BRANCHES",
    "BRANCH_LABELS",
    "ArmKinematics",
    "pose_matrices",
    "poses_from_matrices",
    "branch_bits",
    "abb_confdata",
    "wrap_deg",
]

#: Branch slots of every arm.
BRANCHES = 8


def branch_bits(slot) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(wrist, shoulder, elbow)`` bits of slot numbers (``slot = 4 wrist + 2 shoulder + elbow``)."""
    slot = np.asarray(slot)
    return slot // 4 % 2, slot // 2 % 2, slot % 2


def _label(slot: int) -> str:
    wrist, shoulder, elbow = (int(v) for v in branch_bits(slot))
    return f"{('front', 'back')[shoulder]} {('up', 'down')[elbow]} {('noflip', 'flip')[wrist]}"


#: A readable name of each slot: shoulder (front/back), elbow (up/down), wrist (noflip/flip).
#: "up" is the elbow on the side of the OPW zero pose (wrist centre in front of the lower arm);
#: "flip" the negative OPW axis-5 angle. Vendors' own names (KUKA Status, FANUC 'N U T') are the
#: emitters' to map; see docs/arms.md.
BRANCH_LABELS = tuple(_label(s) for s in range(BRANCHES))


def wrap_deg(angle):
    """``angle`` wrapped into ``(-180, 180]`` degrees."""
    return 180.0 - np.mod(180.0 - np.asarray(angle, dtype=float), 360.0)


def pose_matrices(at, orientation) -> np.ndarray:
    """Homogeneous matrices from positions and quaternions.

    Parameters
    ----------
    at : (n, 3) float
        Positions, mm.
    orientation : (n, 4) float
        Quaternions ``(w, x, y, z)`` (normalised here).

    Returns
    -------
    (n, 4, 4) float

    Examples
    --------
    >>> m = pose_matrices([[1, 2, 3]], [[0, 1, 0, 0]])
    >>> m[0, :3, 3].tolist(), float(m[0, 2, 2])
    ([1.0, 2.0, 3.0], -1.0)
    """
    at = np.atleast_2d(np.asarray(at, dtype=float))
    q = np.atleast_2d(np.asarray(orientation, dtype=float))
    from scipy.spatial.transform import Rotation  # scipy.spatial takes 0.4 s: a scene without an arm skips it

    out = np.zeros((len(at), 4, 4))
    out[:, :3, :3] = Rotation.from_quat(q, scalar_first=True).as_matrix()
    out[:, :3, 3] = at
    out[:, 3, 3] = 1.0
    return out


def poses_from_matrices(matrices) -> tuple[np.ndarray, np.ndarray]:
    """``(at (n, 3), orientation (n, 4))`` of homogeneous matrices, quaternions ``w >= 0``."""
    from scipy.spatial.transform import Rotation

    m = np.asarray(matrices, dtype=float).reshape(-1, 4, 4)
    q = Rotation.from_matrix(m[:, :3, :3]).as_quat(scalar_first=True, canonical=True)
    return m[:, :3, 3].copy(), q


#: Batches from this size are solved on every core (the solver builds its thread pool per call).
PARALLEL_FROM = 20000


#: Joint limits no angle is inside, given to py-opw-kinematics' ``reach``: it computes each
#: branch's Jacobian conditioning (an SVD) only for branches inside the limits it is given, and
#: robtest reads only the joints, which limits never change. IK 4.5 times faster.
_NO_BRANCH_INSIDE = np.array([[1.0, -1.0]] * JOINTS)


def _threads(n: int) -> int:
    return 0 if n >= PARALLEL_FROM else 1


def _inverse(t: np.ndarray) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = t[:3, :3].T
    out[:3, 3] = -t[:3, :3].T @ t[:3, 3]
    return out


class ArmKinematics:
    """FK and all-branch IK of one arm placed by ``base`` with ``tool``.

    Parameters
    ----------
    arm : Arm
    base : Frame, optional
        The arm's base frame in the scene frame (identity by default).
    tool : Frame, optional
        The TCP in the flange frame (the flange by default).

    Examples
    --------
    >>> from robtest.arm.catalog import arm_by_name
    >>> kin = ArmKinematics(arm_by_name("abb_irb2400"))
    >>> home = kin.tcp(np.zeros((1, 6)))
    >>> np.round(home[0, :3, 3], 6).tolist()   # ABB's tool0 at the zero pose
    [940.0, 0.0, 1455.0]
    >>> solutions = kin.solve(home)
    >>> solutions.shape, int(np.sum(~np.isnan(solutions[0, :, 0])))
    ((1, 8, 6), 8)
    """

    def __init__(self, arm: Arm, base: Frame | None = None, tool: Frame | None = None):
        self.arm = arm
        self.base = np.eye(4) if base is None else base.matrix
        self.tool = np.eye(4) if tool is None else tool.matrix
        self.base_inverse = _inverse(self.base)
        self._tool_inv = _inverse(self.tool)
        if arm.opw is not None:
            from py_opw_kinematics import KinematicModel as OpwModel  # imports scipy.spatial: only with an arm
            from py_opw_kinematics import Robot as OpwRobot

            p = arm.opw
            model = OpwModel(
                a1=p.a1, a2=p.a2, b=p.b, c1=p.c1, c2=p.c2, c3=p.c3, c4=p.c4,
                offsets=tuple(float(v) for v in arm.offsets_deg),
                flip_axes=tuple(bool(s < 0) for s in arm.sign_corrections),
            )
            self._robot = OpwRobot(model, degrees=True)
            self._solve = self._solve_opw
        else:
            self._robot, self._dh_flange = _ikgeo_robot(arm)
            self._solve = self._solve_dh

    @classmethod
    def of(cls, setup: ArmSetup) -> "ArmKinematics":
        """The kinematics of an arm as a scene places it."""
        return cls(setup.arm, setup.base, setup.tool)

    # --- forward ---------------------------------------------------------------------------

    def flange(self, joints) -> np.ndarray:
        """``(n, 4, 4)`` flange poses in the arm's base frame of ``(n, 6)`` joints (deg)."""
        q = np.ascontiguousarray(np.atleast_2d(joints), dtype=float)
        raw = self._robot.batch_forward(q).as_matrix().reshape(-1, 4, 4)
        if self.arm.dh is not None:
            raw = raw @ self._dh_flange
        return raw

    def tcp(self, joints) -> np.ndarray:
        """``(n, 4, 4)`` TCP poses in the scene frame of ``(n, 6)`` joints (deg)."""
        return self.base @ self.flange(joints) @ self.tool

    def flange_from_tcp(self, tcp) -> np.ndarray:
        """Flange poses in the arm's base frame of TCP poses ``(n, 4, 4)`` in the scene frame."""
        return self.base_inverse @ np.asarray(tcp, dtype=float) @ self._tool_inv

    # --- inverse ---------------------------------------------------------------------------

    def solve(self, tcp) -> np.ndarray:
        """Every IK solution of TCP poses ``(m, 4, 4)`` in the scene frame: ``(m, 8, 6)`` deg, NaN where none."""
        return self.solve_flange(self.flange_from_tcp(tcp))

    def solve_flange(self, flange, threads: int | None = None) -> np.ndarray:
        """Every IK solution of flange poses ``(m, 4, 4)`` in the arm's base frame: ``(m, 8, 6)`` deg.

        ``threads``: the solver's worker threads (0: one per core; None: every
        core for large batches, one for small ones).
        """
        flange = np.asarray(flange, dtype=float).reshape(-1, 4, 4)
        if len(flange) == 0:
            return np.zeros((0, BRANCHES, JOINTS))
        return self._solve(flange, _threads(len(flange)) if threads is None else threads)

    def _solve_opw(self, flange: np.ndarray, threads: int) -> np.ndarray:
        from scipy.spatial.transform import RigidTransform

        reach = self._robot.reach(RigidTransform.from_matrix(flange), joint_limits=_NO_BRANCH_INSIDE,
                                  threads=threads)
        return np.asarray(reach.joints, dtype=float)

    def _solve_dh(self, flange: np.ndarray, threads: int) -> np.ndarray:
        from scipy.spatial.transform import RigidTransform

        solver_flange = RigidTransform.from_matrix(flange @ _inverse(self._dh_flange))
        reach = self._robot.reach(solver_flange, threads=threads)
        return _slot_ur(self.arm, flange, np.asarray(reach.joints, dtype=float))

    # --- configurations --------------------------------------------------------------------

    def wrist_centres(self, flange) -> np.ndarray:
        """``(n, 3)`` wrist centres (OPW: flange - c4 along its z) of flange poses in the base frame."""
        flange = np.asarray(flange, dtype=float).reshape(-1, 4, 4)
        if self.arm.opw is None:
            raise ArmError("a DH arm has no wrist centre (its wrist axes do not meet)")
        return flange[:, :3, 3] - self.arm.opw.c4 * flange[:, :3, 2]

    def slots(self, joints) -> np.ndarray:
        """``(n,) int`` branch slot of each joint vector ``(n, 6)``, from the geometry of its pose."""
        q = np.atleast_2d(np.asarray(joints, dtype=float))
        behind_axis1, behind_lower_arm, negative5 = self._signs(q)
        return 4 * negative5 + 2 * behind_axis1 + behind_lower_arm

    def _signs(self, q: np.ndarray):
        arm = self.arm
        if arm.opw is None:
            flange = self.flange(q)
            return _ur_signs(arm, flange, q)
        raw = np.radians(arm.sign_corrections * q - arm.offsets_deg)
        p = arm.opw
        t1, t2 = raw[:, 0], raw[:, 1]
        x1 = np.stack([np.cos(t1), np.sin(t1), np.zeros_like(t1)], axis=1)
        centre = self.wrist_centres(self.flange(q))
        j2 = p.a1 * x1 + np.array([0.0, 0.0, p.c1])
        # the lower arm's forward normal in the arm plane (x1 at the zero pose)
        normal = np.cos(t2)[:, None] * x1 - np.sin(t2)[:, None] * np.array([0.0, 0.0, 1.0])
        behind_axis1 = (np.sum(centre * x1, axis=1) < 0).astype(int)
        behind_lower_arm = (np.sum((centre - j2) * normal, axis=1) < 0).astype(int)
        negative5 = (np.sin(raw[:, 4]) < 0).astype(int)
        return behind_axis1, behind_lower_arm, negative5

    def confdata(self, joints) -> np.ndarray:
        """ABB confdata ``(n, 4) int`` ``[cf1, cf4, cf6, cfx]`` of joints ``(n, 6)`` deg (winding included)."""
        q = np.atleast_2d(np.asarray(joints, dtype=float))
        behind_axis1, behind_lower_arm, _ = self._signs(q)
        # ABB's table names the controller's axis-5 angle (the OPW angle for ABB arms)
        return abb_confdata(q, behind_axis1, behind_lower_arm, (q[:, 4] < 0).astype(int))


def abb_confdata(joints, behind_axis1, behind_lower_arm, negative5) -> np.ndarray:
    """``[cf1, cf4, cf6, cfx]`` from joints ``(n, 6)`` deg and the three configuration signs ``(n,)``.

    Examples
    --------
    >>> abb_confdata([[100, 0, 0, -10, 30, 370]], [0], [1], [0]).tolist()
    [[1, -1, 4, 2]]
    """
    q = np.atleast_2d(np.asarray(joints, dtype=float))
    quadrants = np.floor(q[:, [0, 3, 5]] / 90.0).astype(int)
    cfx = 4 * np.asarray(behind_axis1) + 2 * np.asarray(behind_lower_arm) + np.asarray(negative5)
    return np.column_stack([quadrants, cfx]).astype(int)


# --- DH arms (UR) ------------------------------------------------------------------------------


def _dh_frames(arm: Arm, joints_deg: np.ndarray) -> list[np.ndarray]:
    """Standard DH frames 0..6, ``(n, 4, 4)`` each, of joints ``(n, 6)`` deg."""
    q = np.radians(np.atleast_2d(joints_deg))
    n = len(q)
    frame = np.broadcast_to(np.eye(4), (n, 4, 4)).copy()
    frames = [frame]
    alpha = np.radians(arm.dh.alpha_deg)
    for i in range(JOINTS):
        ct, st = np.cos(q[:, i]), np.sin(q[:, i])
        ca, sa = np.cos(alpha[i]), np.sin(alpha[i])
        link = np.zeros((n, 4, 4))
        link[:, 0] = np.stack([ct, -st * ca, st * sa, arm.dh.a[i] * ct], axis=1)
        link[:, 1] = np.stack([st, ct * ca, -ct * sa, arm.dh.a[i] * st], axis=1)
        link[:, 2, 1:] = [sa, ca, arm.dh.d[i]]
        link[:, 3, 3] = 1.0
        frame = frame @ link
        frames.append(frame)
    return frames


def _ikgeo_robot(arm: Arm):
    """An IK-Geo robot of a DH arm, and the DH flange in the solver's flange frame."""
    from py_ikgeo_kinematics import KinematicModel as GeoModel
    from py_ikgeo_kinematics import Robot as GeoRobot

    frames = [f[0] for f in _dh_frames(arm, np.zeros((1, JOINTS)))]
    axes = np.stack([frames[i][:3, 2] for i in range(JOINTS)], axis=1)
    origins = [frames[i][:3, 3] for i in range(JOINTS + 1)]
    offsets = np.stack([origins[0]] + [origins[i] - origins[i - 1] for i in range(1, JOINTS + 1)], axis=1)
    robot = GeoRobot(GeoModel(axes, offsets), degrees=True)
    dh_flange = np.eye(4)
    dh_flange[:3, :3] = frames[JOINTS][:3, :3]  # the solver's flange keeps the base orientation at zero
    return robot, dh_flange


def _ur_signs(arm: Arm, flange: np.ndarray, q: np.ndarray):
    # the wrist point (UR's frame-5 origin) along the arm's reach direction after axis 1
    wrist_point = flange[:, :3, 3] - arm.dh.d[5] * flange[:, :3, 2]
    t1 = np.radians(q[:, 0])
    reach = wrist_point[:, 0] * np.cos(t1) + wrist_point[:, 1] * np.sin(t1)
    behind_axis1 = (reach > 0).astype(int)  # UR's links point along -x of frame 1
    behind_lower_arm = (np.sin(np.radians(q[:, 2])) < 0).astype(int)
    negative5 = (np.sin(np.radians(q[:, 4])) < 0).astype(int)
    return behind_axis1, behind_lower_arm, negative5


def _slot_ur(arm: Arm, flange: np.ndarray, found: np.ndarray) -> np.ndarray:
    """The solver's unordered solutions ``(m, 16, 6)`` placed in their slots ``(m, 8, 6)``."""
    m = len(flange)
    out = np.full((m, BRANCHES, JOINTS), np.nan)
    valid = ~np.isnan(found[:, :, 0])
    rows, cols = np.nonzero(valid)
    if len(rows) == 0:
        return out
    q = wrap_deg(found[rows, cols])
    behind_axis1, behind_lower_arm, negative5 = _ur_signs(arm, flange[rows], q)
    slot = 4 * negative5 + 2 * behind_axis1 + behind_lower_arm
    # the solver may return one root twice; keep the first of each slot
    order = np.lexsort((cols, slot, rows))
    rows, slot, q = rows[order], slot[order], q[order]
    first = np.ones(len(rows), dtype=bool)
    first[1:] = (rows[1:] != rows[:-1]) | (slot[1:] != slot[:-1])
    out[rows[first], slot[first]] = q[first]
    return out
