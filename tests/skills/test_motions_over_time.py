"""Skills against motions that take time, are halted part of the way, or fail: the fake body moves a step at
each poll, stops where it is when cancelled, and fails half-way when told to."""

from __future__ import annotations

import math

import pytest
from py_trees.common import Status

from robots import load_robot
from robots.body import MotionStatus, Pose2D
from skills.helpers import MoveArm
from skills.kinematics import arm_joints, joint_distance
from skills.navigation import NavigateTo
from tests.skills.fakes import make_context, tick_until_done


def _tick(behaviour, ctx, n: int = 1, dt: float = 0.1) -> Status:
    for _ in range(n):
        behaviour.tick_once()
        ctx.clock.advance(dt)
    return behaviour.status


def _between(a: float, b: float, x: float) -> bool:
    return min(a, b) + 1e-6 < x < max(a, b) - 1e-6


def test_the_fake_motion_moves_a_step_per_poll_and_stops_when_cancelled():
    # the fake itself, since every test below leans on it
    robot = load_robot("hsr")
    ctx = make_context(robot, pose=Pose2D(0.0, 0.0, 0.0), auto_ticks=3)
    m = ctx.body.base.move_to(Pose2D(1.0, 0.0, 0.0))
    assert [m.status for _ in range(3)] == [MotionStatus.RUNNING] * 3
    assert ctx.body.pose.x == pytest.approx(0.75)
    assert m.status is MotionStatus.SUCCEEDED and ctx.body.pose == Pose2D(1.0, 0.0, 0.0)
    m = ctx.body.base.move_to(Pose2D(0.0, 0.0, 0.0))
    assert m.status is MotionStatus.RUNNING
    m.cancel()
    assert m.status is MotionStatus.CANCELLED and m.cancelled
    assert [m.status for _ in range(5)] == [MotionStatus.CANCELLED] * 5
    assert ctx.body.pose.x == pytest.approx(0.75)  # a quarter of the way back, and no further
    ctx.body.fail_next("base", "wheel stuck")
    m = ctx.body.base.move_to(Pose2D(2.0, 0.0, 0.0))
    statuses = [m.status for _ in range(4)]
    assert statuses == [MotionStatus.RUNNING, MotionStatus.FAILED, MotionStatus.FAILED, MotionStatus.FAILED]
    assert m.message == "wheel stuck" and ctx.body.pose.x == pytest.approx(0.75 + 1.25 / 4)


def test_the_fake_arm_keeps_coupled_joints_with_their_leader_along_the_way():
    robot = load_robot("hsr")  # torso_lift_joint = 0.5 * arm_lift_joint
    ctx = make_context(robot, auto_ticks=3)
    m = ctx.body.arm.follow([{"arm_lift_joint": 0.2}, {"arm_lift_joint": 0.4}])
    lifts = []
    while m.status is MotionStatus.RUNNING:
        lifts.append(ctx.body.joints["arm_lift_joint"])
        assert ctx.body.joints["torso_lift_joint"] == pytest.approx(0.5 * ctx.body.joints["arm_lift_joint"])
    assert lifts == sorted(lifts) and len(lifts) == 3
    assert ctx.body.joints["arm_lift_joint"] == 0.4 and ctx.body.joints["torso_lift_joint"] == pytest.approx(0.2)


def test_a_motion_that_takes_time_keeps_the_skill_running_until_it_arrives():
    robot = load_robot("hsr")
    ctx = make_context(robot, auto_ticks=6)
    goal = {j: v for j, v in robot.named_pose("carry").items() if j in arm_joints(robot)}
    start = {j: ctx.body.joints[j] for j in goal}
    assert joint_distance(robot, start, goal) > 0.1
    s = MoveArm("carry", params=MoveArm.Params(pose="carry"))
    s.setup(context=ctx)
    seen = []
    while _tick(s, ctx) == Status.RUNNING:
        seen.append({j: ctx.body.joints[j] for j in goal})
        assert len(seen) < 50
    assert s.status == Status.SUCCESS
    # RUNNING while the arm was on its way (its motion polled until it arrived), part of the way in between
    (arm,) = ctx.body.of_kind("arm")
    assert arm.polls == 7 and len(seen) >= 4
    moved = [j for j in goal if abs(goal[j] - start[j]) > 0.05]
    assert moved and any(_between(start[j], goal[j], seen[2][j]) for j in moved)
    assert (
        joint_distance(robot, {j: ctx.body.joints[j] for j in goal}, goal) < 1e-4
    )  # waypoints keep 1e-5 inside limits
    assert all(m.status is MotionStatus.SUCCEEDED for m in ctx.body.motions)


def test_halting_a_drive_half_way_leaves_the_base_where_it_stopped():
    robot = load_robot("hsr")
    ctx = make_context(robot, pose=Pose2D(0.0, 0.0, 0.0), auto_ticks=9)
    s = NavigateTo("to the table", params=NavigateTo.Params(place="table"))
    s.setup(context=ctx)
    assert _tick(s, ctx, 4) == Status.RUNNING
    (drive,) = ctx.body.of_kind("base")
    assert drive.status is MotionStatus.RUNNING
    s.stop(Status.INVALID)
    assert drive.cancelled and drive.status is MotionStatus.CANCELLED
    stopped = ctx.body.pose
    goal = ctx.arena.places["table"]
    assert 0.0 < stopped.x < goal.x  # part of the way
    for _ in range(10):  # time goes on, nobody drives: the base stays still and no new motion starts
        assert drive.status is MotionStatus.CANCELLED
        ctx.clock.advance(0.1)
    assert ctx.body.pose == stopped and len(ctx.body.motions) == 1
    # ticked again, the skill starts a new drive from where the base is and gets there
    assert tick_until_done(s, ctx) == Status.SUCCESS
    assert len(ctx.body.of_kind("base")) == 2 and ctx.body.pose == goal


def test_halting_the_arm_mid_way_through_its_waypoints_stops_it_there():
    robot = load_robot("hsr")
    ctx = make_context(robot, auto_ticks=8)
    s = MoveArm("carry", params=MoveArm.Params(pose="carry"))
    s.setup(context=ctx)
    _tick(s, ctx, 3)
    assert s.status == Status.RUNNING
    arm = ctx.body.of_kind("arm")[-1]
    s.stop(Status.INVALID)
    assert arm.cancelled and 0.0 < arm.fraction < 1.0
    still = dict(ctx.body.joints)
    for _ in range(5):
        assert arm.status is MotionStatus.CANCELLED
    assert ctx.body.joints == still


def test_a_motion_that_fails_part_of_the_way_fails_the_skill_with_its_message():
    robot = load_robot("hsr")
    ctx = make_context(robot, auto_ticks=6)
    ctx.body.fail_next("arm", "arm_flex_joint over its torque limit")
    start = dict(ctx.body.joints)
    s = MoveArm("carry", params=MoveArm.Params(pose="carry"))
    s.setup(context=ctx)
    assert tick_until_done(s, ctx) == Status.FAILURE
    assert "arm_flex_joint over its torque limit" in s.feedback_message
    arm = ctx.body.of_kind("arm")[-1]
    assert arm.status is MotionStatus.FAILED and 0.0 < arm.fraction < 1.0
    # stuck on the way: off where it started, short of the pose
    assert joint_distance(robot, ctx.body.joints, start) > 0.01
    assert joint_distance(robot, ctx.body.joints, robot.named_pose("carry")) > 0.05
    assert len(ctx.body.of_kind("arm")) == 1  # it does not try on its own


def test_a_failed_drive_fails_navigation_and_a_later_one_succeeds():
    robot = load_robot("hsr")
    ctx = make_context(robot, pose=Pose2D(0.0, 0.0, 0.0), auto_ticks=4)
    ctx.body.fail_next("base", "blocked by a chair")
    s = NavigateTo("to the table", params=NavigateTo.Params(place="table"))
    s.setup(context=ctx)
    assert tick_until_done(s, ctx) == Status.FAILURE and "blocked by a chair" in s.feedback_message
    assert ctx.body.pose != ctx.arena.places["table"]
    assert math.hypot(ctx.body.pose.x, ctx.body.pose.y) > 0.0  # it got part of the way
    assert tick_until_done(s, ctx) == Status.SUCCESS and ctx.body.pose == ctx.arena.places["table"]
