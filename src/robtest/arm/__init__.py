"""Arms: the bundled catalog, kinematics in stable branch slots, and certified MoveL feasibility.

``arm_by_name(name)`` gives a catalog :class:`Arm`; :class:`ArmKinematics`
its FK and every IK solution; :mod:`.moves` decides with a guarantee
whether a straight move can be followed on one branch within the limits,
margins and joint speeds.
"""

from .catalog import arm_by_name, arm_from_parameters, arm_names
from .kinematics import BRANCH_LABELS, BRANCHES, ArmKinematics
from .model import Arm, ArmSetup, Frame, Margins

__all__ = [
    "arm_by_name",
    "arm_from_parameters",
    "arm_names",
    "ArmKinematics",
    "BRANCHES",
    "BRANCH_LABELS",
    "Arm",
    "ArmSetup",
    "Frame",
    "Margins",
]
