"""SimBody controllers on the small test robot: arm, head, base, gripper, camera, assisted grasp, faults.

One pybullet client for the module: floor, a table (the obstacle) whose front edge is at x = 0.8, and the test
robot. Every test starts from the robot placed at the origin in its home pose.
"""

from __future__ import annotations

import math
from dataclasses import astuple

import numpy as np
import pybullet as p
import pytest
from simbody_grasping import DT, run, step
from simbody_scene import make_scene
from simbody_testbot import PROFILE, load_testbot

from executive.clock import SimClock
from robots import Robot, load_profile
from robots.body import Body, CameraFrame, MotionStatus, Pose2D
from world.faults import FaultInjector, FaultsSpec
from world.grasp import check_grasp
from world.robot_spawn import spawn_robot
from world.sim_body import SimBody

HOME = {
    "arm_lift_joint": 0.3,
    "arm_extend_joint": 0.0,
    "wrist_roll_joint": 0.0,
    "wrist_flex_joint": 0.0,
    "head_pan_joint": 0.0,
    "head_tilt_joint": 0.0,
    "hand_l_finger_joint": 0.05,
    "hand_r_finger_joint": 0.05,
}


class FakeSensor:
    """Records what it was asked to render; returns a frame, or None when `drop` is set."""

    def __init__(self) -> None:
        self.calls = []
        self.drop = False

    def render(self, camera_pose_world, intrinsics, near, far):
        self.calls.append((np.array(camera_pose_world), intrinsics, near, far))
        if self.drop:
            return None
        rgb = np.zeros((intrinsics.height, intrinsics.width, 3), np.uint8)
        depth = np.full((intrinsics.height, intrinsics.width), 1.5, np.float32)
        return rgb, depth


@pytest.fixture(scope="module")
def world():
    scene = make_scene(table_center=(1.2, 0.0), table_size=(0.8, 1.2))
    robot = load_testbot()
    spawned = spawn_robot(scene.client, robot, Pose2D(0.0, 0.0, 0.0))
    clock = SimClock()
    sensor = FakeSensor()
    body = SimBody(
        scene.client,
        robot,
        spawned,
        sensor,
        clock,
        [scene.table],
        np.random.default_rng(7),
        None,
        ignore_grasp=[scene.floor],
    )
    yield scene, robot, body, clock, sensor
    p.disconnect(scene.client)


@pytest.fixture
def bot(world):
    """The module's robot, placed at the origin in its home pose, nothing running, nothing held."""
    scene, robot, body, clock, sensor = world
    place(body, Pose2D(0.0, 0.0, 0.0), HOME)
    body.faults = None
    sensor.calls.clear()
    sensor.drop = False
    yield scene, robot, body, clock, sensor
    body.stop_all()
    body._grasp.release()


def place(body: SimBody, base: Pose2D, joints: dict) -> None:
    """Test set-up: put the robot somewhere at rest (no motion; never done during a trial)."""
    body.stop_all()
    body._grasp.release()
    body.spawned.set_base_pose(base)
    q = dict(joints)
    q["torso_lift_joint"] = 0.5 * q.get("arm_lift_joint", 0.0)
    for name, value in q.items():
        p.resetJointState(
            body.spawned.body_id, body.spawned.joints[name].index, value, 0.0, physicsClientId=body.client
        )
    body._servo.hold(body.spawned.joints)


def box(scene, size, pos, mass=0.1) -> int:
    col = p.createCollisionShape(p.GEOM_BOX, halfExtents=[s / 2 for s in size], physicsClientId=scene.client)
    body = p.createMultiBody(mass, col, -1, basePosition=pos, physicsClientId=scene.client)
    p.changeDynamics(body, -1, lateralFriction=0.5, physicsClientId=scene.client)
    return body


def arm_goal(body, **joints) -> dict:
    out = {
        n: body.joint_positions()[n]
        for n in ("arm_lift_joint", "arm_extend_joint", "wrist_roll_joint", "wrist_flex_joint")
    }
    out.update(joints)
    return out


# ---------------------------------------------------------------------------------------------------- protocol
def test_implements_the_body_protocol(bot):
    _, _, body, clock, _ = bot
    assert isinstance(body, Body)
    step(body, clock, 3)
    assert body.time() == pytest.approx(clock.now())
    q = body.joint_positions()
    assert set(q) == set(body.spawned.joints)
    assert q["arm_lift_joint"] == pytest.approx(0.3, abs=1e-3)
    assert body.odometry() == Pose2D(0.0, 0.0, 0.0)


# --------------------------------------------------------------------------------------------------------- arm
def test_arm_follows_waypoints_under_velocity_limits_with_coupled_torso(bot):
    _, robot, body, clock, _ = bot
    waypoints = [
        arm_goal(body, arm_lift_joint=0.5, arm_extend_joint=0.2),
        arm_goal(body, arm_lift_joint=0.45, arm_extend_joint=0.3, wrist_roll_joint=1.2, wrist_flex_joint=-0.8),
    ]
    m = body.arm.follow(waypoints)
    limits = robot.profile.velocity_limits
    peak = dict.fromkeys(limits, 0.0)
    coupling_error = 0.0
    passed_first = False
    for _ in range(int(8.0 / DT)):
        if m.status is not MotionStatus.RUNNING:
            break
        step(body, clock)
        q, qd = body.joint_positions(), body.joint_velocities()
        for name in peak:
            peak[name] = max(peak[name], abs(qd[name]))
        coupling_error = max(coupling_error, abs(q["torso_lift_joint"] - 0.5 * q["arm_lift_joint"]))
        passed_first |= abs(q["arm_lift_joint"] - 0.5) < 0.005
    assert m.status is MotionStatus.SUCCEEDED, m.message
    q = body.joint_positions()
    for name, value in waypoints[-1].items():
        assert q[name] == pytest.approx(value, abs=0.01), name
    assert passed_first, "the arm did not go through the first waypoint"
    for name, limit in limits.items():
        assert peak[name] <= 1.05 * limit + 1e-3, f"{name} moved at {peak[name]:.3f} > {limit}"
    assert peak["wrist_roll_joint"] > 0.8 * limits["wrist_roll_joint"], "the slowest joint sets the pace"
    assert coupling_error < 0.01


def test_speed_scale_slows_the_arm(bot):
    _, _, body, clock, _ = bot
    start = clock.now()
    run(body, body.arm.follow([arm_goal(body, arm_extend_joint=0.3)]), clock)
    full = clock.now() - start
    start = clock.now()
    m = body.arm.follow([arm_goal(body, arm_extend_joint=0.0)], speed_scale=0.5)
    run(body, m, clock)
    assert m.status is MotionStatus.SUCCEEDED
    assert clock.now() - start == pytest.approx(2 * full, rel=0.15)


def test_a_line_of_waypoints_is_followed_without_stopping(bot):
    _, robot, body, clock, _ = bot
    line = [arm_goal(body, arm_extend_joint=0.04 * k, arm_lift_joint=0.3 + 0.02 * k) for k in range(1, 11)]
    start = clock.now()
    m = body.arm.follow(line)
    slowest_midway = math.inf
    while m.status is MotionStatus.RUNNING:
        step(body, clock)
        q, qd = body.joint_positions(), body.joint_velocities()
        if 0.1 < q["arm_extend_joint"] < 0.3:
            slowest_midway = min(slowest_midway, qd["arm_extend_joint"])
    assert m.status is MotionStatus.SUCCEEDED
    one_leg = 0.4 / robot.profile.velocity_limits["arm_extend_joint"] / 0.8  # the same motion as one waypoint
    assert clock.now() - start < one_leg + 0.3
    assert slowest_midway > 0.9 * robot.profile.velocity_limits["arm_extend_joint"]
    assert body.joint_positions()["arm_extend_joint"] == pytest.approx(0.4, abs=0.003)


def test_cancel_leaves_the_arm_still(bot):
    _, _, body, clock, _ = bot
    m = body.arm.follow([arm_goal(body, arm_lift_joint=0.65, arm_extend_joint=0.4, wrist_roll_joint=2.0)])
    step(body, clock, 120)
    assert m.status is MotionStatus.RUNNING
    at_cancel = body.joint_positions()
    m.cancel()
    assert m.status is MotionStatus.CANCELLED
    step(body, clock, 36)  # a moving joint needs a few steps to stop
    before = body.joint_positions()
    step(body, clock, 120)
    after, qd = body.joint_positions(), body.joint_velocities()
    for name in ("arm_lift_joint", "arm_extend_joint", "wrist_roll_joint", "torso_lift_joint"):
        assert abs(before[name] - at_cancel[name]) < 0.03, f"{name} ran on after the cancel"
        assert abs(after[name] - before[name]) < 1e-3, name
        assert abs(qd[name]) < 1e-2, name
    assert not body.busy()


def test_a_new_command_supersedes_the_running_one(bot):
    _, _, body, clock, _ = bot
    first = body.arm.follow([arm_goal(body, arm_extend_joint=0.4)])
    step(body, clock, 30)
    second = body.arm.follow([arm_goal(body, arm_extend_joint=0.1)])
    assert first.status is MotionStatus.CANCELLED and "superseded" in first.message
    run(body, second, clock)
    assert second.status is MotionStatus.SUCCEEDED
    assert body.joint_positions()["arm_extend_joint"] == pytest.approx(0.1, abs=0.005)


@pytest.mark.parametrize(
    ("command", "words"),
    [
        (lambda b: b.arm.follow([{"elbow": 0.1}]), "'elbow'"),
        (lambda b: b.arm.follow([{"arm_extend_joint": 0.9}]), "outside its limits"),
        (lambda b: b.arm.follow([{"torso_lift_joint": 0.1}]), "follows arm_lift_joint"),
        (lambda b: b.arm.follow([{"head_pan_joint": 0.1}]), "not an arm or torso joint"),
        (lambda b: b.arm.follow([]), "no waypoints"),
        (lambda b: b.arm.follow([{"arm_extend_joint": 0.1}], speed_scale=0.0), "speed_scale"),
        (lambda b: b.arm.follow([{"arm_extend_joint": float("nan")}]), "not finite"),
        (lambda b: b.head.look(0.0, 2.0), "head_tilt_joint"),
        (lambda b: b.gripper.open(0.5), "width"),
        (lambda b: b.base.move_to(Pose2D(float("inf"), 0.0, 0.0)), "not finite"),
    ],
)
def test_bad_commands_fail_at_once_with_a_message(bot, command, words):
    _, _, body, _, _ = bot
    m = command(body)
    assert m.status is MotionStatus.FAILED
    assert words in m.message


def test_arm_blocked_by_the_table_fails_and_stays_still(bot):
    _, _, body, clock, _ = bot
    place(body, Pose2D(0.3, 0.0, 0.0), {**HOME, "arm_lift_joint": 0.6, "arm_extend_joint": 0.3})
    # The hand is over the table (x = 0.9); going down drives the fingers into the table top.
    m = body.arm.follow([arm_goal(body, arm_lift_joint=0.3)])
    run(body, m, clock)
    assert m.status is MotionStatus.FAILED and "blocked" in m.message, m.message
    lift = body.joint_positions()["arm_lift_joint"]
    assert lift > 0.5  # stopped at the table: fingertips at 0.75 m need a lift of about 0.55
    step(body, clock, 120)
    assert body.joint_positions()["arm_lift_joint"] == pytest.approx(lift, abs=2e-3)


def test_arm_pushes_an_object(bot):
    scene, _, body, clock, _ = bot
    place(
        body,
        Pose2D(0.3, 0.0, 0.0),
        {**HOME, "arm_lift_joint": 0.55, "hand_l_finger_joint": 0.0, "hand_r_finger_joint": 0.0},
    )
    obj = box(scene, (0.05, 0.05, 0.05), (0.95, 0.0, 0.776), mass=0.2)
    try:
        step(body, clock, 24)
        m = body.arm.follow([arm_goal(body, arm_extend_joint=0.45)])
        run(body, m, clock)
        x = p.getBasePositionAndOrientation(obj, physicsClientId=scene.client)[0][0]
        assert x > 1.0, "the hand went through the object instead of pushing it"
    finally:
        p.removeBody(obj, physicsClientId=scene.client)


# -------------------------------------------------------------------------------------------------------- head
def test_head_look_and_camera_pose(bot):
    _, robot, body, clock, sensor = bot
    body.spawned.set_base_pose(Pose2D(0.1, -0.2, 0.3))
    m = body.head.look(0.4, -0.7)
    run(body, m, clock)
    assert m.status is MotionStatus.SUCCEEDED
    q = body.joint_positions()
    assert q["head_pan_joint"] == pytest.approx(0.4, abs=0.01)
    assert q["head_tilt_joint"] == pytest.approx(-0.7, abs=0.01)
    frame = body.camera.capture()
    assert isinstance(frame, CameraFrame)
    expected = robot.frame_pose("camera_optical_frame", q)
    np.testing.assert_allclose(frame.camera_pose, expected, atol=1e-9)
    world_pose, intrinsics, near, far = sensor.calls[-1]
    np.testing.assert_allclose(world_pose, Pose2D(0.1, -0.2, 0.3).matrix() @ expected, atol=1e-9)
    assert (intrinsics.width, intrinsics.height, near, far) == (64, 48, 0.1, 4.0)
    assert frame.rgb.shape == (48, 64, 3) and frame.stamp == pytest.approx(clock.now())
    assert world_pose[2, 2] < -0.5, "tilting down must point the optical axis down"
    sensor.drop = True
    assert body.camera.capture() is None


# -------------------------------------------------------------------------------------------------------- base
def _sample_base(body, clock, m, limit=20.0):
    poses = [body.odometry()]
    for _ in range(int(limit / DT)):
        if m.status is not MotionStatus.RUNNING:
            break
        step(body, clock)
        poses.append(body.odometry())
    return poses


def test_holonomic_base_moves_straight_with_simultaneous_yaw(bot):
    _, robot, body, clock, _ = bot
    goal = Pose2D(-0.4, 0.3, 0.8)
    m = body.base.move_to(goal)
    poses = _sample_base(body, clock, m)
    assert m.status is MotionStatus.SUCCEEDED, m.message
    assert astuple(body.odometry()) == pytest.approx(astuple(goal))
    length = math.hypot(goal.x, goal.y)
    for a in poses:
        s = (a.x * goal.x + a.y * goal.y) / length**2  # progress along the line
        assert abs(a.x * goal.y - a.y * goal.x) / length < 1e-6, "left the straight line"
        assert a.yaw == pytest.approx(s * goal.yaw, abs=1e-6), "yaw and translation not simultaneous"
    base = robot.profile.base
    for a, b in zip(poses, poses[1:], strict=False):
        v = math.hypot(b.x - a.x, b.y - a.y) / DT
        assert v <= base.max_linear_velocity + 1e-6
        # In the robot's frame the velocity stays inside the vx / vy ellipse.
        c, s = math.cos(-a.yaw), math.sin(-a.yaw)
        vx, vy = (c * (b.x - a.x) - s * (b.y - a.y)) / DT, (s * (b.x - a.x) + c * (b.y - a.y)) / DT
        assert (vx / base.max_linear_velocity) ** 2 + (vy / base.max_lateral_velocity) ** 2 <= 1.0 + 1e-3
        assert abs(b.yaw - a.yaw) / DT <= base.max_angular_velocity + 1e-6


def test_move_relative_is_in_the_robot_frame(bot):
    _, _, body, clock, _ = bot
    body.spawned.set_base_pose(Pose2D(-0.5, 0.0, math.pi / 2))
    m = body.base.move_relative(0.2, 0.1, -0.3)
    run(body, m, clock)
    assert m.status is MotionStatus.SUCCEEDED
    o = body.odometry()
    assert (o.x, o.y, o.yaw) == pytest.approx((-0.6, 0.2, math.pi / 2 - 0.3), abs=1e-9)


def test_base_stops_before_an_obstacle_and_can_back_off(bot):
    scene, _, body, clock, _ = bot
    m = body.base.move_to(Pose2D(1.0, 0.0, 0.0))  # through the table
    run(body, m, clock)
    assert m.status is MotionStatus.FAILED and "blocked" in m.message, m.message
    stop = body.odometry()
    closest = min(
        c[8] for c in p.getClosestPoints(body.spawned.body_id, scene.table, 0.05, physicsClientId=scene.client)
    )
    assert 0.0 <= closest <= body.collision_margin, "stopped inside the table or far before it"
    assert not p.getContactPoints(body.spawned.body_id, scene.table, physicsClientId=scene.client)
    step(body, clock, 60)
    assert body.odometry() == stop, "a blocked base must stay still"
    again = body.base.move_relative(0.05, 0.0, 0.0)
    run(body, again, clock)
    assert again.status is MotionStatus.FAILED, "it drove further into the margin"
    back = body.base.move_relative(-0.2, 0.0, 0.0)
    run(body, back, clock)
    assert back.status is MotionStatus.SUCCEEDED, back.message


def test_cancelled_base_stays_where_it_is(bot):
    _, _, body, clock, _ = bot
    m = body.base.move_to(Pose2D(-1.0, 0.0, 0.0))
    step(body, clock, 240)
    m.cancel()
    stop = body.odometry()
    assert -0.9 < stop.x < -0.05
    step(body, clock, 60)
    assert body.odometry() == stop and m.status is MotionStatus.CANCELLED


@pytest.fixture(scope="module")
def differential(world, tmp_path_factory):
    """The test robot with a differential base, far from the table."""
    scene = world[0]
    text = (
        PROFILE.read_text()
        .replace("type: holonomic", "type: differential")
        .replace("max_lateral_velocity: 0.2", "max_lateral_velocity: 0.0")
    )
    path = tmp_path_factory.mktemp("diff") / "testbot.yaml"
    path.write_text(text.replace("urdf: testbot.urdf", f"urdf: {PROFILE.parent / 'testbot.urdf'}"))
    robot = Robot(load_profile(path), PROFILE.parent / "testbot.urdf")
    spawned = spawn_robot(scene.client, robot, Pose2D(0.0, -4.0, 0.0))
    clock = SimClock()
    body = SimBody(scene.client, robot, spawned, None, clock, [scene.table])
    yield body, clock
    p.removeBody(spawned.body_id, physicsClientId=scene.client)


def test_differential_base_rotates_drives_rotates(differential):
    body, clock = differential
    start = body.odometry()
    goal = Pose2D(start.x + 0.3, start.y + 0.3, -0.5)
    m = body.base.move_to(goal)
    poses = _sample_base(body, clock, m)
    assert m.status is MotionStatus.SUCCEEDED
    assert astuple(body.odometry()) == pytest.approx(astuple(goal))
    headings = set()
    for a, b in zip(poses, poses[1:], strict=False):
        dx, dy = b.x - a.x, b.y - a.y
        if math.hypot(dx, dy) > 1e-9:
            sideways = -math.sin(a.yaw) * dx + math.cos(a.yaw) * dy
            assert abs(sideways) < 1e-9, "a differential base cannot move sideways"
            assert b.yaw == pytest.approx(a.yaw, abs=1e-9), "it turned while driving"
            headings.add(round(a.yaw, 6))
    assert headings == {round(math.pi / 4, 6)}
    back = body.base.move_relative(-0.2, 0.0, 0.0)  # straight back, no turning round
    poses = _sample_base(body, clock, back)
    assert back.status is MotionStatus.SUCCEEDED
    assert all(a.yaw == pytest.approx(-0.5) for a in poses)


# ----------------------------------------------------------------------------------------------------- gripper
def test_gripper_opening_follows_commands(bot):
    _, _, body, clock, _ = bot
    assert body.gripper.opening() == pytest.approx(0.1, abs=2e-3)
    m = body.gripper.open(0.04)
    run(body, m, clock)
    assert m.status is MotionStatus.SUCCEEDED
    assert body.gripper.opening() == pytest.approx(0.04, abs=2e-3)
    m = body.gripper.close()
    run(body, m, clock)
    assert m.status is MotionStatus.SUCCEEDED and m.message == "the fingers stopped at 0 mm"
    assert body.grasp_log[-1]["event"] == "missed"
    assert body.gripper.opening() < 0.003
    assert body.held_object() is None


def _grasp_pose(body, x, z_tip):
    """Testbot arm joints putting the grasp frame above (x, 0) with the pad tips at height z_tip (base at 0)."""
    # Wrist at x = 0.3 + extend, z = 0.35 + lift; pad tips 0.15 m below the wrist.
    return arm_goal(
        body, arm_extend_joint=x - 0.3, arm_lift_joint=z_tip + 0.15 - 0.35, wrist_roll_joint=0.0, wrist_flex_joint=0.0
    )


def _new_box(bot, mass=0.1, length=0.04) -> int:
    """The robot at x = 0.1 in its home pose and a box (`length` x 4 x 5 cm) on the table 0.75 m ahead of it."""
    scene, _, body, _, _ = bot
    place(body, Pose2D(0.1, 0.0, 0.0), HOME)
    return box(scene, (length, 0.04, 0.05), (0.85, 0.0, 0.775), mass)


def _pick_box(bot, obj: int):
    """Pre-grasp above the box, open, descend (pad tips 5 mm above the table), close."""
    _, _, body, clock, _ = bot
    step(body, clock, 12)
    run(body, [body.arm.follow([_grasp_pose(body, 0.75, 0.86)]), body.gripper.open(0.08)], clock)
    run(body, body.arm.follow([_grasp_pose(body, 0.75, 0.755)], speed_scale=0.5), clock)
    close = body.gripper.close()
    run(body, close, clock)
    return close


def test_assisted_grasp_holds_lifts_and_releases(bot):
    scene, _, body, clock, _ = bot
    obj = _new_box(bot, length=0.08)  # longer than the hand is wide: it leads when driven into the table
    try:
        close = _pick_box(bot, obj)
        assert close.message == "the fingers stopped at 40 mm" and body.held_object() == obj
        assert body.gripper.opening() == pytest.approx(0.04, abs=3e-3), "the fingers stop on the object"
        run(body, body.arm.follow([arm_goal(body, arm_lift_joint=0.65)]), clock)  # up by 9.5 cm
        z = p.getBasePositionAndOrientation(obj, physicsClientId=scene.client)[0][2]
        assert z > 0.775 + 0.08
        run(body, body.base.move_relative(-0.2, 0.1, 0.6), clock)  # carried along by the base
        assert body.held_object() == obj
        run(body, body.base.move_relative(0.0, 0.0, -0.6), clock)
        # Driving the held box into the table's side is stopped like the arm would be.
        run(body, body.arm.follow([arm_goal(body, arm_lift_joint=0.3)]), clock)  # below the table top
        m = body.base.move_relative(0.6, 0.0, 0.0)
        run(body, m, clock)
        assert m.status is MotionStatus.FAILED and "held object" in m.message, m.message
        assert not p.getContactPoints(obj, scene.table, physicsClientId=scene.client)
        m = body.gripper.open()
        assert body.held_object() is None, "opening releases at once"
        run(body, m, clock)
        step(body, clock, 240)
        z = p.getBasePositionAndOrientation(obj, physicsClientId=scene.client)[0][2]
        assert z < 0.1, "a released object falls under physics"
        assert [e["event"] for e in body.grasp_log[-2:]] == ["grasped", "released"]
    finally:
        p.removeBody(obj, physicsClientId=scene.client)


def test_while_held_the_constraint_stands_for_the_hands_contacts(bot):
    scene, _, body, clock, _ = bot
    obj = _new_box(bot)
    robot = body.spawned.body_id
    try:
        _pick_box(bot, obj)
        run(body, body.arm.follow([arm_goal(body, arm_lift_joint=0.65)]), clock)
        step(body, clock, 48)
        assert body.held_object() == obj and body._grasp.pads_touching()
        assert not p.getContactPoints(bodyA=robot, bodyB=obj, physicsClientId=scene.client)
        assert body.gripper.opening() == pytest.approx(0.04, abs=3e-3), "the fingers stay where the box stopped them"
    finally:
        p.removeBody(obj, physicsClientId=scene.client)


def test_a_released_object_collides_with_the_hand_again(bot):
    scene, _, body, clock, _ = bot
    obj = _new_box(bot)
    robot = body.spawned.body_id
    try:
        _pick_box(bot, obj)
        assert body.held_object() == obj
        body._grasp.release()  # as a slip would, with the fingers still on the box
        step(body, clock, 2)
        assert p.getContactPoints(bodyA=robot, bodyB=obj, physicsClientId=scene.client)
    finally:
        p.removeBody(obj, physicsClientId=scene.client)


def test_one_pad_on_a_fixed_object_is_no_grasp(bot):
    scene, _, body, clock, _ = bot
    place(body, Pose2D(0.1, 0.0, 0.0), HOME)
    # A fixed post between the pads, off-centre: the left pad stops on it, the right one closes on nothing.
    post = box(scene, (0.04, 0.02, 0.1), (0.85, 0.03, 0.80), mass=0.0)
    try:
        run(body, body.arm.follow([_grasp_pose(body, 0.75, 0.80)]), clock)
        m = body.gripper.close()
        run(body, m, clock)
        assert body.held_object() is None
        assert body.grasp_log[-1]["reason"] == "the two finger pads do not touch the same object"
        assert p.getNumConstraints(physicsClientId=scene.client) == 0
    finally:
        p.removeBody(post, physicsClientId=scene.client)


def test_proximity_alone_creates_no_constraint(bot):
    scene, _, body, clock, _ = bot
    place(body, Pose2D(0.1, 0.0, 0.0), HOME)
    obj = box(scene, (0.04, 0.04, 0.05), (0.85, 0.0, 0.775))
    try:
        step(body, clock, 12)
        run(body, [body.arm.follow([_grasp_pose(body, 0.75, 0.86)]), body.gripper.open(0.046)], clock)
        run(body, body.arm.follow([_grasp_pose(body, 0.75, 0.755)], speed_scale=0.5), clock)
        # The pads are 3 mm from the box on either side, not touching.
        pads = body._grasp.pad_links
        check = check_grasp(scene.client, body.spawned.body_id, pads, frozenset({scene.floor, scene.table}))
        assert not check.holds and check.reason == "no finger pad touches an object"
        assert p.getNumConstraints(physicsClientId=scene.client) == 0
    finally:
        p.removeBody(obj, physicsClientId=scene.client)


def test_the_grasp_force_is_bounded(bot):
    scene, _, body, clock, _ = bot
    obj = _new_box(bot, mass=10.0)  # 98 N, more than the 80 N the constraint may apply (40 N + the pads' friction)
    try:
        _pick_box(bot, obj)
        assert body.held_object() == obj
        run(body, body.arm.follow([arm_goal(body, arm_lift_joint=0.65)]), clock)
        step(body, clock, 48)
        assert body.held_object() is None
        assert body.grasp_log[-1]["event"] == "lost"
        assert p.getBasePositionAndOrientation(obj, physicsClientId=scene.client)[0][2] < 0.8
    finally:
        p.removeBody(obj, physicsClientId=scene.client)


def test_slip_fault_drops_the_object(bot):
    scene, _, body, clock, _ = bot
    obj = _new_box(bot)
    body.faults = FaultInjector(FaultsSpec(grasp_slip={"cutlery": 1.0}), np.random.default_rng(1))
    body.faults.object_class = {obj: "cutlery"}
    robot, hand = body.spawned.body_id, sorted(body._grasp.hand_links)

    def frictions():
        return [p.getDynamicsInfo(robot, link, physicsClientId=scene.client)[1] for link in hand]

    before = frictions()
    try:
        _pick_box(bot, obj)
        run(body, body.arm.follow([arm_goal(body, arm_lift_joint=0.65)]), clock)
        slippery = []
        for _ in range(int(3.5 / DT)):  # a slip fires at the close or within 3 s of the carry
            step(body, clock, 1)
            if body._slipping:
                slippery.append(max(frictions()))
        assert body.held_object() is None and any(e["event"] == "slipped" for e in body.grasp_log)
        assert slippery and max(slippery) == 0.0, "the hand loses its grip while the object slides out"
        assert body.faults.counts == {"grasp_slip": 1}
        assert p.getBasePositionAndOrientation(obj, physicsClientId=scene.client)[0][2] < 0.8
        assert p.getDynamicsInfo(obj, -1, physicsClientId=scene.client)[1] == pytest.approx(0.5), (
            "the object keeps its friction with the table"
        )
        step(body, clock, int(1.2 / DT))
        assert frictions() == pytest.approx(before), "the hand's friction comes back"
    finally:
        p.removeBody(obj, physicsClientId=scene.client)


def test_no_slip_for_other_classes(bot):
    scene, _, body, clock, _ = bot
    obj = _new_box(bot)
    body.faults = FaultInjector(FaultsSpec(grasp_slip={"cutlery": 1.0}), np.random.default_rng(1))
    body.faults.object_class = {obj: "dish"}
    try:
        _pick_box(bot, obj)
        run(body, body.arm.follow([arm_goal(body, arm_lift_joint=0.65)]), clock)
        step(body, clock, int(3.5 / DT))
        assert body.held_object() == obj
    finally:
        p.removeBody(obj, physicsClientId=scene.client)
