"""Reach, grasp and lift: the pick, as three small skills (MoveIt Task Constructor style stages).

`reach` opens the gripper, moves the arm to a transit point above the pre-grasp, descends to the pre-grasp and
then comes in slowly along the approach axis to the class-specific grasp pose (`skills.reaching`). It writes
the grasp it executed to `grasp`, for `lift` and `place`. `grasp` closes the fingers; `lift` raises the object
straight up and takes it back towards the robot.
"""

from __future__ import annotations

import math

import numpy as np
from py_trees.common import Status
from pydantic import Field

from executive.registry import skill
from executive.skill import In, Out, Skill, SkillParams
from robots.body import Pose2D
from skills.action import Abort, ActionParams, ActionSkill, Wait
from skills.clearance import (
    arm_clear_of_table,
    arm_points,
    inside_any,
    object_boxes,
    path_clear,
    safe_transit,
    to_map,
)
from skills.grasping import GraspGeometry, for_robot
from skills.kinematics import (
    OUT_OF_REACH,
    PlanningError,
    Unreachable,
    arm_waypoint,
    current_joints,
    finger_tip_depth,
    grasp_frame_pose,
    hand_corner_points,
    pose_matrix,
    solve_pose,
    straight_up,
    transit,
)
from skills.perceive import same_object
from skills.reaching import plan_lift, plan_reach

STANDING = 0.04  # m: a perceived object taller than this stands up and tips over when the hand knocks it


def closed_on_nothing(robot, opening: float, margin: float) -> bool:
    """Whether a finger opening (m) means an empty hand: closed to within `margin` of the profile's minimum."""
    return opening < float(robot.profile.gripper.min_opening) + margin


def grasp_record(plan, odom, target: dict, table_height: float, opening_before: float | None) -> dict:
    """What `reach` tells `lift` and `place` about the grasp (map frame and base frame of that moment).

    `object_offset` is the object's centre relative to the grasp frame, in grasp-frame axes, so that `place`
    can put the object's centre (not the hand) over a spot.
    """
    g = plan.grasp
    c, s = math.cos(odom.yaw), math.sin(odom.yaw)
    rot_z = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    center = np.asarray(target.get("center", target["centroid"]), dtype=float).copy()
    center[2] = table_height + 0.5 * float(target.get("height", 0.0))
    center_base = odom.inverse_transform_point(center)
    offset = np.asarray(plan.rotation).T @ (center_base - g.position)
    return {
        "class": target["class"],
        "object_offset": offset.tolist(),
        "position": odom.transform_point(g.position).tolist(),
        "approach": (rot_z @ g.approach).tolist(),
        "closing": (rot_z @ g.closing).tolist(),
        "rotation_base": np.asarray(plan.rotation).tolist(),
        "hold_depth": float(g.hold_depth),
        "side_grasp": bool(g.side_grasp),
        "odom": [odom.x, odom.y, odom.yaw],
        "opening_before": opening_before,
    }


def transit_over_objects(robot, q_from: dict, q_to: dict, odom, arena, objects, rise: float) -> list[dict] | None:
    """Arm waypoints from `q_from` to `q_to` clear of the table and of the `objects` boxes: a `safe_transit`, or
    one that goes `rise` metres straight up first, over to as high above `q_to`'s hand pose and straight down to
    it (the hand turns only up there). When neither is clear of the objects, a transit clear of the table only;
    None when there is none."""
    path = safe_transit(robot, q_from, q_to, odom, arena, objects=objects)
    if path is not None or not objects:
        return path
    up_from, up_to = straight_up(robot, q_from, rise), straight_up(robot, q_to, rise)
    if len(up_from) > 1 and len(up_to) > 1:
        path = [arm_waypoint(robot, w) for w in up_from[1:]]
        path += transit(robot, up_from[-1], up_to[-1]) + [arm_waypoint(robot, w) for w in reversed(up_to[:-1])]
        if path_clear(robot, q_from, path, odom, arena, objects=objects):
            return path
    return safe_transit(robot, q_from, q_to, odom, arena)


@skill("reach")
class Reach(ActionSkill):
    """Bring the open hand to the target's class-specific grasp pose: above, pre-grasp, slow straight approach.

    Reads `target` (map-frame record) and, when present, `objects` (what else is on the table). Writes `grasp`
    (the executed grasp: map-frame position, approach and closing axes, hold depth). The way to above the
    pre-grasp keeps the arm out of the target's and the other objects' boxes (`skills.clearance.object_boxes`)
    where it can, and so does the open hand on its way down past a standing object (a grasp that brushes one is
    the last resort). RUNNING while the gripper opens and the arm moves; SUCCESS with the hand at the grasp pose;
    FAILURE when no IK plan exists from where the robot stands, no way to the pre-grasp keeps the arm off the
    table, a motion fails (e.g. blocked), or `timeout` passes. Halting cancels the arm motion.
    """

    class Params(ActionParams):
        timeout: float = Field(45.0, ge=0.0, description="sim seconds for the whole reach")
        geometry: GraspGeometry = Field(default_factory=GraspGeometry, description="class-specific grasp numbers")
        transit_height: float = Field(0.08, ge=0.0, description="transit point this far above the pre-grasp (m)")
        rise: float = Field(
            0.12, ge=0.0, description="when no transit keeps clear of the objects, come down onto it from this high"
        )
        speed_scale: float = Field(0.3, gt=0.0, le=1.0, description="speed of the final approach")
        step: float = Field(0.02, gt=0.0, description="spacing of the straight-line waypoints (m)")
        opening: float | None = Field(
            None, gt=0.0, description="gripper opening before the approach (m; default: the profile's maximum)"
        )

    ports = {
        "target": In(dict, "/task/target", "the object to grasp"),
        "objects": In(list, "/perception/objects", "the objects seen on the table", required=False),
        "grasp": Out(dict, "/task/grasp", "the grasp executed"),
    }

    def run(self):
        prm = self.params
        target = self.read("target")
        others = [r for r in self.read("objects", None) or [] if not same_object(r, target, 0.1, 0.02)]
        keep_out = object_boxes([target, *others], self.arena)
        # on its way down the open hand keeps out of what stands up and tips over (a glass, a bowl) where it can;
        # it may brush what lies flat. No margin: it comes down close to them on purpose.
        beside = object_boxes([r for r in others if float(r.get("height", 0.0)) > STANDING], self.arena, margin=0.0)
        odom = self.body.odometry()
        q = current_joints(self.robot, self.body)
        opened = self.robot.gripper_joint_values(prm.opening)  # the fingers are open on the way
        seed = dict(q)
        if "pregrasp_high" in self.robot.profile.named_poses:  # solutions near a pose above the table
            seed.update(self.robot.named_pose("pregrasp_high"))

        def off_table(qq):  # the elbow off the table
            return arm_clear_of_table(self.robot, qq, odom, self.arena)

        def off_objects(qq):  # ... and the open hand off the standing objects on its way down
            hand = to_map(hand_corner_points(self.robot, {**qq, **opened}), odom)
            return off_table(qq) and not inside_any(hand, beside)

        # a grasp that keeps off the other objects if there is one, else one that may brush them
        plan, errors = None, []
        for clear in ([off_objects] if beside else []) + [off_table]:
            try:
                plan = plan_reach(
                    self.robot,
                    target,
                    odom,
                    seed,
                    self.arena.table_height,
                    for_robot(prm.geometry, self.robot.profile),
                    finger_tip_depth(self.robot),
                    transit_height=prm.transit_height,
                    step=prm.step,
                    clear=clear,
                )
                break
            except PlanningError as exc:
                errors.append(str(exc))
        if plan is None:
            raise Abort(errors[-1])
        way = transit_over_objects(self.robot, q, plan.above, odom, self.arena, keep_out, prm.rise)
        if way is None:
            raise Abort(f"no way above the {target['class']} that keeps the arm off the table from here")
        self.feedback_message = "opening the gripper"
        yield self.body.gripper.open(prm.opening)
        self.feedback_message = "moving above the pre-grasp"
        yield self.body.arm.follow(way + [arm_waypoint(self.robot, w) for w in plan.descent[1:]])
        self.feedback_message = "approaching slowly"
        yield self.body.arm.follow(
            [arm_waypoint(self.robot, w) for w in plan.line[1:]] or [arm_waypoint(self.robot, plan.final)],
            speed_scale=prm.speed_scale,
        )
        self.write("grasp", grasp_record(plan, odom, target, self.arena.table_height, self.body.gripper.opening()))
        self.feedback_message = f"at the {target['class']} grasp"
        return True


@skill("grasp")
class Grasp(ActionSkill):
    """Close the gripper on the object.

    Reads nothing. Writes `opening` (the measured finger opening after closing, m). RUNNING while the fingers
    close and `settle` passes; SUCCESS once they stopped. With `fail_when_empty`, FAILURE when the fingers
    closed on nothing (opening below `empty_opening` above the profile's minimum). FAILURE on `timeout`.
    """

    class Params(ActionParams):
        timeout: float = Field(10.0, ge=0.0, description="sim seconds for closing")
        settle: float = Field(0.3, ge=0.0, description="sim seconds to wait after closing")
        fail_when_empty: bool = Field(False, description="FAILURE when the fingers closed on nothing")
        empty_opening: float = Field(0.004, ge=0.0, description="opening above the minimum that means empty (m)")

    ports = {"opening": Out(float, "/task/grasp_opening", "finger opening after closing (m)")}

    def run(self):
        yield self.body.gripper.close()
        if self.params.settle > 0:
            yield Wait(self.params.settle)
        opening = float(self.body.gripper.opening())
        self.write("opening", opening)
        empty = closed_on_nothing(self.robot, opening, self.params.empty_opening)
        self.feedback_message = f"closed at {opening * 1000:.0f} mm" + (" (empty)" if empty else "")
        return not (empty and self.params.fail_when_empty)


@skill("holding")
class Holding(Skill):
    """A condition: is something still between the fingers? Guards a carry against an object slipping out.

    Reads nothing from the blackboard; only the live finger opening (a joint state). Writes nothing. SUCCESS
    while the fingers stand open by more than `empty_opening` above the profile's minimum (they hold
    something, or were left open); FAILURE when they have closed on nothing. Never RUNNING: as the guard
    beside a motion in a `parallel` (`synchronise: false`), it is asked again on every tick.
    """

    class Params(SkillParams):
        empty_opening: float = Field(0.004, ge=0.0, description="opening above the minimum that means empty (m)")

    def update(self) -> Status:
        opening = float(self.body.gripper.opening())
        if closed_on_nothing(self.robot, opening, self.params.empty_opening):
            self.feedback_message = f"the hand is empty: the fingers closed to {opening * 1000:.0f} mm"
            return Status.FAILURE
        self.feedback_message = f"holding ({opening * 1000:.0f} mm)"
        return Status.SUCCESS


@skill("lift")
class Lift(ActionSkill):
    """Lift the grasped object straight up, then draw it back towards the robot.

    Reads `grasp` (from `reach`: the hand rotation to keep). Writes nothing. RUNNING while the arm moves;
    SUCCESS at the top; FAILURE when no IK plan exists for the lift, the motion fails, or `timeout` passes.
    """

    class Params(ActionParams):
        timeout: float = Field(30.0, ge=0.0, description="sim seconds for the lift")
        height: float = Field(0.15, ge=0.0, description="straight lift (m)")
        retract: float = Field(0.1, ge=0.0, description="then this far back towards the robot (m)")
        speed_scale: float = Field(0.5, gt=0.0, le=1.0, description="speed of the lift")

    ports = {"grasp": In(dict, "/task/grasp", "the grasp executed by reach")}

    def run(self):
        prm = self.params
        grasp = self.read("grasp")
        q = current_joints(self.robot, self.body)
        rot = grasp_frame_pose(self.robot, q)[:3, :3]
        hand = grasp_frame_pose(self.robot, q)[:3, 3]
        toward = -np.array([hand[0], hand[1], 0.0])  # back towards the base's centre
        try:
            path = plan_lift(self.robot, rot, q, prm.height, prm.retract, toward)
        except PlanningError as exc:
            raise Abort(f"cannot lift the {grasp['class']}: {exc}") from exc
        yield self.body.arm.follow(
            [arm_waypoint(self.robot, w) for w in path[1:]] or [arm_waypoint(self.robot, q)],
            speed_scale=prm.speed_scale,
        )
        return True


@skill("carry")
class Carry(ActionSkill):
    """Bring the held object in close to the body for driving, keeping the hand's orientation to gravity.

    The grasp frame goes straight ahead of the base, `forward` metres beyond the footprint circle, at its
    present height or `height` above the table, turned about the vertical as the IK likes: the object keeps
    hanging as it was grasped (a bowl stays upright), unlike a fixed named pose. Of the IK solutions found (from
    several seeds) at the nearest of the `forward` distances that has one with a way there clear of the table
    (`safe_transit`), the most compact one wins: the arm's farthest point from the base's centre as close as
    possible, so that the arm sweeps little when the base turns. Reads nothing. Writes nothing. RUNNING while
    the arm moves; SUCCESS there, or at once when no such pose is reachable, or none by a clear way (the arm
    stays where it is, `feedback_message` says so); FAILURE when the motion fails or on `timeout`.
    """

    class Params(ActionParams):
        timeout: float = Field(20.0, ge=0.0, description="sim seconds for the motion")
        forward: list[float] = Field(
            [0.08, 0.14, 0.2, 0.3], description="distances beyond the footprint circle tried (m)"
        )
        height: float = Field(0.25, description="a carry height above the table top tried besides the present one (m)")
        speed_scale: float = Field(0.6, gt=0.0, le=1.0, description="speed of the motion")

    def run(self):
        prm = self.params
        robot = self.robot
        q = current_joints(robot, self.body)
        hand = grasp_frame_pose(robot, q)
        rot = hand[:3, :3]
        free = rot.T @ np.array([0.0, 0.0, 1.0])
        radius = float(robot.profile.base.footprint_radius)
        heights = [float(hand[2, 3]), float(self.arena.table_height) + prm.height]
        laterals = sorted({round(float(hand[1, 3]), 4), 0.0})
        seeds = [q] + [
            {**q, **robot.named_pose(n)} for n in ("pregrasp_high", "carry", "home") if n in robot.profile.named_poses
        ]
        odom = self.body.odometry()
        reachable = False
        for fwd in prm.forward:
            found = []
            for z in heights:
                for y in laterals:
                    goal = pose_matrix([radius + fwd, y, z], rot)
                    for seed in seeds:
                        try:
                            q_goal = solve_pose(
                                robot, goal, seed, free_axis=free, what="carry pose", give_up_beyond=OUT_OF_REACH
                            )
                        except Unreachable:
                            break  # the solver's own library seeds failed too: the other seeds would as well
                        pts = arm_points(robot, q_goal, Pose2D(0.0, 0.0, 0.0))
                        found.append((float(np.max(np.hypot(pts[:, 0], pts[:, 1]))), q_goal))
            reachable = reachable or bool(found)
            # the most compact first; farther out, the arm only reaches farther
            for reach, q_goal in sorted(found, key=lambda f: f[0]):
                path = safe_transit(robot, q, q_goal, odom, self.arena)
                if path is not None:
                    yield self.body.arm.follow(path, speed_scale=prm.speed_scale)
                    self.feedback_message = f"carrying {fwd:.2f} m in front of the base (arm within {reach:.2f} m)"
                    return True
        self.feedback_message = (
            "no carry pose reachable" if not reachable else "no way to a carry pose clear of the table"
        ) + "; the arm stays where it is"
        return True
