"""The ``arm``, ``base``, ``tool`` and ``kinematics`` sections of a scene.

Contract: :func:`parse_arm` reads them into an :class:`~robtest.arm.model.ArmSetup`
(None without ``arm:``, and then ``base``/``tool``/``kinematics`` are
reported as needing one). ``arm`` is a catalog name (did-you-mean for near
misses) or inline parameters in millimetres and degrees: ``{opw: {a1, a2,
b, c1, c2, c3, c4}}`` or ``{dh: {a, d, alpha}}``, with ``offsets``,
``sign_corrections`` (each 1 or -1), ``limits: {lower, upper}``,
``speeds`` (deg/s, > 0), optionally ``accelerations`` and ``name``.
``base``/``tool`` are ``{at, orientation}`` frames (identity by default);
``kinematics`` the margins (defaults of the contract: joint 1 deg, wrist 5
deg, shoulder 50 mm, elbow 5 deg) and ``joint_speed`` (``block``, the
default: a move that needs a joint beyond its speed limit at the programmed
speed is blocked; ``slow``: the controller slows it down). Only arms whose
moves robtest can certify are accepted (OPW arms with ``b = 0``: every OPW arm
of the catalog); others are refused here, at the ``arm`` line.
:func:`check_reach` reports each point that no IK solution reaches within
the limits and margins, with the reason. :func:`arm_sections` writes a set-up
back in this form (the result file's ``arm_setup``), so that
:func:`parse_arm` reads it again.
"""

from __future__ import annotations

import numpy as np

from ..arm.catalog import OPW_KEYS, arm_by_name, arm_from_parameters, arm_names
from ..arm.kinematics import ArmKinematics, pose_matrices
from ..arm.model import JOINTS, ArmSetup, Frame, Margins
from ..arm.reach import branch_reasons, unreachable_message
from ..errors import ArmError
from .fields import Field, describe, did_you_mean

__all__ = ["parse_arm", "check_reach", "arm_sections", "ARM_KEYS", "JOINT_SPEED_MODES"]

#: The scene's keys this module reads.
ARM_KEYS = ("arm", "base", "tool", "kinematics")

_INLINE = ("name", "opw", "dh", "offsets", "sign_corrections", "limits", "speeds", "accelerations")
#: ``kinematics.joint_speed`` -> whether a move too fast for a joint is slowed down (else blocked).
JOINT_SPEED_MODES = {"block": False, "slow": True}

_MARGINS = {  # key -> (field of Margins, upper bound or None)
    "joint_margin": ("joint_deg", None),
    "wrist_margin": ("wrist_deg", 90.0),
    "shoulder_margin": ("shoulder_mm", None),
    "elbow_margin": ("elbow_deg", 90.0),
}


def parse_arm(root: Field) -> ArmSetup | None:
    """The arm set-up of the scene at ``root`` (None without ``arm:``)."""
    f = root.at("arm")
    if f.missing:
        for key in ARM_KEYS[1:]:
            if not root.at(key).missing:
                root.at(key).report("needs an arm: section (a catalog name or inline parameters)")
        return None
    arm = _arm(f)
    if arm is not None and not _certified(arm):
        f.report(f"{arm.name} cannot be planned: robtest certifies the moves of OPW arms with b = 0 only "
                 f"(every OPW arm of the catalog), and {_why_not(arm)}")
        arm = None
    base = _frame(root.at("base"))
    tool = _frame(root.at("tool"))
    margins = _margins(root.at("kinematics"))
    slow = _joint_speed(root.at("kinematics").at("joint_speed"))
    if arm is None or base is None or tool is None or margins is None or slow is None:
        return None
    return ArmSetup(arm=arm, base=base, tool=tool, margins=margins, slow_down=slow)


def _certified(arm) -> bool:
    """Whether the MoveL proof (:mod:`robtest.arm.moves`) takes the arm."""
    return arm.opw is not None and arm.opw.b == 0


def _why_not(arm) -> str:
    if arm.opw is None:
        return f"{arm.name} is a DH arm with an offset wrist (a UR arm): its moves are not certified yet"
    return f"{arm.name} has a lateral shoulder offset b = {arm.opw.b:g} mm: its moves are not certified yet"


def _joint_speed(f: Field):
    if f.missing:
        return False
    if f.value not in JOINT_SPEED_MODES:
        f.report(f"must be one of {', '.join(JOINT_SPEED_MODES)}, got {describe(f.value)}"
                 + (did_you_mean(f.value, JOINT_SPEED_MODES) if isinstance(f.value, str) else ""))
        return None
    return JOINT_SPEED_MODES[f.value]


def _arm(f: Field):
    if isinstance(f.value, str):
        name = f.value
        if name not in arm_names():
            hint = did_you_mean(name, arm_names()) or f" (the catalog: {', '.join(arm_names())})"
            f.report(f"unknown arm {name!r}{hint}")
            return None
        return arm_by_name(name)
    if not isinstance(f.value, dict):
        f.report(f"must be a catalog name or a mapping of parameters, got {describe(f.value)}")
        return None
    if not f.mapping(required=("limits", "speeds"), optional=_INLINE):
        return None
    kinds = [k for k in ("opw", "dh") if k in f.value]
    if len(kinds) != 1:
        f.report("must have exactly one of opw and dh" + (f", got {', '.join(kinds)}" if kinds else ""))
        return None
    opw = dh = None
    if kinds[0] == "opw":
        g = f.at("opw")
        if not g.mapping(required=OPW_KEYS):
            return None
        opw = {k: g.at(k).number() for k in OPW_KEYS}
        if any(v is None for v in opw.values()):
            return None
        for key in ("c2", "c3"):
            if opw[key] <= 0:
                g.at(key).report(f"must be > 0, got {opw[key]:g}")
                return None
    else:
        g = f.at("dh")
        if not g.mapping(required=("a", "d", "alpha")):
            return None
        dh = {k: g.at(k).vector(JOINTS) for k in ("a", "d", "alpha")}
        if any(v is None for v in dh.values()):
            return None
    offsets = f.at("offsets").vector(JOINTS, default=np.zeros(JOINTS))
    signs = f.at("sign_corrections").vector(JOINTS, default=np.ones(JOINTS))
    if signs is not None and not np.all(np.isin(signs, (-1.0, 1.0))):
        f.at("sign_corrections").report(f"each must be 1 or -1, got {signs.tolist()}")
        signs = None
    limits = f.at("limits")
    lower = upper = None
    if limits.mapping(required=("lower", "upper")):
        lower, upper = limits.at("lower").vector(JOINTS), limits.at("upper").vector(JOINTS)
        if lower is not None and upper is not None:
            for i in np.flatnonzero(lower >= upper):
                limits.at("lower").at(int(i)).report(
                    f"must be below the upper limit {upper[i]:g}, got {lower[i]:g}")
                lower = None
                break
    speeds = _positive(f.at("speeds"))
    accel = _positive(f.at("accelerations"), default=None)
    name = f.at("name").text(default="inline")
    if any(v is None for v in (offsets, signs, lower, upper, speeds, name)):
        return None
    if accel is None and not f.at("accelerations").missing:
        return None
    try:
        return arm_from_parameters(opw=opw, dh=dh, offsets_deg=offsets, sign_corrections=signs,
                                   lower_deg=lower, upper_deg=upper, max_speed_dps=speeds,
                                   max_accel_dps2=accel, name=name)
    except ArmError as exc:
        f.report(str(exc))
        return None


def _positive(f: Field, default=None):
    if f.missing:
        return default
    values = f.vector(JOINTS)
    if values is None:
        return None
    for i in np.flatnonzero(values <= 0):
        f.at(int(i)).report(f"must be > 0, got {values[i]:g}")
        return None
    return values


def _frame(f: Field) -> Frame | None:
    if f.missing:
        return Frame()
    if not f.mapping(optional=("at", "orientation")):
        return None
    at = f.at("at").vector(default=np.zeros(3))
    orientation = f.at("orientation").quaternion(default=(1.0, 0.0, 0.0, 0.0))
    if at is None or orientation is None:
        return None
    return Frame(at=at, orientation=orientation)


def _margins(f: Field) -> Margins | None:
    default = Margins()
    if f.missing:
        return default
    if not f.mapping(optional=tuple(_MARGINS) + ("joint_speed",)):
        return None
    values = {}
    for key, (field, upper) in _MARGINS.items():
        value = f.at(key).number(minimum=0, default=getattr(default, field))
        if value is not None and upper is not None and value >= upper:
            f.at(key).report(f"must be < {upper:g} degrees, got {value:g}")
            value = None
        if value is None:
            return None
        values[field] = value
    return Margins(**values)


def check_reach(entries, setup: ArmSetup | None, default_orientation) -> None:
    """Report each usable point that the arm reaches with no IK solution (limits and margins).

    ``entries`` are the scene's point entries (with ``point`` and ``report``);
    points without an orientation take ``default_orientation`` ``(w, x, y, z)``.
    """
    if setup is None:
        return
    entries = [e for e in entries if e.usable]
    if not entries:
        return
    kin = ArmKinematics.of(setup)
    at = np.stack([e.point.at for e in entries])
    q = np.array([e.point.orientation or default_orientation for e in entries], dtype=float)
    reasons = branch_reasons(kin, pose_matrices(at, q), setup.margins)
    for entry, row in zip(entries, reasons):
        why = unreachable_message(row)
        if why is not None:
            entry.report(f"point {entry.point.name!r} is unreachable by {setup.arm.name} ({why})")


def arm_sections(setup: ArmSetup) -> dict:
    """The ``arm``, ``base``, ``tool`` and ``kinematics`` sections of ``setup``, as a scene writes them.

    A catalog arm is written by its name; any other arm (an inline one, or
    one named like a catalog arm with other numbers) with all its parameters,
    so that :func:`parse_arm` gives back the same arm.

    Examples
    --------
    >>> from robtest.arm.catalog import arm_by_name
    >>> sections = arm_sections(ArmSetup(arm_by_name("abb_irb2400"), tool=Frame(np.array([0, 0, 150.]))))
    >>> sections["arm"], sections["tool"], sections["kinematics"]["joint_speed"]
    ('abb_irb2400', {'at': [0.0, 0.0, 150.0], 'orientation': [1.0, 0.0, 0.0, 0.0]}, 'block')
    """
    arm, m = setup.arm, setup.margins
    slow = {v: k for k, v in JOINT_SPEED_MODES.items()}[bool(setup.slow_down)]
    return {
        "arm": arm.name if _is_catalog(arm) else _inline(arm),
        "base": _frame_dict(setup.base),
        "tool": _frame_dict(setup.tool),
        "kinematics": {**{key: float(getattr(m, name)) for key, (name, _) in _MARGINS.items()},
                       "joint_speed": slow},
    }


def _frame_dict(frame: Frame) -> dict:
    return {"at": [float(v) for v in frame.at], "orientation": [float(v) for v in frame.orientation]}


def _is_catalog(arm) -> bool:
    if arm.name not in arm_names():
        return False
    known = arm_by_name(arm.name)
    if arm is known:
        return True
    return (arm.opw == known.opw and arm.dh == known.dh
            and all(_same_values(getattr(arm, k), getattr(known, k)) for k in
                    ("offsets_deg", "sign_corrections", "lower_deg", "upper_deg", "max_speed_dps", "max_accel_dps2")))


def _same_values(a, b) -> bool:
    """Both None, or equal arrays."""
    if a is None or b is None:
        return a is None and b is None
    return bool(np.array_equal(np.asarray(a, dtype=float), np.asarray(b, dtype=float)))


def _inline(arm) -> dict:
    out = {"name": arm.name}
    if arm.opw is not None:
        out["opw"] = {k: float(getattr(arm.opw, k)) for k in OPW_KEYS}
    else:
        out["dh"] = {"a": list(map(float, arm.dh.a)), "d": list(map(float, arm.dh.d)),
                     "alpha": list(map(float, arm.dh.alpha_deg))}
    out["offsets"] = [float(v) for v in arm.offsets_deg]
    out["sign_corrections"] = [float(v) for v in arm.sign_corrections]
    out["limits"] = {"lower": [float(v) for v in arm.lower_deg], "upper": [float(v) for v in arm.upper_deg]}
    out["speeds"] = [float(v) for v in arm.max_speed_dps]
    if arm.max_accel_dps2 is not None:
        out["accelerations"] = [float(v) for v in arm.max_accel_dps2]
    return out
