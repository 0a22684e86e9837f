"""The arm's links as capsules: which segments, how thick, where they are for given joints.

Contract: an OPW arm (``b = 0``) is six links, each one or more capsules
(segments swept by a ball), from its OPW lengths (docs/arms.md):

======== ================================================= ===================
link     segment(s), in the arm's base frame                moved by joints
======== ================================================= ===================
base     axis 1 from the floor (0, 0, 0) to the shoulder    none (it is fixed)
         height (0, 0, c1)
shoulder (0, 0, c1) to axis 2's point O2 (a1 out along the  1
         arm's plane)
upper_arm O2 to axis 3's point O3 (c2 along the upper arm)  1, 2
forearm  O3 to E (the elbow offset a2, across) and E to the 1-3
         wrist centre C (c3 along axis 4)
wrist    C to the flange F (c4 along axis 6)                1-5
tool     F to the TCP (the scene's ``tool:`` offset), when  1-6
         it is not at the flange
======== ================================================= ===================

Radii (:func:`default_radii`) are rough envelopes from the lengths, not a
vendor's CAD: base ``0.35 c1``, shoulder and upper arm ``0.15 c2``, forearm
``0.12 c3``, wrist ``0.75 c4``, rounded to 5 mm, and the tool 20 mm. A scene
overrides any of them (``arm_links: {forearm: {radius: 80}}``) or leaves a
link out (``{enabled: false}``), as :class:`LinkSpec` holds.

For the guarantee along a move (:mod:`.sweep`), :class:`LinkModel` keeps, for
each segment and joint ``j``, a bound ``reach[j, k]`` of the distance of the
segment's points from joint ``j``'s axis that holds in every configuration
(the chain of fixed lengths from a point of the axis: a point at distance r
from the axis of a joint turning at ``w`` moves at ``r w``), 0 for the joints
that do not move it; and for the segments fixed to the flange (wrist and
tool) the farthest distance of their points from the TCP, whose motion is
known exactly (linear at the move's length per unit t, turning at its rate).

Pairs of links checked against each other (:attr:`LinkModel.self_pairs`):
every pair that is not adjacent in the chain, except the pairs that touch
in the arm's zero pose (their capsules overlap by construction, as the
upper arm's with the base's at the shoulder, or the tool's with the
forearm's at the wrist), as MoveIt's setup assistant leaves out the pairs in
contact at the default pose.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..arm.kinematics import ArmKinematics
from ..arm.model import Arm, ArmSetup
from ..errors import ArmError
from ..geometry.segments import segment_segment_sq_distance

__all__ = [
    "LINKS",
    "TOOL_RADIUS_MM",
    "LinkSpec",
    "LinkModel",
    "default_radii",
    "link_model",
    "link_segments",
]

#: The links in chain order.
LINKS = ("base", "shoulder", "upper_arm", "forearm", "wrist", "tool")

#: The tool's capsule radius when the scene gives none, mm.
TOOL_RADIUS_MM = 20.0

#: Fractions of the OPW lengths for the default radii: link -> (length, fraction).
_RADIUS_RULE = {
    "base": ("c1", 0.35),
    "shoulder": ("c2", 0.15),
    "upper_arm": ("c2", 0.15),
    "forearm": ("c3", 0.12),
    "wrist": ("c4", 0.75),
}


@dataclass(frozen=True)
class LinkSpec:
    """What a scene says of the links (its ``arm_links:``): radii by link (mm), links left
    out, whether links are checked against each other, the resolution (mm) of the sweep,
    and the zones the links are not checked against (the TCP still is: a zone that
    stands for the arm's own body)."""

    radii: dict = field(default_factory=dict)
    disabled: tuple[str, ...] = ()
    self_collision: bool = True
    resolution_mm: float = 1.0
    ignore_zones: tuple[str, ...] = ()


def default_radii(arm: Arm) -> dict[str, float]:
    """The default capsule radius of each link of an OPW arm, mm.

    Examples
    --------
    >>> from robtest.arm.catalog import arm_by_name
    >>> default_radii(arm_by_name("abb_irb2400"))
    {'base': 215.0, 'shoulder': 105.0, 'upper_arm': 105.0, 'forearm': 90.0, 'wrist': 65.0, 'tool': 20.0}
    """
    if arm.opw is None:
        raise ArmError(f"link capsules need an OPW arm; {arm.name} is {arm.kind.upper()}")
    p = arm.opw
    radii = {name: 5.0 * round(getattr(p, length) * share / 5.0) for name, (length, share) in _RADIUS_RULE.items()}
    radii["tool"] = TOOL_RADIUS_MM
    return radii


@dataclass(frozen=True, eq=False)
class LinkModel:
    """The capsules of one arm set-up, ``k`` segments.

    ``link`` ``(k,) int`` index into :data:`LINKS`; ``radius`` ``(k,)`` mm;
    ``reach`` ``(6, k)`` mm: bound of the distance of segment k's points to
    joint j's axis in every configuration (0: joint j does not move it);
    ``rigid`` ``(k,)`` mm: the farthest distance of a point of the segment
    from the TCP for segments fixed to the flange (NaN for the others);
    ``self_pairs`` ``(p, 2) int`` segment pairs checked against each other;
    ``segments`` ``(k,) int`` which of the arm's seven possible segments
    (:func:`link_segments`' order: base, shoulder, upper arm, the forearm's
    two, wrist, tool) these are; ``resolution_mm`` where the sweep stops
    refining.
    """

    link: np.ndarray
    radius: np.ndarray
    reach: np.ndarray
    rigid: np.ndarray
    self_pairs: np.ndarray
    segments: np.ndarray
    resolution_mm: float = 1.0

    @property
    def names(self) -> tuple[str, ...]:
        """The link name of each segment."""
        return tuple(LINKS[i] for i in self.link)

    def __len__(self) -> int:
        return len(self.link)


def _opw(arm: Arm):
    if arm.opw is None:
        raise ArmError(f"link capsules need an OPW arm; {arm.name} is {arm.kind.upper()}")
    if arm.opw.b != 0:
        raise ArmError(f"link capsules need b = 0 (no lateral shoulder offset); {arm.name} has b = {arm.opw.b}")
    return arm.opw


def _all_segments(p, tool_at: np.ndarray) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """``(link, reach (6,), rigid)`` of every possible segment, in :func:`link_segments`' order."""
    a1, a2, c2, c4 = abs(p.a1), abs(p.a2), p.c2, p.c4
    k = float(np.hypot(p.a2, p.c3))
    t = float(np.linalg.norm(tool_at))
    t_perp = float(np.hypot(tool_at[0], tool_at[1]))
    wrist_rigid = max(float(np.linalg.norm(tool_at + np.array([0.0, 0.0, c4]))), t)
    nan = float("nan")
    return [
        ("base", np.zeros(6), nan),
        ("shoulder", np.array([a1, 0, 0, 0, 0, 0]), nan),
        ("upper_arm", np.array([a1 + c2, c2, 0, 0, 0, 0]), nan),
        ("forearm", np.array([a1 + c2 + a2, c2 + a2, a2, 0, 0, 0]), nan),
        ("forearm", np.array([a1 + c2 + k, c2 + k, k, 0, 0, 0]), nan),
        ("wrist", np.array([a1 + c2 + k + c4, c2 + k + c4, k + c4, c4, c4, 0]), wrist_rigid),
        ("tool", np.array([a1 + c2 + k + c4 + t, c2 + k + c4 + t, k + c4 + t, c4 + t, c4 + t, t_perp]), t),
    ]


def _raw_segments(kin: ArmKinematics, joints: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(a, b)`` ``(n, 7, 3)`` of every possible segment in the arm's base frame."""
    arm = kin.arm
    p = _opw(arm)
    q = np.atleast_2d(np.asarray(joints, dtype=float))
    raw = np.radians(arm.sign_corrections * q - arm.offsets_deg)
    t1, t2, t23 = raw[:, 0], raw[:, 1], raw[:, 1] + raw[:, 2]
    zero = np.zeros_like(t1)
    z = np.array([0.0, 0.0, 1.0])
    x1 = np.stack([np.cos(t1), np.sin(t1), zero], axis=1)
    floor = np.zeros((len(q), 3))
    top = np.broadcast_to(p.c1 * z, (len(q), 3))
    o2 = top + p.a1 * x1
    o3 = o2 + p.c2 * (np.sin(t2)[:, None] * x1 + np.cos(t2)[:, None] * z)
    fore = np.sin(t23)[:, None] * x1 + np.cos(t23)[:, None] * z  # axis 4
    flange = kin.flange(q)
    f = flange[:, :3, 3]
    centre = f - p.c4 * flange[:, :3, 2]
    elbow = centre - p.c3 * fore
    tcp = f + flange[:, :3, :3] @ kin.tool[:3, 3]
    a = np.stack([floor, top, o2, o3, elbow, centre, f], axis=1)
    b = np.stack([top, o2, o3, elbow, centre, f, tcp], axis=1)
    return a, b


def link_model(setup: ArmSetup, spec: LinkSpec | None = None) -> LinkModel:
    """The capsules of an arm set-up (its catalog geometry, the scene's overrides).

    Raises
    ------
    ArmError
        A DH arm, or an OPW arm with ``b != 0``.

    Examples
    --------
    >>> from robtest.arm.catalog import arm_by_name
    >>> from robtest.arm.model import Frame
    >>> model = link_model(ArmSetup(arm_by_name("abb_irb2400"), tool=Frame(at=np.array([0.0, 0, 150]))))
    >>> model.names
    ('base', 'shoulder', 'upper_arm', 'forearm', 'forearm', 'wrist', 'tool')
    >>> # the tool against the elbow's part of the forearm (segment 3), not its part at the wrist (4)
    >>> [(int(i), int(j)) for i, j in model.self_pairs if model.names[j] == "tool"]
    [(0, 6), (1, 6), (2, 6), (3, 6)]
    >>> [(LINKS[model.link[i]], LINKS[model.link[j]]) for i, j in model.self_pairs]  # doctest: +NORMALIZE_WHITESPACE
    [('base', 'forearm'), ('base', 'forearm'), ('base', 'wrist'), ('base', 'tool'), ('shoulder', 'forearm'),
     ('shoulder', 'forearm'), ('shoulder', 'wrist'), ('shoulder', 'tool'), ('upper_arm', 'wrist'),
     ('upper_arm', 'tool'), ('forearm', 'tool')]
    """
    spec = spec or LinkSpec()
    arm = setup.arm
    p = _opw(arm)
    kin = ArmKinematics.of(setup)
    radii = {**default_radii(arm), **spec.radii}
    tool_at = kin.tool[:3, 3]
    segments = _all_segments(p, tool_at)
    keep = [i for i, (name, _, _) in enumerate(segments)
            if name not in spec.disabled and not (name == "tool" and not np.any(tool_at))]
    link = np.array([LINKS.index(segments[i][0]) for i in keep], dtype=int)
    radius = np.array([radii[segments[i][0]] for i in keep], dtype=float)
    reach = np.stack([segments[i][1] for i in keep], axis=1) if keep else np.zeros((6, 0))
    rigid = np.array([segments[i][2] for i in keep], dtype=float)
    pairs = np.zeros((0, 2), dtype=int)
    if spec.self_collision and keep:
        a, b = _raw_segments(kin, np.zeros((1, 6)))
        a, b = a[0, keep], b[0, keep]
        candidates = [(i, j) for i in range(len(keep)) for j in range(i + 1, len(keep))
                      if link[j] - link[i] > 1]
        if candidates:
            first, second = np.array(candidates).T
            sq = segment_segment_sq_distance(a[first], b[first], a[second], b[second])
            apart = np.sqrt(sq) > radius[first] + radius[second]
            pairs = np.array(candidates, dtype=int)[apart].reshape(-1, 2)
    return LinkModel(link=link, radius=radius, reach=reach, rigid=rigid, self_pairs=pairs,
                     segments=np.array(keep, dtype=int), resolution_mm=spec.resolution_mm)


def link_segments(model: LinkModel, kin: ArmKinematics, joints) -> tuple[np.ndarray, np.ndarray]:
    """Where the model's segments are for joint vectors ``(n, 6)`` deg: ``a``, ``b`` ``(n, k, 3)``
    mm in the scene frame."""
    a, b = _raw_segments(kin, joints)
    keep = model.segments
    rotation, shift = kin.base[:3, :3], kin.base[:3, 3]
    return a[:, keep] @ rotation.T + shift, b[:, keep] @ rotation.T + shift
