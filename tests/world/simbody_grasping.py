"""A scripted pick for the grasp tests: base in front of the table, IK to a pre-grasp, descend, close, lift.

The grasp is the skills' own (`skills.grasping.plan_grasp`), the motions are written straight against `SimBody`
and `robot.solve_ik`, so the tests check that the world lets the shipped, well-oriented grasp hold and makes a
badly oriented one fail.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
import pybullet as p

from robots.body import MotionStatus, Pose2D
from skills.grasping import GraspGeometry, GraspPlan, plan_grasp
from skills.kinematics import finger_tip_depth
from skills.tabletop import to_record
from tests.skills.fakes import make_info
from world import tableware

DT = 1.0 / 240.0


def run(body, motions, clock, timeout: float = 30.0) -> None:
    """Step until every motion in `motions` has finished; fail after `timeout` sim seconds.

    `clock` is a `World` (stepped with `world.step`) or a SimClock (the body and physics stepped here).
    """
    motions = motions if isinstance(motions, (list, tuple)) else [motions]
    for _ in range(int(timeout / DT)):
        if all(m.status is not MotionStatus.RUNNING for m in motions):
            return
        step(body, clock)
    raise AssertionError(f"motions still running after {timeout} s: {motions}")


def step(body, clock, n: int = 1) -> None:
    """`n` physics steps of 1/240 s (see `run` for `clock`)."""
    if hasattr(clock, "step"):
        clock.step(n * DT)
        return
    for _ in range(n):
        body.pre_step(DT)
        p.stepSimulation(physicsClientId=body.client)
        clock.advance(DT)


@dataclass
class GraspPoses:
    """A grasp as poses of the grasp frame (world): the grasp, its pre-grasp and the lift, and the opening."""

    grasp: np.ndarray
    pregrasp: np.ndarray
    lift: np.ndarray
    width: float
    plan: GraspPlan | None = None
    notes: dict = field(default_factory=dict)


def seen_record(world, obj) -> dict:
    """The map-frame record perception would give of `obj` when it sees it whole: the class, centroid (centre
    of mass), centre and size of its box, height above the table, principal axis (its yaw). From the ground
    truth: these tests judge the grasp, not the perception."""
    pos, orn = p.getBasePositionAndOrientation(obj.body_id, physicsClientId=world.client)
    lo, hi = (np.asarray(v) for v in p.getAABB(obj.body_id, physicsClientId=world.client))
    rot = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)
    yaw = float(np.arctan2(rot[1, 0], rot[0, 0]))
    cls = tableware.model(obj.kind).object_class
    size = hi - lo
    info = make_info(cls, obj.colour, pos, size=tuple(size), axis=(math.cos(yaw), math.sin(yaw)))
    info = replace(info, center_point=(lo + hi) / 2.0, height=float(hi[2] - world.arena.table_height))
    return to_record(info, Pose2D(0.0, 0.0, 0.0))


def shipped_grasps(robot, record: dict, base_guess: Pose2D, table_height: float, *, bad: str | None = None):
    """The grasp the skills plan (`skills.grasping.plan_grasp`, default geometry, the robot's finger-tip depth)
    for a robot standing at `base_guess`, as grasp-frame poses: with the plan's pre-grasp distance and lift, then
    with the shorter ones `skills.reaching` falls back to (0.10 and 0.06 m), as a list to try in turn.

    `bad` spoils it on purpose: "long_axis" (cutlery: the fingers close along its length, so the pads land on
    the handle) or "air" (the grasp point 0.15 m beside the object).
    """
    geo = GraspGeometry()
    g = robot.profile.gripper
    plan = plan_grasp(
        record, base_guess, table_height, geo, tip_depth=finger_tip_depth(robot), max_opening=g.max_opening
    )
    out = []
    for d in (plan.pregrasp_distance, 0.1, 0.06):
        if d <= plan.pregrasp_distance + 1e-9 and d >= geo.min_pregrasp_distance - 1e-9:
            short = replace(plan, pregrasp_distance=d, lift_height=min(plan.lift_height, max(d, 0.1)))
            if not any(o.plan.pregrasp_distance == d for o in out):
                out.append(_poses(robot, record, short, bad))
    return out


def _poses(robot, record: dict, plan: GraspPlan, bad: str | None) -> GraspPoses:
    g = robot.profile.gripper
    closing, position = plan.closing, plan.position
    if bad == "long_axis":
        closing = np.array([*record["axis"], 0.0])
    elif bad == "air":
        position = position + 0.15 * np.cross([0.0, 0.0, 1.0], plan.approach)
    elif bad is not None:
        raise ValueError(bad)
    grasp = _pose(position, plan.approach, closing, robot)
    pre = grasp.copy()
    pre[:3, 3] = position - plan.pregrasp_distance * plan.approach
    lift = grasp.copy()
    lift[2, 3] += plan.lift_height
    return GraspPoses(grasp, pre, lift, float(plan.opening or g.max_opening), plan)


def _pose(position, approach, closing, robot) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = robot.grasp_rotation(approach, closing)
    t[:3, 3] = position
    return t


def to_base(base: Pose2D, world: np.ndarray) -> np.ndarray:
    """A world-frame pose in the robot's base frame."""
    return np.linalg.inv(base.matrix()) @ world


def place_base_for(robot, plans: list[GraspPoses], base_guess: Pose2D, bounds) -> tuple[GraspPoses, Pose2D, dict]:
    """The first of `plans` and a base pose (world) from which its grasp, pre-grasp and lift are reachable
    (whole-body IK), with the arm's grasp joints.

    The planar solve is tried on the grasp, then on the pre-grasp; a base from which the arm alone cannot
    reach the pre-grasp is still accepted for a holonomic base (it approaches by driving) when no plan has one
    that reaches all three.
    """
    poses = robot.profile.named_poses
    seed = robot.named_pose("pregrasp_high" if "pregrasp_high" in poses else "home")
    fallback = None
    for plan in plans:
        for target in (plan.grasp, plan.pregrasp):
            res = robot.solve_ik(target, base="planar", base_seed=base_guess, base_bounds=bounds, seed=seed)
            if not res.success:
                continue
            grasp = arm_solution(robot, res.base, plan.grasp, res.joints)
            if grasp is None or arm_solution(robot, res.base, plan.lift, grasp) is None:
                continue
            if arm_solution(robot, res.base, plan.pregrasp, grasp) is not None:
                return plan, res.base, grasp
            fallback = fallback or (plan, res.base, grasp)
    if fallback is not None and robot.profile.base.type == "holonomic":
        return fallback
    raise AssertionError(f"{robot.name}: no base pose reaches the grasp, pre-grasp and lift")


def arm_solution(robot, base: Pose2D, world_target: np.ndarray, seed: dict) -> dict | None:
    """Arm (and torso) joints putting the grasp frame at `world_target` with the base at `base`, or None."""
    res = robot.solve_ik(to_base(base, world_target), seed=seed)
    if not res.success:
        return None
    return {k: v for k, v in res.joints.items() if k not in robot.followers}


def _need(joints: dict | None, robot, what: str) -> dict:
    if joints is None:
        raise AssertionError(f"{robot.name}: no IK solution for the {what}")
    return joints


BACK_OFF = 0.40  # m: the arm is pre-shaped this far back from the grasp base pose, then the base drives in


def scripted_pick(body, robot, clock, plan: GraspPoses, base: Pose2D, seed: dict, descend_speed: float = 0.5):
    """Pre-shape the arm away from the table, drive in, descend, close, lift; returns {stage: (status, msg)}.

    The base starts BACK_OFF behind `base` (test set-up, no motion) so the arm moves to its pre-grasp in free
    space; then the base drives to `base`. When the arm alone cannot reach the pre-grasp (HSR reaches forward
    with its base, a holonomic one), the arm takes the grasp configuration and the base does the approach
    along the approach direction.
    """
    grasp = _need(arm_solution(robot, base, plan.grasp, seed), robot, "grasp")
    pre = arm_solution(robot, base, plan.pregrasp, grasp)
    lift = _need(arm_solution(robot, base, plan.lift, grasp), robot, "lift")
    if pre is None:
        if robot.profile.base.type != "holonomic":
            raise AssertionError(f"{robot.name}: the pre-grasp is out of the arm's reach")
        a = plan.grasp[:3, 3] - plan.pregrasp[:3, 3]
        pre, approach_by_base = grasp, True
    else:
        a, approach_by_base = np.array([math.cos(base.yaw), math.sin(base.yaw), 0.0]), False
    a = a.copy()
    a[2] = 0.0
    a = BACK_OFF * a / max(float(np.linalg.norm(a)), 1e-9)
    body.spawned.set_base_pose(Pose2D(base.x - a[0], base.y - a[1], base.yaw))
    log = {}
    # Through the profile's "pregrasp_high" (hand above table height), so the arm never sweeps low in front.
    high = {k: v for k, v in robot.named_pose("pregrasp_high").items() if k in pre}
    m_arm, m_open = body.arm.follow([high, pre]), body.gripper.open(plan.width)
    run(body, [m_arm, m_open], clock)
    log["pregrasp"] = (m_arm.status, m_arm.message)
    log["open"] = (m_open.status, m_open.message)
    m = body.base.move_to(base)
    run(body, m, clock)
    log["approach"] = (m.status, m.message)
    if not approach_by_base:
        m = body.arm.follow([grasp], speed_scale=descend_speed)
        run(body, m, clock)
        log["descend"] = (m.status, m.message)
    m = body.gripper.close()
    run(body, m, clock)
    log["close"] = (m.status, m.message)
    m = body.arm.follow([lift])
    run(body, m, clock)
    log["lift"] = (m.status, m.message)
    step(body, clock, 36)  # let a loose object fall back
    return log
