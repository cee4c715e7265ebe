"""IK round trips, free-axis targets, whole-body (planar base) mode and the grasp helpers."""

import math

import numpy as np
import pytest

from robots import RobotError, load_robot
from robots.body import Pose2D

ROBOTS = ["hsr", "justina", "tiago"]


def _random_targets(robot, n, seed):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        q = {j: rng.uniform(*robot.limits(j)) for j in robot.group_joints}
        yield q, robot.frame_pose(robot.profile.grasp_frame, q)


def _errors(pose, target):
    perr = np.linalg.norm(pose[:3, 3] - target[:3, 3])
    cos = (np.trace(pose[:3, :3].T @ target[:3, :3]) - 1) / 2
    return perr, math.acos(max(-1.0, min(1.0, cos)))


@pytest.mark.parametrize("name", ROBOTS)
def test_round_trip_random_reachable_targets(name):
    robot = load_robot(name)
    solved = 0
    for _, target in _random_targets(robot, 50, seed=11):
        res = robot.solve_ik(target)
        assert set(res.joints) >= set(robot.group_joints)
        assert robot.within_limits(res.joints)
        perr, oerr = _errors(robot.frame_pose(robot.profile.grasp_frame, res.joints), target)
        if res.success:
            solved += 1
            assert perr < 1e-3 and oerr < math.radians(1)
            assert res.position_error == pytest.approx(perr, abs=1e-6)
        else:
            assert res.message
    assert solved >= 49


def test_hsr_result_includes_the_coupled_torso():
    robot = load_robot("hsr")
    target = robot.frame_pose("hand_grasp_center", {"arm_lift_joint": 0.4, "arm_flex_joint": -1.0})
    res = robot.solve_ik(target)
    assert res.success
    assert res.joints["torso_lift_joint"] == pytest.approx(0.5 * res.joints["arm_lift_joint"])


def test_seed_is_used_and_other_joints_keep_seed_values():
    robot = load_robot("tiago")
    q = dict(robot.named_pose("pregrasp_high"))
    target = robot.frame_pose(robot.profile.grasp_frame, q)
    res = robot.solve_ik(target, seed=q)
    assert res.success and res.attempts == 1 and res.iterations <= 2
    # solving only the arm: the torso keeps the seed's value
    target2 = target.copy()
    target2[2, 3] -= 0.03
    res2 = robot.solve_ik(target2, seed=q, joints=robot.profile.planning_groups.arm)
    assert res2.success and "torso_lift_joint" not in res2.joints
    pose = robot.frame_pose(robot.profile.grasp_frame, {**q, **res2.joints})
    assert np.linalg.norm(pose[:3, 3] - target2[:3, 3]) < 1e-3


@pytest.mark.parametrize("name", ["justina", "tiago"])
def test_free_axis_top_down(name):
    """A top-down grasp whose yaw about the approach axis is free."""
    robot = load_robot(name)
    axis = np.array(robot.profile.grasp_approach_axis)
    rng = np.random.default_rng(3)
    for _ in range(10):
        target = np.eye(4)
        yaw = rng.uniform(-math.pi, math.pi)
        target[:3, :3] = robot.grasp_rotation([0, 0, -1], [math.cos(yaw), math.sin(yaw), 0])
        y0 = 0.2 if name == "justina" else 0.0
        target[:3, 3] = [rng.uniform(0.35, 0.5), y0 + rng.uniform(-0.1, 0.1), rng.uniform(0.8, 0.9)]
        res = robot.solve_ik(target, free_axis=axis)
        assert res.success, res.message
        pose = robot.frame_pose(robot.profile.grasp_frame, res.joints)
        assert np.linalg.norm(pose[:3, 3] - target[:3, 3]) < 1e-3
        approach = pose[:3, :3] @ axis
        assert approach @ np.array([0, 0, -1.0]) > math.cos(math.radians(1))


@pytest.mark.parametrize("name", ROBOTS)
def test_planar_base_reaches_a_far_target(name):
    robot = load_robot(name)
    start = Pose2D(0.5, -0.2, 0.3)
    target = np.eye(4)  # in the frame in which the base starts at `start`: 1.5 m ahead of it, top-down
    target[:3, :3] = robot.grasp_rotation([0, 0, -1], [0, 1, 0])
    target[:3, 3] = start.transform_point([1.5, 0.0, 0.0]) + [0, 0, 0.82]
    res = robot.solve_ik(target, base="planar", base_seed=start, free_axis=robot.profile.grasp_approach_axis)
    assert res.success, res.message
    assert res.base is not None
    world = res.base.matrix() @ robot.frame_pose(robot.profile.grasp_frame, res.joints)
    assert np.linalg.norm(world[:3, 3] - target[:3, 3]) < 1e-3
    assert np.hypot(res.base.x - start.x, res.base.y - start.y) > 0.5  # the base had to move
    # base bounds are respected
    bounds = ((res.base.x - 0.05, res.base.x + 0.05), (-5, 5), (-math.pi, math.pi))
    res2 = robot.solve_ik(
        target,
        base="planar",
        base_seed=start,
        free_axis=robot.profile.grasp_approach_axis,
        base_bounds=bounds,
    )
    assert res2.success
    assert bounds[0][0] - 1e-9 <= res2.base.x <= bounds[0][1] + 1e-9


@pytest.mark.parametrize("name", ROBOTS)
def test_the_arm_reach_bounds_every_configuration_and_is_tight(name):
    robot = load_robot(name)
    reach = robot.arm_reach
    points = np.array([t[:3, 3] for _, t in _random_targets(robot, 2000, seed=4)])
    assert not reach.beyond(points).any(), "no configuration puts the hand outside the bound"
    up = reach.high + [0.0, 0.0, reach.radius + 0.01]  # straight above the highest shoulder
    assert reach.beyond([up, reach.low + [0.0, 0.0, -reach.radius - 0.01]]).all()
    assert not robot.solve_ik(np.block([[np.eye(3), up[:, None]], [0, 0, 0, 1]])).success
    assert reach.distance(points).max() > reach.radius - 0.05, "the bound is close: some configuration nears it"


@pytest.mark.parametrize("name", ROBOTS)
def test_a_base_move_widens_the_arm_reach_sideways_only(name):
    reach = load_robot(name).arm_reach
    rng = np.random.default_rng(9)
    points = np.array([t[:3, 3] for _, t in _random_targets(load_robot(name), 500, seed=5)])
    turn = rng.uniform(0, 2 * np.pi, len(points))
    moved = points + 0.3 * rng.uniform(0, 1, (len(points), 1)) * np.c_[np.cos(turn), np.sin(turn), 0 * turn]
    assert not reach.beyond(moved, horizontal=0.3).any(), "the hand's poses after a base move of up to 0.3 m"
    below = reach.low + [0.0, 0.0, -reach.radius - 0.01]
    assert reach.beyond([below], horizontal=5.0).all(), "no base move lowers the shoulder"
    side = (reach.low + reach.high) / 2 + [reach.radius + 0.31, 0.0, 0.0]
    assert reach.beyond([side], horizontal=0.3).all() and not reach.beyond([side], horizontal=0.33).any()


def test_unreachable_target_fails_cleanly():
    robot = load_robot("hsr")
    target = np.eye(4)
    target[:3, 3] = [3.0, 0, 1.0]
    res = robot.solve_ik(target, restarts=2)
    assert not res.success and not res
    assert "no solution" in res.message
    assert robot.within_limits(res.joints)


def test_bad_ik_arguments():
    robot = load_robot("hsr")
    with pytest.raises(RobotError, match="rotation"):
        robot.solve_ik(np.diag([2.0, 1, 1, 1]))
    with pytest.raises(RobotError, match="base must be"):
        robot.solve_ik(np.eye(4), base="flying")
    with pytest.raises(RobotError, match="no frame"):
        robot.solve_ik(np.eye(4), frame="nope")
    with pytest.raises(RobotError, match="follows"):
        robot.solve_ik(np.eye(4), joints=["torso_lift_joint"])


@pytest.mark.parametrize("name", ROBOTS)
def test_grasp_rotation_axes(name):
    robot = load_robot(name)
    rot = robot.grasp_rotation([0, 0, -1], [1, 1, 0.3])  # the closing hint need not be orthogonal
    assert np.allclose(rot.T @ rot, np.eye(3)) and np.linalg.det(rot) == pytest.approx(1)
    assert np.allclose(rot @ robot.profile.grasp_approach_axis, [0, 0, -1])
    assert np.allclose(rot @ robot.profile.grasp_closing_axis, np.array([1, 1, 0]) / math.sqrt(2))
    with pytest.raises(RobotError, match="parallel"):
        robot.grasp_rotation([0, 0, 1], [0, 0, 2])


@pytest.mark.parametrize("name", ROBOTS)
def test_gripper_opening_matches_pad_geometry(name):
    """Profile's opening model agrees with the distance between the finger pads' inner faces in the URDF."""
    robot = load_robot(name)
    g = robot.profile.gripper
    closing = np.array(robot.profile.grasp_closing_axis)
    for width in (g.min_opening, 0.05, g.max_opening):
        q = robot.gripper_joint_values(width)
        poses = robot.frame_poses([*g.finger_pad_links, robot.profile.grasp_frame], q)
        grasp = poses[robot.profile.grasp_frame]
        a, b = (np.linalg.inv(grasp) @ poses[link] for link in g.finger_pad_links)
        gap = abs((a[:3, 3] - b[:3, 3]) @ closing)
        assert gap == pytest.approx(width, abs=1e-6)
        assert abs((a[:3, 3] + b[:3, 3]) @ closing) < 1e-6  # the grasp frame sits midway between the pads
        assert robot.gripper_opening(q) == pytest.approx(width)


@pytest.mark.parametrize("name", ROBOTS)
def test_named_poses(name):
    robot = load_robot(name)
    for pose in ("home", "carry", "look_at_table", "pregrasp_high"):
        q = robot.named_pose(pose)
        assert robot.within_limits(q)
    with pytest.raises(RobotError, match="known poses: .*home"):
        robot.named_pose("dance")
    # looking at the table: the optical axis points down and forward at a table 0.6-0.9 m ahead
    cam = robot.camera_pose(robot.named_pose("look_at_table"))
    z = cam[:3, 2]
    t = (0.75 - cam[2, 3]) / z[2]
    assert 0.6 <= cam[0, 3] + t * z[0] <= 0.9


def test_camera_intrinsics():
    robot = load_robot("hsr")
    k = robot.camera_intrinsics()
    assert (k.width, k.height) == (640, 480)
    assert k.fx == pytest.approx(320 / math.tan(1.047 / 2))


def test_joint_speeds_let_the_fast_arm_do_a_short_move_instead_of_the_slow_torso():
    tiago = load_robot("tiago")  # torso 0.07 m/s, arm joints 1.8-4.6 rad/s
    seed = tiago.named_pose("pregrasp_high")
    target = tiago.frame_pose(tiago.profile.grasp_frame, seed).copy()
    target[2, 3] += 0.05  # 5 cm straight up
    plain = tiago.solve_ik(target, seed=seed)
    timed = tiago.solve_ik(target, seed=seed, joint_speeds=tiago.profile.velocity_limits)
    assert plain.success and timed.success
    assert abs(timed.joints["torso_lift_joint"] - seed["torso_lift_joint"]) < 0.2 * abs(
        plain.joints["torso_lift_joint"] - seed["torso_lift_joint"]
    )
    reached = tiago.frame_pose(tiago.profile.grasp_frame, {**seed, **timed.joints})
    assert np.linalg.norm(reached[:3, 3] - target[:3, 3]) < 1e-3
