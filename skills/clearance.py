"""Keeping the arm off the furniture the arena map describes: the table (its rectangle and height) and the
dishwasher's placing regions (as solid boxes), checks of joint-space motions, and a transit that goes around
the table when it must.

The arm is sampled as points: the origins of every link below the first arm joint (hand, fingers included) and
points along the lines between a joint and the next. A motion (straight legs in joint space, as the body
follows them) is clear when no sample along it comes within `margin` of the table's top slab. The hand, which
goes close to the table and into the racks on purpose, is checked by the corners of its links' collision shapes
(`skills.kinematics.hand_corner_points`) with smaller margins. The final slow approach to a grasp is not a
transit and is not checked by `path_clear`.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping

import numpy as np

from robots.body import Pose2D
from skills.kinematics import arm_waypoint, grasp_frame_pose, hand_corner_points, hand_links, transit

TABLE_SLAB = 0.25  # m below the top that count as the table (its top board and the space under its edge)


@functools.lru_cache(maxsize=16)
def _arm_frames(robot) -> tuple[str, ...]:
    """Names of the link frames that move with the arm (below its first joint)."""
    m = robot.model  # the robot's kinematic model: only its frame list and joint tree are read
    first = m.getJointId(robot.profile.planning_groups.arm[0])

    def below(j: int) -> bool:
        while j > 0:
            if j == first:
                return True
            j = m.parents[j]
        return False

    return tuple(f.name for f in m.frames if getattr(f.type, "name", str(f.type)) == "BODY" and below(f.parentJoint))


def arm_points(robot, q: Mapping[str, float], odom: Pose2D) -> np.ndarray:
    """Sample points (map frame, N x 3) of the arm at joints `q` with the base at `odom`."""
    frames = _arm_frames(robot)
    poses = robot.frame_poses(list(frames), q)
    pts = np.array([poses[f][:3, 3] for f in frames])
    # points between consecutive link origins (the links themselves)
    mids = [pts[i] + (pts[i + 1] - pts[i]) * t for i in range(len(pts) - 1) for t in (0.25, 0.5, 0.75)]
    allp = np.vstack([pts, np.array(mids)]) if mids else pts
    c, s = math.cos(odom.yaw), math.sin(odom.yaw)
    rot = np.array([[c, -s], [s, c]])
    out = allp.copy()
    out[:, :2] = allp[:, :2] @ rot.T + [odom.x, odom.y]
    return out


def hits_table(arena, points: np.ndarray, margin: float) -> bool:
    """Whether any point lies within `margin` of the table's top slab."""
    hx, hy = arena.table_size[0] / 2.0 + margin, arena.table_size[1] / 2.0 + margin
    top = float(arena.table_height) + margin
    pts = np.asarray(points, dtype=float)
    near = pts[(pts[:, 2] <= top) & (pts[:, 2] >= top - TABLE_SLAB - margin)]
    if not len(near):
        return False
    cx, cy = arena.table_center
    c, s = math.cos(arena.table_yaw), math.sin(arena.table_yaw)
    dx, dy = near[:, 0] - cx, near[:, 1] - cy
    lx, ly = c * dx + s * dy, -s * dx + c * dy
    return bool(np.any((np.abs(lx) <= hx) & (np.abs(ly) <= hy)))


def leg_samples(q_start: Mapping[str, float], waypoints: list[dict], resolution: float):
    """The configurations along the straight joint-space legs from `q_start` through `waypoints`, as the body
    follows them: every `resolution` (rad or m) of the leg's largest joint move, each leg's end included."""
    q = dict(q_start)
    for wp in waypoints:
        goal = {**q, **wp}
        delta = max((abs(goal[j] - q.get(j, goal[j])) for j in wp), default=0.0)
        n = max(1, int(math.ceil(delta / resolution)))
        for i in range(1, n + 1):
            yield {j: q[j] + (goal[j] - q[j]) * i / n if j in wp else q[j] for j in q}
        q = goal


def path_clear(
    robot,
    q_start: Mapping[str, float],
    waypoints: list[dict],
    odom: Pose2D,
    arena,
    margin: float = 0.04,
    resolution: float = 0.05,
    hand_margin: float = 0.0,
    objects=(),
) -> bool:
    """Whether the joint-space legs from `q_start` through `waypoints` keep the arm off the table: its link
    origins `margin` away, and the corners of the hand's collision shapes (a finger's origin is at its root, not
    its tip) `hand_margin` away, since the hand goes close to the table on purpose (a glass's pre-grasp).
    `objects`: boxes (as `object_boxes` gives them) that neither may enter on the way; the end itself, where
    the caller wants the hand to be, is not checked against them."""
    samples = list(leg_samples(q_start, waypoints, resolution))
    for k, qi in enumerate(samples):
        arm = arm_points(robot, qi, odom)
        hand = to_map(hand_corner_points(robot, qi), odom)
        if hits_table(arena, arm, margin) or hits_table(arena, hand, hand_margin):
            return False
        if objects and k < len(samples) - 1 and (inside_any(arm, objects) or inside_any(hand, objects)):
            return False
    return True


def object_boxes(records, arena, margin: float = 0.02) -> list[tuple[np.ndarray, np.ndarray]]:
    """Boxes (lower and upper corner, map frame) around perceived objects on the table: their extent along the
    table's sides (a record's `size`) and their height, grown by `margin`, from the table top up."""
    c, s = abs(math.cos(arena.table_yaw)), abs(math.sin(arena.table_yaw))
    base = float(arena.table_height)
    out = []
    for rec in records:
        centre = np.asarray(rec.get("center", rec["centroid"]), dtype=float)
        sx, sy, sz = (float(v) for v in rec.get("size", (0.0, 0.0, 0.0)))
        half = np.array([0.5 * (c * sx + s * sy) + margin, 0.5 * (s * sx + c * sy) + margin])
        top = base + float(rec.get("height", sz)) + margin
        out.append((np.array([*(centre[:2] - half), base]), np.array([*(centre[:2] + half), top])))
    return out


def safe_transit(
    robot,
    q_from: Mapping[str, float],
    q_to: Mapping[str, float],
    odom: Pose2D,
    arena,
    margin: float = 0.04,
    objects=(),
) -> list[dict] | None:
    """Arm waypoints from `q_from` to `q_to` that keep the arm off the table (and out of `objects`, see
    `path_clear`): the torso-first/arm-first transit, or one through the profile's `pregrasp_high` pose, or one
    through the torso raised to its top (the first that is clear); None when none is."""
    q_from = dict(q_from)
    options = [transit(robot, q_from, q_to)]
    poses = robot.profile.named_poses
    high = None
    if "pregrasp_high" in poses:
        high = {**q_from, **robot.named_pose("pregrasp_high")}
        options.append(transit(robot, q_from, high) + transit(robot, high, q_to))
    torso = [j for j in robot.profile.planning_groups.torso if j not in robot.followers]
    if torso:
        top = dict(q_from)
        for j in torso:
            top[j] = robot.limits(j)[1]
        options.append([arm_waypoint(robot, top)] + transit(robot, top, q_to))
        if high is not None:
            high_top = {**high, **{j: top[j] for j in torso}}
            options.append([arm_waypoint(robot, top), arm_waypoint(robot, high_top)] + transit(robot, high_top, q_to))
    for path in options:
        if path_clear(robot, q_from, path, odom, arena, margin, objects=objects):
            return path
    return None


@functools.lru_cache(maxsize=16)
def _body_frames(robot) -> tuple[str, ...]:
    """The arm frames that are not part of the hand (not below the last arm joint): these must stay clear of
    the table even during a grasp, when the hand itself is meant to be close to it."""
    hand = set(hand_links(robot))
    return tuple(f for f in _arm_frames(robot) if f not in hand)


def arm_clear_of_table(
    robot, q: Mapping[str, float], odom: Pose2D, arena, margin: float = 0.07, hand_margin: float = 0.015
) -> bool:
    """Whether the arm links above the hand (elbow, forearm, wrist) keep `margin` from the table at `q`, and the
    collision shapes of the hand's own links (not the finger pads, which go close to the table on purpose) keep
    `hand_margin`."""
    frames = _body_frames(robot)
    if frames and hits_table(arena, _map_points(robot, frames, q, odom), margin):
        return False
    pads = set(robot.profile.gripper.finger_pad_links) | {robot.profile.grasp_frame}
    hand = [f for f in hand_links(robot) if f not in pads]
    return not (hand and hits_table(arena, to_map(hand_corner_points(robot, q, hand), odom), hand_margin))


GROW = 0.05  # m the dishwasher's boxes are grown by, for the thickness of the arm's links


def dishwasher_boxes_by_name(arena, margin: float = GROW) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The placing regions as solid boxes reaching down to the floor (what holds a rack or a tray stands
    under it), as (lower corner, upper corner) pairs in the map frame, grown by `margin`, by region name."""
    out = {}
    for name, region in arena.placing_regions.items():
        c, s = np.asarray(region.center, dtype=float), np.asarray(region.size, dtype=float)
        lo, hi = c - s / 2.0 - margin, c + s / 2.0 + margin
        lo[2] = 0.0
        out[name] = (lo, hi)
    return out


def inside_any(points: np.ndarray, boxes) -> bool:
    """Whether any of the points (N x 3) lies in any of the (lower corner, upper corner) boxes."""
    return any(np.any(np.all((points >= lo) & (points <= hi), axis=1)) for lo, hi in boxes)


def to_map(pts: np.ndarray, odom: Pose2D) -> np.ndarray:
    """Base-frame points (N x 3) in the map frame."""
    c, s = math.cos(odom.yaw), math.sin(odom.yaw)
    out = pts.copy()
    out[:, :2] = pts[:, :2] @ np.array([[c, -s], [s, c]]).T + [odom.x, odom.y]
    return out


def _map_points(robot, frames, q, odom: Pose2D) -> np.ndarray:
    """Map-frame origins of `frames` at joints `q`."""
    poses = robot.frame_poses(list(frames), q)
    return to_map(np.array([poses[f][:3, 3] for f in frames]), odom)


def other_boxes(boxes, hand_boxes) -> list:
    """The boxes of `boxes` that are not among `hand_boxes` (the same box objects, as `dishwasher_boxes_by_name`
    gives them)."""
    return [b for b in boxes if not any(b[0] is h[0] for h in hand_boxes)]


def arm_clear_of_boxes(
    robot,
    q: Mapping[str, float],
    odom: Pose2D,
    boxes,
    hand_boxes=(),
    gap: float = 0.01,
    top: float = 0.01,
    carried: np.ndarray | None = None,
) -> bool:
    """Whether the arm keeps out of `boxes` (as `dishwasher_boxes_by_name` gives them, grown by `GROW`) at `q`.

    The arm counts by its link origins, which the growth keeps a link's thickness away. The hand (below the
    last arm joint) counts by the corners of its collision shapes, which must keep `gap` from the real boxes;
    it may enter `hand_boxes` (the region it places into and those around it), but only `gap` inside their
    sides or `top` metres above their tops, so that it does not catch on the walls. `carried`: points of an
    object in the hand, in the grasp frame (`skills.placing.carried_points`), which must keep `gap` from every
    box but `hand_boxes`.
    """
    body = _map_points(robot, _body_frames(robot), q, odom)
    if inside_any(body, boxes):
        return False
    if not hand_links(robot):
        return True
    hand = to_map(hand_corner_points(robot, q), odom)
    shrink = np.full(3, GROW - gap)
    lift = np.array([GROW - gap, GROW - gap, 0.0])  # the boxes reach down to the floor: keep their bottoms
    others = [(lo + lift, hi - shrink) for lo, hi in other_boxes(boxes, hand_boxes)]
    if inside_any(hand, others):
        return False
    if carried is not None and len(carried):
        g = grasp_frame_pose(robot, q)
        if inside_any(to_map(carried @ g[:3, :3].T + g[:3, 3], odom), others):
            return False
    for lo, hi in hand_boxes:
        lo, hi = lo + lift, hi - shrink  # the real box grown by `gap`
        inside = np.all((hand >= lo) & (hand <= hi + [0.0, 0.0, top]), axis=1)
        deep = np.all((hand[:, :2] >= lo[:2] + 2 * gap) & (hand[:, :2] <= hi[:2] - 2 * gap), axis=1)
        if np.any(inside & ~deep):
            return False
    return True


def path_clear_of_boxes(
    robot,
    q_start: Mapping[str, float],
    waypoints: list[dict],
    odom: Pose2D,
    boxes,
    hand_boxes=(),
    resolution: float = 0.08,
    carried: np.ndarray | None = None,
) -> bool:
    """Whether the joint-space legs from `q_start` through `waypoints` keep the arm (and what it carries, see
    `arm_clear_of_boxes`) out of `boxes`."""
    return all(
        arm_clear_of_boxes(robot, qi, odom, boxes, hand_boxes, carried=carried)
        for qi in leg_samples(q_start, waypoints, resolution)
    )
