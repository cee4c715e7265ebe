"""Driving the base to where the arm can take the target with the class's grasp.

`approach_base` finds the base pose with whole-body IK (`robot.solve_ik(base="planar")`, base x, y, yaw and
the torso free), constrained to stand outside the table by the footprint radius plus a clearance on the side of
the table the robot is on (it drives along that side in a straight line, never around a corner), and kept
`keep_out_clearance` from the arena's keep-out areas (the dishwasher and its open door). The candidate
is then checked with the very reach plan `reach` will execute (grasp, pre-grasp, straight approach, all with a
fixed base); if that fails, the next seed is tried (other lateral offsets and stand-offs). Then it drives there.
"""

from __future__ import annotations

import math

import numpy as np
from pydantic import Field

from executive.registry import skill
from executive.skill import In, Out
from robots.body import Pose2D
from skills.action import Abort, ActionParams, ActionSkill
from skills.clearance import arm_clear_of_table
from skills.grasping import GraspGeometry, for_robot, plan_grasp
from skills.kinematics import PlanningError, current_joints, finger_tip_depth, pose_matrix
from skills.reaching import plan_reach
from skills.tabletop import nearest_table_edge, table_frame, wrap_angle


def _compose(a: Pose2D, b: Pose2D) -> Pose2D:
    """Pose `b` (given in frame `a`) in `a`'s parent frame."""
    p = a.transform_point([b.x, b.y, 0.0])
    return Pose2D(float(p[0]), float(p[1]), wrap_angle(a.yaw + b.yaw))


def _relative(a: Pose2D, b: Pose2D) -> Pose2D:
    """Pose `b` (parent frame) in the frame of `a`."""
    p = a.inverse_transform_point([b.x, b.y, 0.0])
    return Pose2D(float(p[0]), float(p[1]), wrap_angle(b.yaw - a.yaw))


class ApproachParams(ActionParams):
    timeout: float = Field(60.0, ge=0.0, description="sim seconds for planning and driving")
    clearance: float = Field(0.06, ge=0.0, description="gap between the footprint circle and the table edge (m)")
    keep_out_clearance: float = Field(
        0.05, ge=0.0, description="gap between the footprint circle and the arena's keep-out areas (dishwasher, door)"
    )
    standoffs: list[float] = Field([0.05, 0.0, 0.12], description="extra distances from the table tried as seeds")
    lateral_offsets: list[float] = Field(
        [0.0, 0.15, -0.15, 0.3, -0.3], description="seed offsets along the table edge (m)"
    )
    max_lateral: float = Field(0.4, ge=0.0, description="how far past the table's corners the base may stand")
    transit_height: float = Field(0.08, ge=0.0, description="as in reach: height of the transit point (m)")
    geometry: GraspGeometry = Field(default_factory=GraspGeometry, description="grasp geometry (as in reach)")
    min_move: float = Field(0.005, ge=0.0, description="skip driving when the goal is this close (m)")
    iterations: int = Field(6, ge=1, description="whole-body IK rounds (the grasp depends on the base pose)")
    max_turn: float = Field(
        1.0, ge=0.0, description="for top-down grasps, how far the base may turn from facing the table (rad)"
    )


@skill("approach_base")
class ApproachBase(ActionSkill):
    """Drive to a base pose from which the arm reaches the target with its class's grasp.

    Reads `target` (map-frame record). Writes `pose` ([x, y, yaw] of the goal in the map frame). RUNNING while
    driving; SUCCESS once there; FAILURE when no reachable base pose outside the table is found, the drive
    fails (blocked), or `timeout` passes.
    """

    Params = ApproachParams
    ports = {
        "target": In(dict, "/task/target", "the object to reach"),
        "pose": Out(list, "/task/approach_pose", "the base goal [x, y, yaw] (map frame)"),
    }

    def run(self):
        target = self.read("target")
        goal = self.find_pose(target)
        self.write("pose", [goal.x, goal.y, goal.yaw])
        odom = self.body.odometry()
        if (
            math.hypot(goal.x - odom.x, goal.y - odom.y) > self.params.min_move
            or abs(wrap_angle(goal.yaw - odom.yaw)) > 0.02
        ):
            yield self.body.base.move_to(goal)
        return True

    # --- planning ----------------------------------------------------------------------------------------
    def find_pose(self, target: dict) -> Pose2D:
        """A base pose (map frame) from which `plan_reach` succeeds for `target`; Abort when none is found."""
        prm = self.params
        robot, arena = self.robot, self.arena
        odom = self.body.odometry()
        table = table_frame(arena)
        hx, hy = arena.table_size[0] / 2.0, arena.table_size[1] / 2.0
        footprint = float(robot.profile.base.footprint_radius)
        stand = footprint + prm.clearance
        centroid = np.asarray(target["centroid"], dtype=float)
        edge, normal = nearest_table_edge(arena, centroid[:2], toward=[odom.x, odom.y])
        normal = np.asarray(normal)
        tangent = np.array([-normal[1], normal[0]])
        foot = np.asarray(edge)  # the point of that edge nearest to the object
        facing = math.atan2(-normal[1], -normal[0])
        local_n = table.inverse_transform_point([table.x + normal[0], table.y + normal[1], 0.0])[:2]
        facing_local = wrap_angle(facing - table.yaw)
        tip = finger_tip_depth(robot)
        seed_q = current_joints(robot, self.body)
        if "pregrasp_high" in robot.profile.named_poses:
            seed_q.update(robot.named_pose("pregrasp_high"))
        errors: list[str] = []
        tried: list[Pose2D] = []
        for standoff in prm.standoffs:
            for lateral in prm.lateral_offsets:
                xy = foot + normal * (stand + standoff) + tangent * lateral
                seed_pose = Pose2D(float(xy[0]), float(xy[1]), facing)
                found = self._whole_body(target, seed_pose, table, local_n, facing_local, seed_q, tip)
                options = ([found] if found is not None else []) + [(seed_pose, seed_q)]
                for pose, q0 in options:
                    if any(
                        math.hypot(pose.x - t.x, pose.y - t.y) < 0.02 and abs(pose.yaw - t.yaw) < 0.05 for t in tried
                    ):
                        continue
                    tried.append(pose)
                    if not self._outside(pose, table, hx, hy, stand - 1e-3) or (
                        arena.keep_out_distance(pose.x, pose.y) < footprint + prm.keep_out_clearance
                    ):
                        continue
                    try:
                        plan_reach(
                            robot,
                            target,
                            pose,
                            q0,
                            arena.table_height,
                            for_robot(prm.geometry, robot.profile),
                            tip,
                            transit_height=prm.transit_height,
                            clear=lambda qq, at=pose: arm_clear_of_table(robot, qq, at, arena),
                        )
                    except PlanningError as exc:
                        errors.append(str(exc))
                        continue
                    self.feedback_message = f"base goal ({pose.x:.2f}, {pose.y:.2f}, {math.degrees(pose.yaw):.0f}°)"
                    return pose
        raise Abort(
            f"no base pose outside the table reaches the {target['colour']} {target['class']} "
            f"({len(tried)} tried): {errors[0] if errors else 'whole-body IK found nothing'}"
        )

    def _whole_body(
        self, target: dict, seed_pose: Pose2D, table: Pose2D, local_n, facing_local: float, seed_q, tip
    ) -> tuple[Pose2D, dict] | None:
        """The base pose (map frame) and joints whole-body IK finds for the grasp planned from `seed_pose`.

        A side grasp (glass) comes in along the robot's heading, square to the table edge, with the base facing
        the table (the paper: "the arm located just in front of the object"); for a top-down grasp the base may
        turn up to `max_turn` from facing the table to give the hand its roll.
        """
        robot, prm = self.robot, self.params
        hx, hy = self.arena.table_size[0] / 2.0, self.arena.table_size[1] / 2.0
        stand = float(robot.profile.base.footprint_radius) + prm.clearance
        t_inv = np.linalg.inv(table.matrix())
        pose, q = seed_pose, seed_q
        found = None
        # The grasp depends on where the robot stands (the rim point nearest to it), so iterate: plan the grasp
        # from the last pose, solve for the base, until the base stops moving.
        for _ in range(prm.iterations):
            try:
                plan = plan_grasp(
                    target,
                    pose,
                    self.arena.table_height,
                    for_robot(prm.geometry, robot.profile),
                    tip_depth=tip,
                    max_opening=float(robot.profile.gripper.max_opening),
                )
            except ValueError:
                return None
            if plan.side_grasp:  # along the heading, pitched down as the plan is
                heading = np.array([math.cos(seed_pose.yaw), math.sin(seed_pose.yaw), 0.0])
                down = float(plan.approach[2])
                approach = math.sqrt(max(1.0 - down * down, 0.0)) * heading + np.array([0.0, 0.0, down])
                rot = robot.grasp_rotation(approach, np.cross([0.0, 0.0, 1.0], heading))
                turn = 0.02
            else:
                rot = robot.grasp_rotation(plan.approach, plan.closing)
                turn = prm.max_turn
            # in the table's frame, where "outside the table" is a box bound on the base
            target_local = t_inv @ pose_matrix(plan.position, rot)
            bounds = self._bounds(local_n, hx, hy, stand, prm.max_lateral, facing_local, turn)
            res = robot.solve_ik(
                target_local, seed=q, base="planar", base_seed=_relative(table, pose), base_bounds=bounds
            )
            if not res.success or res.base is None:
                return found
            new = _compose(table, res.base)
            q = {**q, **res.joints}
            moved = math.hypot(new.x - pose.x, new.y - pose.y) + 0.1 * abs(wrap_angle(new.yaw - pose.yaw))
            found, pose = (new, q), new
            if plan.side_grasp or target["class"] == "cutlery" or moved < 5e-4:
                break
        return found

    @staticmethod
    def _bounds(local_n, hx: float, hy: float, stand: float, lateral: float, facing: float, turn: float):
        """Base bounds in the table frame: beyond the chosen side by `stand`, along it within `lateral` of its
        ends, and turned at most `turn` from `facing`."""
        far = 1.5
        if abs(local_n[0]) > abs(local_n[1]):
            xb = (hx + stand, hx + stand + far) if local_n[0] > 0 else (-hx - stand - far, -hx - stand)
            yb = (-hy - lateral, hy + lateral)
        else:
            yb = (hy + stand, hy + stand + far) if local_n[1] > 0 else (-hy - stand - far, -hy - stand)
            xb = (-hx - lateral, hx + lateral)
        return (xb, yb, (facing - turn, facing + turn))

    @staticmethod
    def _outside(pose: Pose2D, table: Pose2D, hx: float, hy: float, stand: float) -> bool:
        """Whether the footprint circle (radius `stand`) around `pose` keeps off the table rectangle."""
        lx, ly, _ = table.inverse_transform_point([pose.x, pose.y, 0.0])
        dx = max(abs(lx) - hx, 0.0)
        dy = max(abs(ly) - hy, 0.0)
        return math.hypot(dx, dy) >= stand
