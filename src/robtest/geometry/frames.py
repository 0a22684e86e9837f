"""Rotations between frames.

Contract: quaternions are scalar first ``(w, x, y, z)``, as in RAPID; a
rotation matrix's columns are the rotated frame's axes expressed in the base
frame, so ``local = (p - origin) @ matrix`` and ``p = origin + local @ matrix.T``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["matrix_from_quaternion"]


def matrix_from_quaternion(q) -> np.ndarray:
    """Rotation matrix of a quaternion.

    Parameters
    ----------
    q : (4,) or (..., 4) float
        ``(w, x, y, z)``; normalised here, so any non-zero length is accepted.

    Returns
    -------
    (3, 3) or (..., 3, 3) float
        Columns are the rotated x, y and z axes in the base frame.

    Raises
    ------
    ValueError
        A quaternion of zero length.

    Examples
    --------
    >>> m = matrix_from_quaternion([0.7071068, 0, 0, 0.7071068])  # 90 deg about z
    >>> (np.round(m @ [1, 0, 0], 6) + 0.0).tolist()
    [0.0, 1.0, 0.0]
    """
    q = np.asarray(q, dtype=float)
    norm = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(norm == 0):
        raise ValueError("a quaternion of zero length has no rotation")
    w, x, y, z = np.moveaxis(q / norm, -1, 0)
    rows = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ]
    return np.moveaxis(np.array(rows), (0, 1), (-2, -1))
