"""Assisted grasping: a bounded fixed constraint that stands in for friction, under a strict contact rule.

The rule (DESIGN.md, honesty rules): after the fingers close, a grasp holds only when both finger-pad links
touch the same object and the object lies between them, i.e. its contact points on the two pads are on
opposite sides along the closing axis and each pad pushes on the object roughly along that axis (the contact
normals point from the object towards the pad that touches it). Only then is a fixed constraint created between
the hand and the object, at their current relative pose (nothing moves when it is created), with a bounded
maximum force. Proximity alone never creates a constraint. Releasing removes the constraint and the object falls
under physics.

While the constraint holds it stands in for the hand's contacts with the object too: collisions between the object
and the hand's links (palm, fingers, pads) are switched off, and "the pads still hold it" is a distance check.
Solving the pad contacts against the constraint tripled the cost of a physics step while the hand held something.
The object still collides with everything else, the rest of the robot included.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pybullet as p

# Contact normals must lie within this angle of the closing axis (a friction cone of mu = tan(60 deg) ~ 1.7 is
# generous; real pads have mu ~ 0.5-1, but the fingers of some robots close on an arc, not a line).
MAX_NORMAL_ANGLE = math.radians(60.0)
# The object's contact points on the two pads must be at least this far apart along the closing axis.
MIN_SEPARATION = 0.002
# Bodies this close touch (for a held object, whose contacts with the hand are not solved, a distance check).
TOUCH_DISTANCE = 0.002
# While held, a pad farther than this from the object has lost it. The constraint gives a little under load (the
# object pushed against something), and without contacts the pads do not follow it as squeezing fingers would.
PAD_LOST_DISTANCE = 0.01


@dataclass(frozen=True)
class GraspCheck:
    """Outcome of the contact rule: whether a grasp holds, on which object, and why (or why not)."""

    holds: bool
    object_id: int | None
    reason: str


def check_grasp(
    client: int,
    robot_id: int,
    pad_links: tuple[int, int],
    ignore: frozenset[int] = frozenset(),
    closing_axis=None,
    max_normal_angle: float = MAX_NORMAL_ANGLE,
) -> GraspCheck:
    """Apply the assisted-grasp contact rule to the current contacts of the two finger-pad links.

    `ignore` holds body ids that can never be grasped (floor, table, dishwasher, the robot itself).
    `closing_axis` is the world direction along which the fingers close (the profile's closing axis of the
    grasp frame); its sign does not matter. Without it, the line between the two pads' centres of mass is used.
    """
    pad_a, pad_b = pad_links
    contacts_a = _contacts_by_body(client, robot_id, pad_a, ignore)
    contacts_b = _contacts_by_body(client, robot_id, pad_b, ignore)
    if not contacts_a and not contacts_b:
        return GraspCheck(False, None, "no finger pad touches an object")
    common = sorted(set(contacts_a) & set(contacts_b))
    if not common:
        return GraspCheck(False, None, "the two finger pads do not touch the same object")
    pos_a = np.array(p.getLinkState(robot_id, pad_a, physicsClientId=client)[0])
    pos_b = np.array(p.getLinkState(robot_id, pad_b, physicsClientId=client)[0])
    axis = pos_b - pos_a if closing_axis is None else np.array(closing_axis, dtype=float)
    norm = float(np.linalg.norm(axis))
    if norm < 1e-9:
        return GraspCheck(False, None, "finger pads coincide")
    axis /= norm
    if float(axis @ (pos_b - pos_a)) < 0.0:  # orient it from pad A towards pad B
        axis = -axis
    cos_max = math.cos(max_normal_angle)
    reasons = []
    for body in common:
        ok, why = _between(contacts_a[body], contacts_b[body], axis, cos_max)
        if ok:
            return GraspCheck(True, body, "both pads touch the object from opposite sides")
        reasons.append(f"object {body}: {why}")
    return GraspCheck(False, None, "; ".join(reasons))


def _contacts_by_body(client: int, robot_id: int, link: int, ignore: frozenset[int]) -> dict[int, list]:
    """Contact points of one robot link, grouped by the other body (robot is body A in each point)."""
    out: dict[int, list] = {}
    for c in p.getContactPoints(bodyA=robot_id, linkIndexA=link, physicsClientId=client):
        other = c[2]
        if other == robot_id or other in ignore:
            continue
        out.setdefault(other, []).append(c)
    return out


def _between(points_a: list, points_b: list, axis: np.ndarray, cos_max: float) -> tuple[bool, str]:
    """Whether an object's contacts on pad A and pad B enclose it along `axis` (A -> B)."""
    # contactNormalOnB (index 7) points from the object (B) to the pad (A of the query).
    na = np.mean([c[7] for c in points_a], axis=0)
    nb = np.mean([c[7] for c in points_b], axis=0)
    na /= max(float(np.linalg.norm(na)), 1e-9)
    nb /= max(float(np.linalg.norm(nb)), 1e-9)
    if float(na @ -axis) < cos_max or float(nb @ axis) < cos_max:
        return False, "the pads do not push on it along the closing axis (it is not between them)"
    sa = np.mean([np.dot(c[6], axis) for c in points_a])  # positionOnB: the point on the object
    sb = np.mean([np.dot(c[6], axis) for c in points_b])
    if sb - sa < MIN_SEPARATION:
        return False, "its contact points on the two pads are not on opposite sides"
    return True, ""


class AssistedGrasp:
    """The constraint that holds a grasped object to the hand link, with a bounded force."""

    def __init__(
        self,
        client: int,
        robot_id: int,
        hand_link: int,
        pad_links: tuple[int, int],
        max_force: float = 30.0,
        ignore: frozenset[int] = frozenset(),
        hand_links: frozenset[int] = frozenset(),
    ) -> None:
        """`hand_links`: the links whose contacts with a held object the constraint stands for (the pads always)."""
        self.client = client
        self.robot_id = robot_id
        self.hand_link = hand_link
        self.pad_links = pad_links
        self.hand_links = frozenset(hand_links) | frozenset(pad_links)
        self.max_force = float(max_force)
        self.ignore = frozenset(ignore)
        self.object_id: int | None = None
        self.constraint_id: int | None = None
        self._rel: tuple | None = None  # object pose in the hand link's inertial frame at attach time

    @property
    def holding(self) -> bool:
        return self.constraint_id is not None

    def check(self, closing_axis=None) -> GraspCheck:
        """The contact rule on the current contacts (no side effect)."""
        return check_grasp(self.client, self.robot_id, self.pad_links, self.ignore, closing_axis)

    def attach(self, object_id: int) -> None:
        """Fix `object_id` to the hand at their current relative pose. Call only after `check()` held."""
        self.release()
        hand_pos, hand_orn = self._hand_pose()
        obj_pos, obj_orn = p.getBasePositionAndOrientation(object_id, physicsClientId=self.client)
        inv_pos, inv_orn = p.invertTransform(hand_pos, hand_orn)
        rel_pos, rel_orn = p.multiplyTransforms(inv_pos, inv_orn, obj_pos, obj_orn)
        cid = p.createConstraint(
            self.robot_id,
            self.hand_link,
            object_id,
            -1,
            p.JOINT_FIXED,
            (0, 0, 0),
            parentFramePosition=rel_pos,
            childFramePosition=(0, 0, 0),
            parentFrameOrientation=rel_orn,
            childFrameOrientation=(0, 0, 0, 1),
            physicsClientId=self.client,
        )
        p.changeConstraint(cid, maxForce=self.max_force, physicsClientId=self.client)
        self._collide_with_hand(object_id, False)
        self.constraint_id, self.object_id, self._rel = cid, object_id, (rel_pos, rel_orn)

    def release(self) -> int | None:
        """Remove the constraint; the object is left to physics. Returns the object that was held, if any."""
        held = self.object_id
        if self.constraint_id is not None:
            p.removeConstraint(self.constraint_id, physicsClientId=self.client)
        if held is not None:
            self._collide_with_hand(held, True)
        self.constraint_id, self.object_id, self._rel = None, None, None
        return held

    def _collide_with_hand(self, object_id: int, enable: bool) -> None:
        """Switch the collisions between `object_id` and the hand's links on or off."""
        for link in self.hand_links:
            p.setCollisionFilterPair(self.robot_id, object_id, link, -1, int(enable), physicsClientId=self.client)

    def drift(self) -> float:
        """How far (m) the held object has been pulled from where the constraint wants it (0 when not held)."""
        if self.object_id is None or self._rel is None:
            return 0.0
        hand_pos, hand_orn = self._hand_pose()
        want, _ = p.multiplyTransforms(hand_pos, hand_orn, *self._rel)
        have, _ = p.getBasePositionAndOrientation(self.object_id, physicsClientId=self.client)
        return math.dist(want, have)

    def pads_touching(self) -> bool:
        """Whether both finger pads are still within `PAD_LOST_DISTANCE` of the held object."""
        if self.object_id is None:
            return False
        return all(
            p.getClosestPoints(
                self.robot_id, self.object_id, PAD_LOST_DISTANCE, linkIndexA=link, physicsClientId=self.client
            )
            for link in self.pad_links
        )

    def _hand_pose(self) -> tuple:
        """The hand link's inertial frame in the world (the frame a constraint's parent offsets refer to)."""
        if self.hand_link < 0:
            return p.getBasePositionAndOrientation(self.robot_id, physicsClientId=self.client)
        st = p.getLinkState(self.robot_id, self.hand_link, computeForwardKinematics=1, physicsClientId=self.client)
        return st[0], st[1]
