"""Arm planning for the skills: poses to joint waypoints with the robot's IK, straight lines, hand geometry.

Everything here is computed before a motion starts (inside one tick) and returns joint waypoints that the arm
follows with `body.arm.follow`. A straight Cartesian line is solved point by point, each IK seeded by the last
solution, and refused when a joint would jump (another IK branch), so the hand really moves along the line.
"""

from __future__ import annotations

import functools
import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence

import numpy as np

from robots.body import Pose2D

OUT_OF_REACH = 0.05  # m: a candidate pose whose informed IK attempts all end this far off gets no random restarts


class PlanningError(Exception):
    """No joint solution for a pose or a line; the message says which and why."""


class Unreachable(PlanningError):
    """The IK found no solution for a pose at all (after its seeds, library and restarts): trying the same pose
    again from another seed is not worth it."""


def arm_joints(robot) -> list[str]:
    """The joints the arm commands: torso and arm planning groups (coupled followers excluded)."""
    return [j for j in robot.group_joints if j not in robot.followers]


def arm_waypoint(robot, q: Mapping[str, float], margin: float = 1e-5) -> dict[str, float]:
    """The arm/torso part of a joint mapping, as a waypoint for `body.arm.follow` (kept just inside the
    joint limits, so a solution on a limit is not refused for a rounding error)."""
    out = {}
    for j in arm_joints(robot):
        if j in q:
            lo, hi = robot.limits(j)
            out[j] = float(min(max(float(q[j]), lo + margin), hi - margin))
    return out


def pose_matrix(position: Sequence[float], rotation: np.ndarray) -> np.ndarray:
    """A 4x4 pose from a position and a 3x3 rotation."""
    t = np.eye(4)
    t[:3, :3] = rotation
    t[:3, 3] = np.asarray(position, dtype=float)[:3]
    return t


def solve_pose(
    robot,
    target: np.ndarray,
    seed: Mapping[str, float],
    free_axis: Sequence[float] | None = None,
    what: str = "pose",
    **options,
) -> dict[str, float]:
    """Joint values (arm and torso, plus the seed's other joints) putting the grasp frame at `target`."""
    res = robot.solve_ik(target, seed=dict(seed), free_axis=free_axis, **options)
    if not res.success:
        p = target[:3, 3]
        raise Unreachable(
            f"no IK solution for the {what} at ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) in the base frame: {res.message}"
        )
    out = dict(seed)
    out.update(res.joints)
    return out


def solve_line(
    robot,
    start: np.ndarray,
    end: np.ndarray,
    rotation: np.ndarray,
    seed: Mapping[str, float],
    step: float = 0.02,
    max_joint_step: float = 0.35,
    what: str = "line",
    free_axis: Sequence[float] | None = None,
) -> list[dict[str, float]]:
    """Joint configurations along the straight line from `start` to `end` (base frame) at a fixed hand rotation.

    The first configuration is solved from `seed`, each next one from the previous; a joint moving more than
    `max_joint_step` (rad or m) between neighbours means the solver switched branches: PlanningError. With
    `free_axis` (grasp-frame coordinates), the hand may turn about that axis along the way (arms with fewer than
    six joints cannot keep every rotation along every line); the positions still follow the line.
    """
    start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    n = max(1, int(math.ceil(float(np.linalg.norm(end - start)) / step)))
    out: list[dict[str, float]] = []
    q = dict(seed)
    names = arm_joints(robot)
    speeds = robot.profile.velocity_limits  # small steps in time: a slow torso moves little when the arm can
    for i in range(n + 1):
        p = start + (end - start) * (i / n)
        q_new = solve_pose(
            robot,
            pose_matrix(p, rotation),
            q,
            free_axis=free_axis,
            what=f"{what} (point {i} of {n})",
            joint_speeds=speeds,
        )
        if out:
            jump = max(abs(q_new[j] - q[j]) for j in names)
            if jump > max_joint_step:
                raise PlanningError(
                    f"the {what} is not a smooth motion: a joint jumps {jump:.2f} between points {i - 1} and {i}"
                )
        out.append(q_new)
        q = q_new
    return out


def straight_up(robot, q: Mapping[str, float], height: float, what: str = "rise") -> list[dict[str, float]]:
    """Configurations moving the hand from its pose at `q` straight up by `height`, its rotation kept (empty
    when the IK cannot)."""
    hand = grasp_frame_pose(robot, q)
    try:
        return solve_line(robot, hand[:3, 3], hand[:3, 3] + [0.0, 0.0, height], hand[:3, :3], q, what=what)
    except PlanningError:
        return []


def joint_distance(robot, a: Mapping[str, float], b: Mapping[str, float]) -> float:
    """Largest difference of the arm joints between two configurations."""
    return max((abs(float(a.get(j, 0.0)) - float(b.get(j, 0.0))) for j in arm_joints(robot)), default=0.0)


def grasp_frame_pose(robot, q: Mapping[str, float]) -> np.ndarray:
    """The grasp frame in the base frame for joint values `q`."""
    return robot.frame_pose(robot.profile.grasp_frame, q)


def to_base(odom: Pose2D, point_map: Sequence[float]) -> np.ndarray:
    """A map-frame point in the robot's base frame."""
    return odom.inverse_transform_point(point_map)


def to_map(odom: Pose2D, point_base: Sequence[float]) -> np.ndarray:
    """A base-frame point in the map frame."""
    return odom.transform_point(point_base)


# --- hand geometry from the URDF -----------------------------------------------------------------------------


def _origin(el) -> np.ndarray:
    """4x4 of a URDF <origin> element (identity when absent)."""
    t = np.eye(4)
    if el is None:
        return t
    xyz = [float(v) for v in (el.get("xyz") or "0 0 0").split()]
    r, p, y = [float(v) for v in (el.get("rpy") or "0 0 0").split()]
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    t[:3, :3] = np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )
    t[:3, 3] = xyz
    return t


def _collision_points(link_el) -> list[np.ndarray]:
    """Corner points (link frame) of a link's box/cylinder/sphere collision shapes."""
    pts: list[np.ndarray] = []
    for col in link_el.findall("collision"):
        t = _origin(col.find("origin"))
        geom = col.find("geometry")
        if geom is None:
            continue
        local: list[list[float]] = []
        box, cyl, sph = geom.find("box"), geom.find("cylinder"), geom.find("sphere")
        if box is not None:
            sx, sy, sz = (float(v) / 2.0 for v in box.get("size").split())
            local = [[a * sx, b * sy, c * sz] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)]
        elif cyl is not None:
            r, h = float(cyl.get("radius")), float(cyl.get("length")) / 2.0
            local = [[a * r, b * r, c * h] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)]
        elif sph is not None:
            r = float(sph.get("radius"))
            local = [[a * r, b * r, c * r] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)]
        for v in local:
            pts.append((t @ np.array([*v, 1.0]))[:3])
    return pts


@functools.lru_cache(maxsize=16)
def _urdf_links(urdf_path: str) -> dict | None:
    """The URDF's <link> elements by name (None when the file cannot be read)."""
    try:
        root = ET.parse(urdf_path).getroot()
    except (OSError, ET.ParseError):
        return None
    return {el.get("name"): el for el in root.findall("link")}


def link_corners(robot, link: str) -> np.ndarray:
    """Corner points (link frame, N x 3) of the link's box/cylinder/sphere collision shapes from the URDF (a
    cylinder or sphere by its bounding box); empty when the link has none or the URDF cannot be read."""
    links = _urdf_links(str(robot.urdf_path)) or {}
    el = links.get(link)
    pts = _collision_points(el) if el is not None else []
    return np.array(pts, dtype=float).reshape(-1, 3)


@functools.lru_cache(maxsize=16)
def hand_links(robot) -> tuple[str, ...]:
    """The links that move with the hand: those below the last arm joint (palm, fingers, wrist parts after it)."""
    m = robot.model
    last = m.getJointId(robot.profile.planning_groups.arm[-1])

    def in_hand(j: int) -> bool:
        while j > 0:
            if j == last:
                return True
            j = m.parents[j]
        return False

    return tuple(f.name for f in m.frames if getattr(f.type, "name", str(f.type)) == "BODY" and in_hand(f.parentJoint))


def hand_corner_points(robot, q: Mapping[str, float], links: Sequence[str] | None = None) -> np.ndarray:
    """Base-frame corner points (N x 3) of the collision shapes of the hand's links at joints `q` (a link
    without a shape counts by its origin); `links` narrows the set (default `hand_links`)."""
    links = list(hand_links(robot) if links is None else links)
    if not links:
        return np.zeros((0, 3))
    poses = robot.frame_poses(links, q)
    out = []
    for link in links:
        t = poses[link]
        corners = link_corners(robot, link)
        out.append(corners @ t[:3, :3].T + t[:3, 3] if len(corners) else t[:3, 3][None, :])
    return np.vstack(out)


@functools.lru_cache(maxsize=16)
def _tip_depth_cached(urdf_path: str, robot_key: int, robot) -> float | None:
    links = _urdf_links(urdf_path)
    if links is None:
        return None
    prof = robot.profile
    q = robot.gripper_joint_values(None)
    grasp = robot.frame_pose(prof.grasp_frame, q)
    approach = grasp[:3, :3] @ np.asarray(prof.grasp_approach_axis, dtype=float)
    depth = None
    for pad in prof.gripper.finger_pad_links:
        el = links.get(pad)
        if el is None:
            continue
        t = robot.frame_pose(pad, q)
        for pt in _collision_points(el):
            world = t[:3, :3] @ pt + t[:3, 3]
            d = float(approach @ (world - grasp[:3, 3]))
            depth = d if depth is None else max(depth, d)
    return depth


def finger_tip_depth(robot, default: float = 0.03) -> float:
    """How far the finger pads reach beyond the grasp frame along the approach axis (m), from the URDF's
    collision boxes of the profile's finger-pad links; `default` when they cannot be read."""
    d = _tip_depth_cached(str(robot.urdf_path), id(robot), robot)
    return float(default if d is None else max(d, 0.0))


def current_joints(robot, body) -> dict[str, float]:
    """The body's measured joint positions, restricted to the joints of the kinematic model."""
    names = set(robot.joint_names)
    return {n: float(v) for n, v in body.joint_positions().items() if n in names}


def transit(robot, q_from: Mapping[str, float], q_to: Mapping[str, float], tol: float = 0.02) -> list[dict]:
    """Arm waypoints from `q_from` to `q_to` that keep the arm high near furniture: when the torso goes up it
    rises first (arm as it is), when it goes down the arm moves first and the torso follows last."""
    torso = [j for j in robot.profile.planning_groups.torso if j not in robot.followers]
    goal = arm_waypoint(robot, q_to)
    start = arm_waypoint(robot, q_from)
    up = {j: goal[j] for j in torso if j in goal and goal[j] > start.get(j, goal[j]) + tol}
    down = {j: goal[j] for j in torso if j in goal and goal[j] < start.get(j, goal[j]) - tol}
    out: list[dict] = []
    if up:
        out.append({**start, **up})
    if down:
        out.append({**goal, **{j: start[j] for j in down}})
    out.append(goal)
    return out
