"""Geometry: exact, vectorized segment-versus-zone distances and verdicts.

Contract: positions in mm as ``(m, 3) float`` arrays; zones are the scene
model's shapes. :mod:`.segments` gives distances, :mod:`.status` the
FREE/BLOCKED/UNDECIDED codes the graph is built from and the registry of
tests by shape kind, :mod:`.frames` rotations.
"""

from .frames import matrix_from_quaternion
from .segments import point_distance, segment_distance, segment_sq_distance
from .status import (
    BLOCKED,
    FREE,
    UNDECIDED,
    WORKSPACE_TESTS,
    ZONE_TESTS,
    register_shape_tests,
    workspace_status,
    zone_status,
)

__all__ = [
    "matrix_from_quaternion",
    "point_distance",
    "segment_distance",
    "segment_sq_distance",
    "FREE",
    "BLOCKED",
    "UNDECIDED",
    "ZONE_TESTS",
    "WORKSPACE_TESTS",
    "register_shape_tests",
    "zone_status",
    "workspace_status",
]
