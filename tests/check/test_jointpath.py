"""The arm's motion: the plan's path in joint space, timed within the joint limits (toppra)."""

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from arm_plans import NotFollowable, arm_plan, tilted
from robtest.arm.catalog import arm_by_name, arm_from_parameters, arm_names
from robtest.arm.kinematics import wrap_deg
from robtest.arm.model import ArmSetup, Frame
from robtest.check.joints import JointModel
from robtest.check.jointpath import (DEFAULT_RAMP_S, PLANNING_SHARE, ArmModel, TimeMap,
                                     arm_model_of, joint_dynamics, plan_arm_trajectory)
from robtest.check.motion import ideal_trajectory
from robtest.check.readers import read_log_text
from robtest.check.trace import with_tcp
from robtest.check.units import parse_units
from robtest.errors import MotionError, PlanFileError

#: A cell of an IRB 2400 (tool down), every move followed on one branch.
CELL = np.array([[900, -400, 600], [900, 400, 600], [1100, 0, 900], [800, -300, 500],
                 [1000, 300, 700], [700, -100, 800]], dtype=float)
#: A move whose wrist passes 8 degrees from its singularity (axis 5 at 0) while it turns.
NEAR_WRIST = (np.array([[985.0, 428.0, 993.0], [790.0, 365.0, 329.0]]),
              np.array([[-0.1273, 0.7934, -0.3808, 0.4575], [-0.2818, 0.7516, 0.4942, -0.334]]))


def arm_of(plan):
    return plan_arm_trajectory(plan, arm_model_of(plan))


def finite_rates(kinematics, arm, step_s=0.001):
    """Joint speeds and accelerations by finite differences of densely sampled joints."""
    t = np.arange(0.0, arm.duration_s, step_s)
    q = arm.joints_at(t)
    speed = np.diff(q, axis=0) / step_s
    accel = np.diff(q, 2, axis=0) / step_s**2
    return t, q, speed, accel


def test_where_no_joint_needs_more_the_arm_moves_exactly_as_programmed():
    plan = arm_plan("abb_irb2400", CELL, speed="v500", zone="z20")
    arm, tcp = arm_of(plan), ideal_trajectory(plan)
    assert arm.limits == ()
    np.testing.assert_array_equal(arm.arrival_s, tcp.arrival_s)
    t = np.linspace(0.0, tcp.duration_s, 700)
    np.testing.assert_allclose(arm.position_at(t), tcp.position_at(t), rtol=0, atol=1e-9)
    # The joints put the TCP on the path, and are the plan's at every stop (its ends here).
    joints = arm.joints_at(t)
    np.testing.assert_allclose(arm.kinematics.tcp(joints)[:, :3, 3], tcp.position_at(t),
                               rtol=0, atol=1e-6)
    planned = np.array([w.joints for w in plan.waypoints])
    np.testing.assert_allclose(arm.joints_at(arm.arrival_s[[0, -1]]), planned[[0, -1]],
                               rtol=0, atol=1e-6)


def test_the_orientation_turns_by_slerp_along_each_move():
    points, orientations = NEAR_WRIST
    plan = arm_plan("abb_irb2400", points, orientations, speed="v200")
    arm = arm_of(plan)
    t = np.linspace(0.0, arm.duration_s, 50)
    along = np.linalg.norm(arm.position_at(t) - points[0], axis=1) / np.linalg.norm(
        points[1] - points[0])
    ends = Rotation.from_quat(orientations, scalar_first=True)
    relative = (ends[0].inv() * ends[1]).as_rotvec()
    expected = ends[0] * Rotation.from_rotvec(along[:, None] * relative)
    seen = Rotation.from_quat(arm.orientation_at(t), scalar_first=True)
    assert np.degrees((seen.inv() * expected).magnitude()).max() < 1e-6


def test_near_a_wrist_singularity_the_tcp_slows_down_as_joint_4_needs():
    points, orientations = NEAR_WRIST
    plan = arm_plan("abb_irb2400", points, orientations, speed="v1000")
    arm = arm_of(plan)
    (limit,) = arm.limits
    assert (limit.joint, limit.limit) == (4, "speed") and limit.share < 0.5
    assert limit.arm_s == pytest.approx(arm.duration_s) and limit.tcp_s < limit.arm_s - 0.2
    # No timing within the joint speeds can beat the pace each joint allows, sample by sample
    # (accelerations aside): an independent lower bound on the move's duration.
    tcp = arm.tcp
    tau = np.linspace(0.0, tcp.duration_s, 40001)
    found = arm.kinematics.solve(arm.poses.at(tcp.phase_of(tau), tau))[:, arm.slot]
    need = np.abs(wrap_deg(np.diff(found, axis=0))) / np.diff(tau)[:, None]
    pace = np.max(need / (arm.dynamics.speed_deg_s * PLANNING_SHARE), axis=1)
    lower = float(np.sum(np.maximum(1.0, pace) * np.diff(tau)))
    assert lower <= arm.duration_s <= 1.15 * lower
    # And the timing keeps every joint within its limits, measured every millisecond.
    _, q, speed, accel = finite_rates(arm.kinematics, arm)
    assert np.all(np.abs(speed).max(axis=0) <= arm.dynamics.speed_deg_s)
    assert np.all(np.abs(accel).max(axis=0) <= arm.dynamics.accel_deg_s2 * 1.01)
    assert np.abs(speed[:, 3]).max() > 0.95 * arm.dynamics.speed_deg_s[3]  # it is at its limit
    assert np.abs(q[:, 4]).min() > 5.0  # the plan keeps the wrist margin


def test_the_arms_clock_and_the_programmed_one_map_both_ways():
    points, orientations = NEAR_WRIST
    arm = arm_of(arm_plan("abb_irb2400", points, orientations, speed="v1000"))
    clock = arm.clock
    t = np.linspace(-0.5, arm.duration_s + 0.5, 3001)
    np.testing.assert_allclose(clock.t_of(clock.tau_of(t)), t, rtol=0, atol=1e-9)
    assert np.all(np.diff(clock.tau_of(t)) > 0) and np.all(clock.rate_at(t) <= 1.0)
    assert TimeMap.identity(2.0).tau_of(np.array([0.5]))[0] == 0.5


def test_accelerations_are_a_stated_model_unless_the_arm_gives_its_own():
    arm = arm_by_name("abb_irb2400")
    modelled = joint_dynamics(arm)
    np.testing.assert_allclose(modelled.accel_deg_s2, arm.max_speed_dps / DEFAULT_RAMP_S)
    assert modelled.accel_source.startswith("model:")
    own = arm_from_parameters(
        opw={"a1": 100, "a2": -135, "b": 0, "c1": 615, "c2": 705, "c3": 755, "c4": 85},
        offsets_deg=[0, 0, -90, 0, 0, 0], lower_deg=arm.lower_deg, upper_deg=arm.upper_deg,
        max_speed_dps=arm.max_speed_dps, max_accel_dps2=[50, 50, 50, 100, 100, 100])
    assert joint_dynamics(own).accel_source == "the arm's own"
    assert joint_dynamics(arm, np.full(6, 10.0)).accel_source == "given"


def test_low_joint_accelerations_slow_the_motion_down_too():
    plan = arm_plan("abb_irb2400", CELL, speed="v1000")
    model = arm_model_of(plan)
    weak = replace(model.dynamics, accel_deg_s2=model.dynamics.accel_deg_s2 / 20)
    arm = plan_arm_trajectory(plan, model, dynamics=weak)
    assert {limit.limit for limit in arm.limits if limit.joint} == {"acceleration"}
    assert arm.duration_s > ideal_trajectory(plan).duration_s + 0.5
    _, _, speed, accel = finite_rates(arm.kinematics, arm, 0.002)
    assert np.all(np.abs(accel).max(axis=0) <= weak.accel_deg_s2 * 1.01)


def test_joints_a_turn_away_from_the_motion_are_refused():
    plan = arm_plan("abb_irb2400", CELL)
    waypoints = list(plan.waypoints)
    turned = list(waypoints[2].joints)
    turned[5] += 360.0
    waypoints[2] = replace(waypoints[2], joints=tuple(turned))
    with pytest.raises(MotionError, match=r"point 2 \(p2\): .*joint 6.*a turn away"):
        arm_of(replace(plan, waypoints=tuple(waypoints)))


def test_joints_on_another_branch_are_refused():
    plan = arm_plan("abb_irb2400", CELL)
    other = arm_plan("abb_irb2400", CELL, slot=4)  # the wrist flipped
    waypoints = plan.waypoints[:3] + other.waypoints[3:]
    with pytest.raises(MotionError, match=r"point 3 \(p3\): .*branch front up flip.*MoveL"):
        arm_of(replace(plan, waypoints=waypoints))


def test_joints_of_another_tool_are_refused_where_they_are():
    plan = arm_plan("abb_irb2400", CELL)
    with pytest.raises(PlanFileError, match=r"waypoints\[0\].joints: .*150.000 mm from the "
                                            r"point p0 \(another arm, base or tool"):
        arm_model_of(plan, ArmSetup(arm_by_name("abb_irb2400"),
                                    tool=Frame(np.array([0.0, 0.0, 150.0]))))
    with pytest.raises(PlanFileError, match=r"waypoints\[1\].joints: required with an arm"):
        arm_model_of(replace(plan, waypoints=(plan.waypoints[0],
                                              replace(plan.waypoints[1], joints=None))))


def test_a_base_and_a_tool_place_the_arm():
    setup = ArmSetup(arm_by_name("abb_irb2400"),
                     base=Frame(np.array([200.0, -100.0, 50.0]), (0.9659258, 0.0, 0.0, 0.2588190)),
                     tool=Frame(np.array([0.0, 30.0, 150.0])))
    cell = CELL + [200.0, -100.0, -100.0]
    plan = arm_plan("abb_irb2400", cell, setup=setup)
    arm = plan_arm_trajectory(plan, arm_model_of(plan, setup))
    t = np.linspace(0.0, arm.duration_s, 200)
    np.testing.assert_allclose(arm.kinematics.tcp(arm.joints_at(t))[:, :3, 3], arm.position_at(t),
                               rtol=0, atol=1e-6)
    np.testing.assert_allclose(arm.position_at(arm.arrival_s), cell, rtol=0, atol=1e-9)


# --- joint logs through forward kinematics, for every catalog arm ---------------------------


def opw_flange(arm, q_deg):
    """The OPW paper's forward kinematics (Brandstoetter, Angerer, Hofbaur 2014), written out."""
    p = arm.opw
    theta = np.radians(arm.sign_corrections * q_deg - arm.offsets_deg)
    t1, t2, t3, t4, t5, t6 = theta.T
    psi3 = np.arctan2(p.a2, p.c3)
    k = np.hypot(p.a2, p.c3)
    cx1 = p.c2 * np.sin(t2) + k * np.sin(t2 + t3 + psi3) + p.a1
    cy1 = p.b
    cz1 = p.c2 * np.cos(t2) + k * np.cos(t2 + t3 + psi3)
    centre = np.stack([cx1 * np.cos(t1) - cy1 * np.sin(t1), cx1 * np.sin(t1) + cy1 * np.cos(t1),
                       cz1 + p.c1], axis=1)
    r0c = Rotation.from_euler("ZY", np.stack([t1, t2 + t3], axis=1)).as_matrix()
    rce = Rotation.from_euler("ZYZ", np.stack([t4, t5, t6], axis=1)).as_matrix()
    rotation = r0c @ rce
    out = np.zeros((len(q_deg), 4, 4))
    out[:, :3, :3] = rotation
    out[:, :3, 3] = centre + p.c4 * rotation[:, :, 2]
    out[:, 3, 3] = 1.0
    return out


def dh_flange(arm, q_deg):
    """Standard DH, T_i = Rz(theta) Tz(d) Tx(a) Rx(alpha), written out."""
    q = np.radians(q_deg)
    out = np.tile(np.eye(4), (len(q), 1, 1))
    for i in range(6):
        a, d, alpha = arm.dh.a[i], arm.dh.d[i], np.radians(arm.dh.alpha_deg[i])
        link = np.zeros((len(q), 4, 4))
        ct, st_ = np.cos(q[:, i]), np.sin(q[:, i])
        link[:, 0] = np.stack([ct, -st_ * np.cos(alpha), st_ * np.sin(alpha), a * ct], axis=1)
        link[:, 1] = np.stack([st_, ct * np.cos(alpha), -ct * np.sin(alpha), a * st_], axis=1)
        link[:, 2, 1:] = [np.sin(alpha), np.cos(alpha), d]
        link[:, 3, 3] = 1.0
        out = out @ link
    return out


BASE = Frame(np.array([150.0, -40.0, 300.0]), (0.9238795, 0.0, 0.0, 0.3826834))  # 45 deg about z
TOOL = Frame(np.array([10.0, 0.0, 120.0]), (0.9659258, 0.2588190, 0.0, 0.0))   # 30 deg about x


@pytest.mark.parametrize("name", arm_names())
def test_joint_logs_through_forward_kinematics_for_every_arm(name):
    arm = arm_by_name(name)
    rng = np.random.default_rng(7)
    joints = rng.uniform(np.maximum(arm.lower_deg, -170), np.minimum(arm.upper_deg, 170),
                         (40, 6))
    joints[0] = 0.0  # the zero pose among them
    times = np.arange(40) * 0.004
    header = "time,j1,j2,j3,j4,j5,j6\n"
    degrees = header + "".join(",".join(f"{v:.9f}" for v in [t, *q]) + "\n"
                               for t, q in zip(times, joints))
    radians = header + "".join(",".join(f"{v:.12f}" for v in [t, *np.radians(q)]) + "\n"
                               for t, q in zip(times, joints))
    model = JointModel.of_arm(ArmModel(ArmSetup(arm, BASE, TOOL), joint_dynamics(arm)))
    flange = opw_flange(arm, joints) if arm.opw is not None else dh_flange(arm, joints)
    expected = BASE.matrix @ flange @ TOOL.matrix
    for text, units in ((degrees, "deg"), (radians, "rad")):
        trace = with_tcp(read_log_text(text, f"{name}.csv", units=parse_units(units)),
                         model.tcp_from_joints)
        np.testing.assert_allclose(trace.joints_deg, joints, rtol=0, atol=1e-7)
        np.testing.assert_allclose(trace.positions_mm, expected[:, :3, 3], rtol=0, atol=1e-5)
        rotations = Rotation.from_quat(trace.orientations, scalar_first=True)
        error = (rotations.inv() * Rotation.from_matrix(expected[:, :3, :3])).magnitude()
        assert np.degrees(error).max() < 1e-6


# --- property: random arm plans -------------------------------------------------------------

OPW_ARMS = [n for n in arm_names() if arm_by_name(n).opw is not None]


@st.composite
def arm_cells(draw):
    name = draw(st.sampled_from(OPW_ARMS))
    arm = arm_by_name(name)
    reach = arm.reach_mm - arm.opw.c1
    seed = draw(st.integers(0, 2**31))
    rng = np.random.default_rng(seed)
    count = draw(st.integers(2, 5))
    radius = rng.uniform(0.35, 0.7, count) * reach
    angle = rng.uniform(-0.8, 0.8, count)
    height = arm.opw.c1 + rng.uniform(-0.3, 0.4, count) * reach
    points = np.column_stack([radius * np.cos(angle), radius * np.sin(angle), height])
    orientations = tilted(count, draw(st.sampled_from([0.0, 20.0, 45.0])), seed)
    speed = draw(st.sampled_from(["v200", "v1000", "v3000"]))
    zone = draw(st.sampled_from(["fine", "z10", "z50"]))
    acceleration = draw(st.sampled_from([2000.0, 8000.0]))
    return name, points, orientations, speed, zone, acceleration


@pytest.mark.slow
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.filter_too_much])
@given(arm_cells())
def test_property_the_arm_keeps_its_limits_and_reaches_every_point(cell):
    name, points, orientations, speed, zone, acceleration = cell
    try:
        plan = arm_plan(name, points, orientations, speed=speed, zone=zone,
                        acceleration=acceleration)
        arm = arm_of(plan)
    except (NotFollowable, MotionError):
        assume(False)
    tcp = ideal_trajectory(plan)
    event("the arm slows some move down" if arm.limits else "the arm keeps the programmed pace")
    # Never faster than programmed; never beyond a joint's speed or acceleration.
    assert np.all(np.diff(arm.arrival_s) >= np.diff(tcp.arrival_s) - 1e-9)
    _, q, speed_deg_s, accel = finite_rates(arm.kinematics, arm, 0.002)
    assert np.all(np.abs(speed_deg_s).max(axis=0) <= arm.dynamics.speed_deg_s)
    assert np.all(np.abs(accel).max(axis=0) <= arm.dynamics.accel_deg_s2 * 1.02)
    # Every point reached: the plan's joints at each stop, the corner's distance at a zone.
    at_points = arm.position_at(arm.arrival_s)
    np.testing.assert_allclose(np.linalg.norm(at_points - points, axis=1), tcp.closest_mm,
                               rtol=0, atol=1e-6)
    planned = np.array([w.joints for w in plan.waypoints])
    stops = tcp.radii_mm == 0
    np.testing.assert_allclose(arm.joints_at(arm.arrival_s[stops]), planned[stops], rtol=0,
                               atol=1e-5)


def test_a_dh_arm_follows_its_plan_too():
    """The UR5e (DH, IK-Geo): the plan's joints made here by IK, each the previous' nearest winding."""
    from robtest.arm.kinematics import ArmKinematics, pose_matrices
    from robtest.check.simulate import parse_fault, simulation
    from robtest.check.compare import check_execution
    from robtest.check.jointpath import joint_model_of
    from robtest.plan import Plan, Waypoint
    from robtest.scene.model import ProgramSpec, SearchSpec

    kin = ArmKinematics(arm_by_name("ur5e"))
    points = np.array([[400, -200, 300], [400, 200, 300], [300, 0, 500], [450, -100, 250.0]])
    down = np.tile([0.0, 1.0, 0.0, 0.0], (4, 1))
    joints = kin.solve(pose_matrices(points, down))[:, 0]
    for k in range(1, len(joints)):
        joints[k] = joints[k - 1] + wrap_deg(joints[k] - joints[k - 1])
    waypoints = tuple(Waypoint(f"p{i}", tuple(p), tuple(o), tuple(q))
                      for i, (p, o, q) in enumerate(zip(points, down, joints)))
    plan = Plan("ur", "feasible", None, None, tuple(w.name for w in waypoints), waypoints,
                ProgramSpec(speed="v500"), SearchSpec(), arm="ur5e")
    model = joint_model_of(plan)
    clean = simulation(plan).trace
    np.testing.assert_allclose(model.tcp_from_joints(clean.joints_deg)[0], clean.positions_mm,
                               rtol=0, atol=1e-6)
    assert check_execution(plan, clean, joint_model=model).passed
    offset = simulation(plan, [parse_fault("joint-offset:3:2")]).trace
    report = check_execution(plan, offset, joint_model=model)
    assert {name for m in report.moves for name in m.failed} == {"joint_position"}
