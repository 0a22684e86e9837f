"""The interval library, imported so that it leaves float rounding as it was.

Contract: codac 2.1.2 sets the process's floating-point rounding mode to
*upward* when it is imported and again in each call (its interval arithmetic
needs it there) and never sets it back. Every later float operation of the
process, Python's and numpy's, then rounds up: ``float("2.38")`` gives
``2.3800000000000003``, and even the constants of a module compiled
afterwards change. robtest therefore imports codac only from here: this
module puts round-to-nearest back as soon as codac is loaded, and every
codac computation of robtest runs inside :func:`restoring_rounding`, which
puts it back again when the computation ends. Inside, codac rounds as it
needs; outside, robtest's numbers are the same whether or not a scene had an
implicit zone.

Where the C library's ``fegetround``/``fesetround`` cannot be found the
mode is left alone (nothing else can be done from Python).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import sys
from contextlib import contextmanager

__all__ = ["codac", "restoring_rounding", "current_rounding", "NEAREST"]


def _fenv():
    try:
        name = ctypes.util.find_library("m")
        lib = ctypes.CDLL(name) if name else ctypes.CDLL(None)
        get, put = lib.fegetround, lib.fesetround
    except (OSError, AttributeError):
        return None, None
    get.restype = ctypes.c_int
    get.argtypes = []
    put.restype = ctypes.c_int
    put.argtypes = [ctypes.c_int]
    return get, put


_fegetround, _fesetround = _fenv()

#: The mode to restore: the process's own, read before codac first loads
#: (FE_TONEAREST is 0 in every C library robtest runs on, should codac have
#: been imported by someone else first).
NEAREST = 0 if "codac" in sys.modules or _fegetround is None else _fegetround()

import codac  # noqa: E402  (after reading the mode it changes)


def current_rounding() -> int | None:
    """The C library's current rounding mode (None where it cannot be read)."""
    return None if _fegetround is None else _fegetround()


def _restore() -> None:
    if _fesetround is not None:
        _fesetround(NEAREST)


_restore()


@contextmanager
def restoring_rounding():
    """Run codac computations, then put the process's rounding mode back.

    Examples
    --------
    >>> with restoring_rounding():
    ...     box = codac.IntervalVector([[0.0, 1.0]])
    >>> float("2.38") == 238 / 100
    True
    """
    try:
        yield
    finally:
        _restore()
