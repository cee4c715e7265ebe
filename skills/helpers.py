"""Small skills the trees need around the big ones: arm to a named pose, gripper open/close, failure counting."""

from __future__ import annotations

from py_trees.common import Status
from pydantic import Field

from executive.registry import skill
from executive.skill import In, Skill, SkillParams
from skills.action import Abort, ActionParams, ActionSkill, Wait
from skills.clearance import safe_transit
from skills.kinematics import (
    arm_joints,
    arm_waypoint,
    current_joints,
    joint_distance,
    straight_up,
)
from skills.tabletop import add_failure


@skill("move_arm")
class MoveArm(ActionSkill):
    """Move the arm (and torso) to a named pose of the robot's profile (home, carry, ...).

    Reads nothing. Writes nothing. RUNNING while the arm moves; SUCCESS there (at once when already there);
    FAILURE when the profile has no such pose, the motion fails, or `timeout` passes. With `head`, the head
    also turns to the pose's head joints. With `lift_first`, the hand first goes straight up by that much (when
    the IK allows it), so that it leaves a table or a rack before the joint motion to the pose. The motion keeps
    the arm off the table (`skills.clearance`); with `back_off`, the base backs away first when it cannot, and
    FAILURE when there is still no such way (the arm never moves through the table).
    """

    class Params(ActionParams):
        timeout: float = Field(30.0, ge=0.0, description="sim seconds for the motion")
        pose: str = Field(description="a named pose of the profile")
        head: bool = Field(False, description="also move the head to the pose's head joints")
        speed_scale: float = Field(1.0, gt=0.0, le=1.0, description="slow the motion down")
        tolerance: float = Field(0.01, ge=0.0, description="already there when every joint is this close")
        lift_first: float = Field(0.0, ge=0.0, description="raise the hand straight up this much first (m)")
        back_off: float = Field(
            0.0,
            ge=0.0,
            description="when the arm cannot get to the pose clear of the "
            "table from here, back the base off this far first (m)",
        )

    def run(self):
        prm = self.params
        robot = self.robot
        try:
            values = robot.named_pose(prm.pose)
        except Exception as exc:
            raise Abort(str(exc)) from exc
        goal = {j: float(values[j]) for j in arm_joints(robot) if j in values}
        if not goal:
            raise Abort(f"named pose {prm.pose!r} moves no arm or torso joint")
        q = current_joints(robot, self.body)
        if prm.lift_first > 0 and joint_distance(robot, q, {**q, **goal}) > prm.tolerance:
            up = straight_up(robot, q, prm.lift_first, what="lift before moving")
            if len(up) > 1:
                yield self.body.arm.follow([arm_waypoint(robot, w) for w in up[1:]], speed_scale=prm.speed_scale)
                q = current_joints(robot, self.body)
        if joint_distance(robot, q, {**q, **goal}) > prm.tolerance:
            path = safe_transit(robot, q, {**q, **goal}, self.body.odometry(), self.arena)
            if path is None and prm.back_off > 0:
                # no way to the pose clear of the table from here: make room first
                self.feedback_message = f"backing off {prm.back_off:.2f} m to make room for the arm"
                yield self.body.base.move_relative(-prm.back_off, 0.0, 0.0)
                q = current_joints(robot, self.body)
                path = safe_transit(robot, q, {**q, **goal}, self.body.odometry(), self.arena)
            if path is None:
                raise Abort(f"no way to {prm.pose} that keeps the arm off the table from here")
            yield self.body.arm.follow(path, speed_scale=prm.speed_scale)
        if prm.head:
            head = robot.profile.head
            if head.pan_joint in values and head.tilt_joint in values:
                yield self.body.head.look(float(values[head.pan_joint]), float(values[head.tilt_joint]))
        return True


@skill("open_gripper")
class OpenGripper(ActionSkill):
    """Open the gripper (releases anything held).

    Reads nothing. Writes nothing. RUNNING while the fingers move and `settle` passes; SUCCESS when open;
    FAILURE when the motion fails or on `timeout`.
    """

    class Params(ActionParams):
        timeout: float = Field(10.0, ge=0.0, description="sim seconds for opening")
        width: float | None = Field(None, gt=0.0, description="opening (m); default the profile's maximum")
        settle: float = Field(0.0, ge=0.0, description="sim seconds to wait afterwards")

    def run(self):
        yield self.body.gripper.open(self.params.width)
        if self.params.settle > 0:
            yield Wait(self.params.settle)
        return True


@skill("close_gripper")
class CloseGripper(ActionSkill):
    """Close the gripper until the fingers stop (e.g. before driving with an empty hand).

    Reads nothing. Writes nothing. RUNNING while closing; SUCCESS when stopped; FAILURE on `timeout`.
    """

    class Params(ActionParams):
        timeout: float = Field(10.0, ge=0.0, description="sim seconds for closing")

    def run(self):
        yield self.body.gripper.close()
        return True


@skill("mark_failed")
class MarkFailed(Skill):
    """Count one failed pick of the target (per object: class, colour and approximate map position).

    Reads `target`. Writes the run's failure counts (`SkillContext.shared`), which `select_target` uses to skip
    objects that failed too often. SUCCESS at once (FAILURE only when no target is set).
    """

    class Params(SkillParams):
        radius: float = Field(0.1, gt=0.0, description="same object if within this distance (m)")

    ports = {"target": In(dict, "/task/target", "the object whose pick failed")}

    def update(self) -> Status:
        target = self.read("target", None)
        if target is None:
            self.feedback_message = "no target to mark"
            return Status.FAILURE
        n = add_failure(self.context.shared, target, self.params.radius)
        self.feedback_message = f"{target['colour']} {target['class']}: {n} failure(s)"
        return Status.SUCCESS
