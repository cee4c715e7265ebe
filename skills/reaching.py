"""From a grasp to joint waypoints: the reach plan shared by `approach_base` (can I reach it from there?) and
`reach` (go there).

A reach plan puts the grasp frame at the class-specific grasp (`skills.grasping`), with the pre-grasp back
along the approach axis and a transit point above the pre-grasp, and solves them all with the robot's IK for a
fixed base:

    current pose --(joint motion)--> above --(line)--> pre-grasp --(slow line)--> grasp

For a side grasp (glass) the rotation about the vertical is left to the IK (`free_axis`: a glass can be taken
from any side), then the hand keeps the rotation it found along the whole line, so the approach is straight
(level, or pitched down by the geometry's `glass_pitch`).
Both finger orders (the grasp turned half a turn about its approach) are tried; the one closer to the current
arm configuration wins.
"""

from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass, replace

import numpy as np

from robots.body import Pose2D
from skills.grasping import GraspGeometry, GraspPlan, flipped, plan_grasp
from skills.kinematics import (
    PlanningError,
    Unreachable,
    grasp_frame_pose,
    joint_distance,
    pose_matrix,
    solve_line,
    solve_pose,
)

UP = np.array([0.0, 0.0, 1.0])


class GraspUnreachable(PlanningError):
    """The grasp pose itself has no IK solution from this base pose."""


@dataclass
class ReachPlan:
    """Joint waypoints of a reach, in the base frame of the pose it was planned from."""

    grasp: GraspPlan  # base frame, approach/closing as the IK solution has them
    rotation: np.ndarray  # grasp-frame rotation (base frame) along the whole approach
    above: dict[str, float]
    descent: list[dict[str, float]]  # above ... pre-grasp
    line: list[dict[str, float]]  # pre-grasp ... grasp
    base: Pose2D  # the base pose (map frame) the plan is for

    @property
    def final(self) -> dict[str, float]:
        return self.line[-1]


def plan_reach(
    robot,
    record: dict,
    base: Pose2D,
    seed: dict[str, float],
    table_height: float,
    geometry: GraspGeometry,
    tip_depth: float,
    transit_height: float = 0.08,
    step: float = 0.02,
    approach_cone: float = math.radians(60.0),
    max_heading_error: float = math.radians(10.0),
    clear=None,
    extra_seeds: int = 3,
) -> ReachPlan:
    """The reach plan for `record` (map frame) from `base` (map frame); PlanningError when there is none.

    `clear(q) -> bool`, when given, must hold for every configuration of the plan (e.g. the elbow keeps off
    the table); IK solutions that break it are refused and other seeds are tried (`extra_seeds` random ones
    after `seed` and the profile's home pose), since a redundant arm reaches one pose in many ways.
    """
    seeds = [dict(seed)]
    if clear is not None:
        if "home" in robot.profile.named_poses:
            seeds.append({**seed, **robot.named_pose("home")})
        rng = np.random.default_rng(12345)
        for _ in range(extra_seeds):
            rand = dict(seed)
            for j in robot.group_joints:
                lo, hi = robot.limits(j)
                rand[j] = float(rng.uniform(lo, hi))
            seeds.append(rand)
    errors: list[str] = []
    dead: set[int] = set()
    for s in seeds:
        try:
            return _plan_reach(
                robot,
                record,
                base,
                s,
                table_height,
                geometry,
                tip_depth,
                transit_height,
                step,
                approach_cone,
                max_heading_error,
                clear,
                dead,
            )
        except PlanningError as exc:
            errors.append(str(exc))
            if len(dead) == 2:  # neither finger order has an IK solution at the grasp: no seed changes that
                break
    raise PlanningError(errors[0])


def _plan_reach(
    robot,
    record: dict,
    base: Pose2D,
    seed: dict[str, float],
    table_height: float,
    geometry: GraspGeometry,
    tip_depth: float,
    transit_height: float,
    step: float,
    approach_cone: float,
    max_heading_error: float,
    clear,
    dead: set[int],
) -> ReachPlan:
    """The reach plan from one seed; `dead` collects the finger orders (0 as planned, 1 flipped) whose grasp pose
    has no IK solution, which are then skipped (the grasp does not depend on the pre-grasp distance)."""
    max_open = float(robot.profile.gripper.max_opening)
    plan_map = plan_grasp(record, base, table_height, geometry, tip_depth=tip_depth, max_opening=max_open)
    plan = plan_map.in_base(base)
    approach_axis = np.asarray(robot.profile.grasp_approach_axis, dtype=float)
    closing_axis = np.asarray(robot.profile.grasp_closing_axis, dtype=float)
    errors: list[str] = []
    # the longest pre-grasp distance that works (a high pre-grasp may be out of reach near the arm's limits)
    first = plan.pregrasp_distance
    distances = [first] + [d for d in (0.1, 0.06) if d < first - 1e-9 and d >= geometry.min_pregrasp_distance]
    for distance in distances:
        best: tuple[float, ReachPlan] | None = None
        for index, variant in enumerate((plan, flipped(plan))):
            if index in dead:
                continue
            try:
                rp = _plan_variant(
                    robot,
                    replace(variant, pregrasp_distance=distance),
                    base,
                    seed,
                    approach_axis,
                    closing_axis,
                    transit_height,
                    step,
                    approach_cone,
                    max_heading_error,
                )
                if clear is not None and not all(clear(q) for q in [*rp.descent, *rp.line]):
                    raise PlanningError(
                        f"the arm would touch the table or another object reaching the {record['class']}"
                    )
            except GraspUnreachable as exc:
                dead.add(index)
                errors.append(str(exc))
                continue
            except PlanningError as exc:
                errors.append(str(exc))
                continue
            cost = joint_distance(robot, seed, rp.above)
            if best is None or cost < best[0]:
                best = (cost, rp)
        if best is not None:
            return best[1]
    raise PlanningError(f"cannot reach the {record['colour']} {record['class']}: " + "; ".join(errors[:2]))


def _plan_variant(
    robot,
    plan: GraspPlan,
    base: Pose2D,
    seed: dict[str, float],
    approach_axis: np.ndarray,
    closing_axis: np.ndarray,
    transit_height: float,
    step: float,
    cone: float,
    max_heading_error: float,
) -> ReachPlan:
    rot = robot.grasp_rotation(plan.approach, plan.closing)
    target = pose_matrix(plan.position, rot)
    vertical = rot.T @ UP  # the table normal in grasp-frame coordinates
    what = f"{plan.object_class} grasp"
    # 1. the grasp: a glass from any side; a top-down grasp at its rotation, or turned within its tolerance
    try:
        if plan.side_grasp:
            q_grasp = solve_pose(robot, target, seed, free_axis=vertical, what=what)
        else:
            try:
                q_grasp = solve_pose(robot, target, seed, what=what)
            except Unreachable:
                q_grasp = solve_pose(robot, target, seed, free_axis=vertical, what=what)
    except Unreachable as exc:
        raise GraspUnreachable(str(exc)) from None
    wanted_closing = plan.closing
    rot = grasp_frame_pose(robot, q_grasp)[:3, :3]
    approach = rot @ approach_axis
    if plan.side_grasp:  # level, or pitched down as planned; from the robot's side of the object
        horizontal, wanted = approach[:2], plan.approach[:2]
        if abs(approach[2] - plan.approach[2]) > 0.1 or float(horizontal @ wanted) < math.cos(cone) * float(
            np.linalg.norm(horizontal) * np.linalg.norm(wanted)
        ):
            raise PlanningError("the side grasp found comes from the far side of the object")
    plan = replace(plan, approach=approach / np.linalg.norm(approach), closing=rot @ closing_axis)
    _check_turn(robot, [q_grasp], plan, wanted_closing, approach_axis, closing_axis, max_heading_error)
    # 2. the straight approach: at that rotation, or (arms with fewer than six joints, e.g. HSR, cannot keep a
    #    rotation along every line) turning about the vertical within the tolerances
    pre = plan.pregrasp
    vertical = rot.T @ UP
    errors = []
    for free in (None, vertical):
        try:
            # at the grasp's rotation, only near the grasp's solution (another branch would not make a straight
            # line); turning about the vertical gets the full search
            q_pre = solve_pose(
                robot,
                pose_matrix(pre, rot),
                q_grasp,
                free_axis=free,
                what=f"{what} pre-grasp",
                **({"restarts": 0} if free is None else {}),
            )
            line = solve_line(robot, pre, plan.position, rot, q_pre, step=step, what=f"{what} approach", free_axis=free)
            if free is not None:
                _check_turn(robot, line, plan, wanted_closing, approach_axis, closing_axis, max_heading_error)
            break
        except PlanningError as exc:
            errors.append(exc)
    else:
        raise errors[-1]
    rot_pre = grasp_frame_pose(robot, q_pre)[:3, :3]
    # 3. the transit point above the pre-grasp and the way down to it
    descent = [q_pre]
    if transit_height > 0:
        try:
            descent = solve_line(
                robot,
                pre + transit_height * UP,
                pre,
                rot_pre,
                q_pre,
                step=max(step, 0.04),
                what="descent to the pre-grasp",
                free_axis=free,
            )
        except PlanningError:
            descent = [q_pre]  # out of reach above: go to the pre-grasp directly
    return ReachPlan(plan, rot_pre, descent[0], descent, line, base)


def _check_turn(
    robot,
    path: list[dict],
    plan: GraspPlan,
    wanted_closing: np.ndarray,
    approach_axis: np.ndarray,
    closing_axis: np.ndarray,
    max_heading_error: float,
) -> None:
    """PlanningError when the hand along `path` points off the approach line (side grasp) or its fingers close
    farther than the class's tolerance from the wanted direction (top-down grasp)."""
    for q in path:
        rot = grasp_frame_pose(robot, q)[:3, :3]
        if plan.side_grasp:
            if float((rot @ approach_axis) @ plan.approach) < math.cos(max_heading_error):
                raise PlanningError(
                    f"on the side approach the hand turns more than "
                    f"{math.degrees(max_heading_error):.0f} deg away from the line"
                )
        elif abs(float((rot @ closing_axis) @ wanted_closing)) < math.cos(plan.yaw_tolerance):
            raise PlanningError(
                f"the fingers would close more than {math.degrees(plan.yaw_tolerance):.0f} deg "
                f"off the {plan.object_class}'s grasp direction"
            )


def plan_lift(
    robot,
    rotation: np.ndarray,
    start_q: dict[str, float],
    height: float,
    retract: float = 0.0,
    toward: np.ndarray | None = None,
    step: float = 0.02,
    min_height: float = 0.05,
) -> list[dict[str, float]]:
    """Joint waypoints lifting the grasp frame straight up by `height` (base frame), then `retract` metres
    horizontally along `toward` (e.g. back towards the robot).

    Near the arm's limits a full lift may be out of reach: shorter lifts down to `min_height` are tried, and the
    hand may turn about the vertical on the way (the held object turns with it). PlanningError when none works.
    """
    start = grasp_frame_pose(robot, start_q)[:3, 3]
    vertical = rotation.T @ UP
    errors: list[PlanningError] = []
    for h in [height] + [f * height for f in (0.7, 0.4) if f * height >= min_height]:
        for free in (None, vertical):
            try:
                path = solve_line(
                    robot, start, start + h * UP, rotation, start_q, step=step, what="lift", free_axis=free
                )
            except PlanningError as exc:
                errors.append(exc)
                continue
            if retract > 0 and toward is not None:
                d = np.array([toward[0], toward[1], 0.0])
                n = float(np.linalg.norm(d))
                if n > 1e-6:
                    top = start + h * UP
                    with contextlib.suppress(PlanningError):  # lifted is enough; the base backs off next
                        path += solve_line(
                            robot,
                            top,
                            top + retract * d / n,
                            rotation,
                            path[-1],
                            step=step,
                            what="retreat",
                            free_axis=vertical,
                        )[1:]
            return path
    raise errors[-1] if errors else PlanningError("nothing to lift")
