"""The bundled arm catalog (``data/arms.yaml``) and inline arms.

Contract: the catalog file keeps every arm's parameters as published
(lengths in metres, angles in degrees) with its provenance: the repository,
commit and path each number was read from and how it was checked. Loading
converts lengths to millimetres and builds one frozen :class:`~.model.Arm`
per entry; nothing else changes. :func:`arm_from_parameters` builds an arm
from parameters already in millimetres (a scene's inline ``arm:``).
"""

from __future__ import annotations

import difflib
from functools import lru_cache
from importlib.resources import files

import numpy as np
import yaml

from ..errors import ArmError
from .model import JOINTS, Arm, DhParameters, OpwParameters

__all__ = ["arm_names", "arm_by_name", "arm_from_parameters", "catalog_text", "OPW_KEYS"]

#: The OPW lengths, in the order of the OPW paper.
OPW_KEYS = ("a1", "a2", "b", "c1", "c2", "c3", "c4")

_M_TO_MM = 1000.0


def catalog_text() -> str:
    """The catalog file as bundled (metres, with provenance comments)."""
    return (files("robtest.arm") / "data" / "arms.yaml").read_text(encoding="utf-8")


@lru_cache(maxsize=1)
def _catalog() -> dict[str, Arm]:
    data = yaml.safe_load(catalog_text())
    arms = {}
    for name, entry in data["opw_arms"].items():
        opw = OpwParameters(**{k: float(entry["opw"][k]) * _M_TO_MM for k in OPW_KEYS})
        arms[name] = _arm(name, entry, opw=opw, dh=None, offsets=entry["offsets_deg"],
                          signs=entry["sign_corrections"])
    for name, entry in data["dh_arms"].items():
        dh = DhParameters(
            a=tuple(float(v) * _M_TO_MM for v in entry["dh"]["a"]),
            d=tuple(float(v) * _M_TO_MM for v in entry["dh"]["d"]),
            alpha_deg=tuple(float(v) for v in entry["dh"]["alpha_deg"]),
        )
        arms[name] = _arm(name, entry, opw=None, dh=dh, offsets=[0.0] * JOINTS, signs=[1] * JOINTS)
    return arms


_NOTE_KEYS = ("j2_j3_coupling", "frame_note", "opw_origin", "verification", "convention")


def _arm(name, entry, opw, dh, offsets, signs) -> Arm:
    notes = {key: " ".join(str(entry[key]).split()) for key in _NOTE_KEYS if key in entry}
    return Arm(
        name=name,
        vendor=entry["vendor"],
        model=entry["model"],
        opw=opw,
        dh=dh,
        offsets_deg=np.array(offsets, dtype=float),
        sign_corrections=np.array(signs, dtype=float),
        lower_deg=np.array(entry["limits_deg"]["lower"], dtype=float),
        upper_deg=np.array(entry["limits_deg"]["upper"], dtype=float),
        max_speed_dps=np.array(entry["max_velocity_dps"], dtype=float),
        max_accel_dps2=None,  # ROS-I descriptions state no acceleration limits
        joint_names=tuple(entry.get("joint_names", ())),
        fixed_frames=dict(entry.get("fixed_frames", {})),
        notes=notes,
        source=dict(entry.get("source", {})),
    )


def arm_names() -> tuple[str, ...]:
    """Every catalog name, OPW arms first, in the file's order.

    Examples
    --------
    >>> names = arm_names()
    >>> len(names), names[3], names[-1]
    (14, 'abb_irb2400', 'ur5e')
    """
    return tuple(_catalog())


def arm_by_name(name: str) -> Arm:
    """The catalog arm called ``name``.

    Raises
    ------
    ArmError
        Unknown name (the message lists the close names).

    Examples
    --------
    >>> arm = arm_by_name("abb_irb2400")
    >>> arm.kind, arm.opw.c2, float(arm.upper_deg[5])
    ('opw', 705.0, 400.0)
    """
    arms = _catalog()
    if name not in arms:
        close = difflib.get_close_matches(name, list(arms), n=3, cutoff=0.5)
        hint = f" (did you mean {', '.join(repr(c) for c in close)}?)" if close else ""
        raise ArmError(f"unknown arm {name!r}{hint}")
    return arms[name]


def arm_from_parameters(
    *,
    opw: dict | None = None,
    dh: dict | None = None,
    offsets_deg=None,
    sign_corrections=None,
    lower_deg,
    upper_deg,
    max_speed_dps,
    max_accel_dps2=None,
    name: str = "inline",
) -> Arm:
    """An arm from parameters in millimetres and degrees (exactly one of ``opw`` and ``dh``).

    Parameters
    ----------
    opw : dict, optional
        ``{a1, a2, b, c1, c2, c3, c4}`` in mm.
    dh : dict, optional
        ``{a: (6,), d: (6,), alpha: (6,)}``: mm, mm, degrees.
    offsets_deg, sign_corrections : (6,) float, optional
        The OPW joint convention (zeros and ones by default).
    lower_deg, upper_deg, max_speed_dps : (6,) float
        Joint limits (deg) and speed limits (deg/s).
    max_accel_dps2 : (6,) float, optional

    Raises
    ------
    ArmError
        Neither or both of ``opw`` and ``dh``, or a limit or speed that makes no sense.

    Examples
    --------
    >>> arm = arm_from_parameters(
    ...     opw={"a1": 100, "a2": -135, "b": 0, "c1": 615, "c2": 705, "c3": 755, "c4": 85},
    ...     offsets_deg=[0, 0, -90, 0, 0, 0],
    ...     lower_deg=[-180, -100, -60, -200, -120, -400], upper_deg=[180, 110, 65, 200, 120, 400],
    ...     max_speed_dps=[150, 150, 150, 360, 360, 450])
    >>> arm.kind, arm.opw.c4
    ('opw', 85.0)
    """
    if (opw is None) == (dh is None):
        raise ArmError("an arm needs exactly one of opw and dh parameters")
    lower = np.asarray(lower_deg, dtype=float)
    upper = np.asarray(upper_deg, dtype=float)
    speeds = np.asarray(max_speed_dps, dtype=float)
    for what, values in (("lower", lower), ("upper", upper), ("speeds", speeds)):
        if values.shape != (JOINTS,) or not np.all(np.isfinite(values)):
            raise ArmError(f"{what}: must be {JOINTS} finite numbers")
    if np.any(lower >= upper):
        raise ArmError("every lower limit must be below its upper limit")
    if np.any(speeds <= 0):
        raise ArmError("every joint speed must be > 0")
    accel = None if max_accel_dps2 is None else np.asarray(max_accel_dps2, dtype=float)
    return Arm(
        name=name,
        vendor="",
        model="inline parameters",
        opw=None if opw is None else OpwParameters(**{k: float(opw[k]) for k in OPW_KEYS}),
        dh=None if dh is None else DhParameters(
            a=tuple(float(v) for v in dh["a"]),
            d=tuple(float(v) for v in dh["d"]),
            alpha_deg=tuple(float(v) for v in dh["alpha"]),
        ),
        offsets_deg=np.zeros(JOINTS) if offsets_deg is None else np.asarray(offsets_deg, dtype=float),
        sign_corrections=np.ones(JOINTS) if sign_corrections is None else np.asarray(sign_corrections, dtype=float),
        lower_deg=lower,
        upper_deg=upper,
        max_speed_dps=speeds,
        max_accel_dps2=accel,
        source={"inline": "given in the scene"},
    )
