"""An observed (or simulated) execution: timed TCP positions.

Contract: ``times_s`` is ``(k,) float`` seconds, strictly increasing, k >= 2;
``positions_mm`` is ``(k, 3) float`` millimetres in the robot's base frame,
all finite. Readers (:mod:`.readers`) guarantee this or raise
:class:`~robtest.errors.LogFormatError`; the simulator builds traces that
hold it. The CSV written by :func:`csv_from_trace` (header ``t,x,y,z``, s and
mm) is what ``robtest check`` reads without options.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Trace", "csv_from_trace", "TIME_DECIMALS", "POSITION_DECIMALS"]

#: Digits written for times: 1 us, finer than any controller's clock.
TIME_DECIMALS = 6
#: Digits written for positions: 0.1 um, far below any robot's repeatability.
POSITION_DECIMALS = 4


@dataclass(frozen=True, eq=False)
class Trace:
    """Timed TCP positions of one execution.

    Attributes
    ----------
    times_s : (k,) float
        Sample times, seconds, strictly increasing.
    positions_mm : (k, 3) float
        TCP position at each sample, mm.
    source : str
        Where the samples came from (a file name, or ``simulate``).
    warnings : tuple of str
        Things a reader noticed that do not stop the check (time gaps).
    """

    times_s: np.ndarray
    positions_mm: np.ndarray
    source: str = ""
    warnings: tuple[str, ...] = ()

    def __len__(self) -> int:
        return int(self.times_s.shape[0])

    @property
    def duration_s(self) -> float:
        """Time from the first sample to the last, s."""
        return float(self.times_s[-1] - self.times_s[0])


def csv_from_trace(trace: Trace) -> str:
    """The trace as CSV text: header ``t,x,y,z``, seconds and millimetres.

    Numbers have a fixed number of decimals (:data:`TIME_DECIMALS`,
    :data:`POSITION_DECIMALS`) so the same trace always gives the same bytes.

    Examples
    --------
    >>> import numpy as np
    >>> t = Trace(np.array([0.0, 0.01]), np.array([[1.0, 2, 3], [1.5, 2, 3]]))
    >>> print(csv_from_trace(t), end="")
    t,x,y,z
    0.000000,1.0000,2.0000,3.0000
    0.010000,1.5000,2.0000,3.0000
    """
    tf = f"{{:.{TIME_DECIMALS}f}}"
    pf = f"{{:.{POSITION_DECIMALS}f}}"
    row = ",".join([tf, pf, pf, pf])
    # "-0.0000" and "0.0000" would differ in bytes for the same position.
    positions = np.where(np.abs(trace.positions_mm) < 0.5 * 10.0**-POSITION_DECIMALS, 0.0,
                         trace.positions_mm)
    lines = ["t,x,y,z"]
    lines.extend(row.format(t, *p) for t, p in zip(trace.times_s.tolist(), positions.tolist()))
    return "\n".join(lines) + "\n"
