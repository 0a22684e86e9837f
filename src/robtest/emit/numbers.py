"""Numbers written into robot programs: fixed decimals, never a float's repr.

Contract: :func:`fixed` writes ``value`` rounded to ``decimals`` places in
plain positional notation (no exponent), with trailing zeros and a trailing
point removed, and ``-0`` written as ``0``. The same value always gives the
same text, so emitted programs are byte-identical from run to run.
"""

from __future__ import annotations

import math

from ..errors import EmitError

__all__ = ["fixed", "MM_DECIMALS", "QUATERNION_DECIMALS", "METRE_DECIMALS", "RADIAN_DECIMALS", "DEGREE_DECIMALS"]

#: Positions in mm: a micrometre is below any robot's repeatability.
MM_DECIMALS = 3
#: Quaternion components: 1e-8 keeps an orientation within about 2e-8 rad of the planned one
#: (and the norm within 1e-7 of 1, which controllers accept).
QUATERNION_DECIMALS = 8
#: Positions in metres (URScript): the same micrometre as MM_DECIMALS.
METRE_DECIMALS = 6
#: Angles in degrees (KRL's A, B, C; FANUC's W, P, R; joint values): 1e-6 deg, under 2e-8 rad.
DEGREE_DECIMALS = 6
#: Rotation-vector components and joint angles in radians (URScript): 1e-7 rad, so that an
#: orientation read back is within 1e-6 rad of the planned one.
RADIAN_DECIMALS = 7


def fixed(value: float, decimals: int) -> str:
    """``value`` as fixed-point text with at most ``decimals`` decimals.

    Parameters
    ----------
    value : float
        A finite number.
    decimals : int
        Places kept after the point (>= 0).

    Returns
    -------
    str
        For example ``fixed(300.0, 3) == "300"``, ``fixed(-0.0004, 3) == "0"``,
        ``fixed(0.70710678, 6) == "0.707107"``.

    Raises
    ------
    EmitError
        ``value`` is NaN or infinite (no robot language has a literal for it).

    Examples
    --------
    >>> fixed(1234.56789, 3)
    '1234.568'
    >>> fixed(2.50, 3)
    '2.5'
    """
    number = float(value)
    if not math.isfinite(number):
        raise EmitError(f"cannot write {number} into a robot program")
    text = f"{number:.{decimals}f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    if text == "-0":
        text = "0"
    return text
