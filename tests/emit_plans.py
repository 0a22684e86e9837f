"""Fixed plans for the emitters' tests, and plans of scenes with arms built from joint vectors.

:func:`fig3_plan` is Traj2 of the paper's Fig. 3; :func:`awkward_plan` has
names that need mapping, revisits, own orientations, a custom speed, a zone,
a tool and a work object. An arm plan's waypoints are the TCP poses of given joint vectors (forward kinematics
of the catalog arm with the scene's base and tool), with those joints and their
ABB confdata, as :mod:`robtest.plan` writes them for a scene with an arm. The
plan carries its arm set-up (base and tool frames) as ``arm_setup``, the field
the result file's ``arm_setup`` block becomes.
"""

from __future__ import annotations

import os
from dataclasses import field, make_dataclass
from pathlib import Path

import numpy as np

from robtest.arm.catalog import arm_by_name
from robtest.arm.kinematics import ArmKinematics, poses_from_matrices
from robtest.arm.model import ArmSetup, Frame
from robtest.plan import Plan, Waypoint
from robtest.scene.model import FrameSpec, MoveSetting, Payload, ProgramSpec, SearchSpec

#: Golden programs; ``ROBTEST_REGENERATE_GOLDEN=1`` rewrites them (see tests/golden/README.md).
GOLDEN = Path(__file__).parent / "golden"
REGENERATE = os.environ.get("ROBTEST_REGENERATE_GOLDEN") == "1"

#: A Plan with its arm set-up, as plans of scenes with an arm carry it.
ArmPlan = make_dataclass("ArmPlan", [("arm_setup", object, field(default=None))], bases=(Plan,), frozen=True)

#: Joint vectors (deg) of a short path per arm, inside the limits, away from singularities.
PATHS = {
    "abb_irb2400": [[0, 10, 10, 0, 40, 0], [20, 20, 0, 30, 50, -20], [-25, 15, 5, -40, 60, 200],
                    [-10, 30, -10, 10, -45, 30], [35, 0, 20, -170, 30, -300]],
    "kuka_kr6_r900_2": [[0, -90, 90, 0, 30, 0], [20, -80, 80, 30, 40, -20], [-25, -70, 100, -40, 60, 200],
                        [-10, -100, 70, 10, -45, 30]],
    "fanuc_lrmate200id": [[0, 10, 10, 0, -60, 0], [20, 20, 0, 30, -50, -20], [-25, 15, 5, -40, -60, 200],
                          [-10, 30, -10, 10, 45, 30]],
    "ur5e": [[0, -90, 90, -90, -90, 0], [20, -80, 80, -80, -80, -20], [-25, -100, 100, -90, -70, 200],
             [-10, -70, 60, -70, 60, 30]],
}


def arm_plan(arm_name: str, program: ProgramSpec | None = None, joints=None, base: Frame | None = None,
             tool: Frame | None = None, names=None, scene: str = "cell") -> ArmPlan:
    """The plan through the TCP poses of ``joints`` ``(n, 6)`` deg (default :data:`PATHS`)."""
    arm = arm_by_name(arm_name)
    setup = ArmSetup(arm=arm, base=base or Frame(), tool=tool or Frame())
    kin = ArmKinematics.of(setup)
    q = np.asarray(PATHS[arm_name] if joints is None else joints, dtype=float)
    at, orientation = poses_from_matrices(kin.tcp(q))
    configs = kin.confdata(q)
    names = names or [f"p{10 * (i + 1)}" for i in range(len(q))]
    waypoints = tuple(
        Waypoint(name, tuple(float(v) for v in a), tuple(float(v) for v in o), tuple(float(v) for v in j),
                 tuple(int(c) for c in cf))
        for name, a, o, j, cf in zip(names, at, orientation, q, configs)
    )
    length = float(np.linalg.norm(np.diff(at, axis=0), axis=1).sum())
    return ArmPlan(scene=scene, status="optimal", cost=length, bound=length, path=tuple(names),
                   waypoints=waypoints, program=program or ProgramSpec(), search=SearchSpec(), arm=arm_name,
                   arm_setup=setup)


def make_plan(points, program=None, scene="test", status="optimal", cost=None, bound=None):
    """A Plan over ``points`` = [(name, at, orientation|None), ...] in path order."""
    waypoints = tuple(Waypoint(n, tuple(float(v) for v in at), q) for n, at, q in points)
    if cost is None and len(waypoints) > 1:
        at = np.array([w.at for w in waypoints])
        cost = float(np.linalg.norm(np.diff(at, axis=0), axis=1).sum())
    return Plan(
        scene=scene,
        status=status,
        cost=cost,
        bound=cost if bound is None else bound,
        path=tuple(w.name for w in waypoints),
        waypoints=waypoints,
        program=program or ProgramSpec(),
        search=SearchSpec(),
    )


def fig3_plan() -> Plan:
    """Traj2 of the paper's Fig. 3: p10 -> p20 -> p60, v500, fine, tool0."""
    return make_plan(
        [("p10", (-300, -100, 300), None), ("p20", (-200, 438, 300), None), ("p60", (244, -69, 98), None)],
        ProgramSpec(module="trajectories_test", speed="v500", zone="fine", tool="tool0"),
        scene="fig3",
    )


def awkward_plan() -> Plan:
    """Names that need mapping, own orientations, a custom speed, a zone, a tool and a work object."""
    long_a = "station_" + "a" * 25  # 33 characters
    long_b = "station_" + "a" * 24 + "b"  # 33 characters, same first 32
    return make_plan(
        [
            ("pick 1", (512.25, -250.0, 250.5), (0.0, 0.0, 1.0, 0.0)),
            ("P10", (100.0, 200.0, 300.0), (0.707107, 0.0, 0.707107, 0.0)),
            ("p10", (-100.0, 200.0, 300.0), None),
            ("10", (0.0004, -0.0004, 1000.0), None),
            ("MODULE", (300.0, 300.0, 300.0), None),
            ("gripper", (350.0, 300.0, 300.0), None),
            (long_a, (400.0, 0.0, 600.0), None),
            (long_b, (410.0, 0.0, 600.0), None),
            ("pick_1", (600.0, 0.0, 100.0), None),
            ("pick 1", (512.25, -250.0, 250.5), (0.0, 0.0, 1.0, 0.0)),
        ],
        ProgramSpec(module="awkward_names", speed=123.4567, zone="z10", tool="gripper", wobj="table_wobj",
                    orientation=(0.5, 0.5, 0.5, 0.5),
                    tool_frame=FrameSpec((0.0, 0.0, 150.0), (1.0, 0.0, 0.0, 0.0)),
                    wobj_frame=FrameSpec((100.0, -50.0, 20.0), (0.9238795325112867, 0.0, 0.0, 0.3826834323650898))),
        scene='cell "B"\nsecond line',
        status="feasible",
        bound=99999.0,
    )


def arm_rapid_plan():
    """An IRB 2400 plan: MoveAbsJ, confdata, a tool with its payload, a work object, per-move settings."""
    program = ProgramSpec(module="arm_cell", speed="v500", zone="z10", tool="tGripper", wobj="wTable",
                          wobj_frame=FrameSpec((800.0, 100.0, 200.0), (0.9238795325112867, 0.0, 0.0, 0.3826834323650898)),
                          payload=Payload(2.5, (0.0, 0.0, 80.0)),
                          moves=(MoveSetting("p30", speed=250.0, zone="z50"), MoveSetting("p40", "p30", speed="v200")))
    return arm_plan("abb_irb2400", program, tool=Frame(np.array([0.0, 0.0, 150.0]), (1.0, 0.0, 0.0, 0.0)))
