"""Visual verification of a grasp (the paper's §III-B): look again; is the object still on the table?"""

from __future__ import annotations

import math

import numpy as np
from pydantic import Field

from executive.registry import skill
from executive.skill import In, Out
from skills.head import look_angles
from skills.kinematics import current_joints, grasp_frame_pose
from skills.manipulation import closed_on_nothing
from skills.perceive import LooksAtTable, PerceptionParams

HELD_MARGIN = 0.02  # m added around the object in the hand when it is masked out of the verification frame


def still_there(
    records: list[dict], old: dict, use_distance: bool, distance: float, use_box: bool, box_margin: float
) -> dict | None:
    """The detection that shows the grasp failed, or None.

    The paper's rule: an object of the same class and colour within `distance` of the old centroid. The
    Pumas' code's rule: a detection of the same colour (and, here, class) whose centroid lies inside the old
    object's box (grown by `box_margin`). Distances are 3D, so an object lifted in the hand is not on the table.
    """
    old_c = np.asarray(old["centroid"], dtype=float)
    lo = np.asarray(old.get("box_min", old_c), dtype=float) - box_margin
    hi = np.asarray(old.get("box_max", old_c), dtype=float) + box_margin
    for r in records:
        if r["class"] != old["class"] or r["colour"] != old["colour"]:
            continue
        c = np.asarray(r["centroid"], dtype=float)
        if use_distance and math.dist(c, old_c) <= distance:
            return r
        if use_box and bool(np.all(c >= lo) and np.all(c <= hi)):
            return r
    return None


@skill("verify_grasp")
class VerifyGrasp(LooksAtTable):
    """Look at where the target was: FAILURE if it is still there (the grasp failed), SUCCESS otherwise.

    Reads `target` (the record of the object before the grasp) and, with `use_gripper`, `opening` (the finger
    opening after closing, when set) and the live finger opening (a joint state), so that an object that slipped
    out after the grasp is noticed too. With `grasp` (what `reach` wrote), the object in the hand is masked out
    of the frame with the robot's own body: a clear glass held in front of the camera shows the table through
    it, without depth, as a glass standing on the table would. Writes `objects` (what it saw). RUNNING while the
    head turns and the frame is taken; SUCCESS when no detection of the same class and colour is within
    `distance` of the old centroid nor has its centroid inside the old box (each rule can be switched off) and,
    with `use_gripper`, neither opening says the fingers closed on nothing; FAILURE otherwise, or on `timeout`.
    """

    class Params(PerceptionParams):
        use_distance: bool = Field(True, description="rule 1: same class and colour within `distance`")
        distance: float = Field(0.05, gt=0.0, description="rule 1 radius around the old centroid (m)")
        use_box: bool = Field(True, description="rule 2: a centroid inside the old object's box")
        box_margin: float = Field(0.01, ge=0.0, description="rule 2: the box grown by this much (m)")
        use_gripper: bool = Field(True, description="also FAILURE when the fingers closed completely")
        empty_opening: float = Field(0.004, ge=0.0, description="opening above the minimum meaning empty (m)")
        look: bool = Field(True, description="turn the head to the old centroid before looking")
        settle: float = Field(0.3, ge=0.0, description="sim seconds to wait before taking the frame")
        tag: str = Field("verify_grasp", description="tag of the saved frame")

    ports = {
        "target": In(dict, "/task/target", "the object as it was before the grasp"),
        "opening": In(float, "/task/grasp_opening", "finger opening after closing", required=False),
        "grasp": In(dict, "/task/grasp", "the grasp `reach` made (where the object sits in the hand)", required=False),
        "objects": Out(list, "/perception/verify_objects", "what the check saw"),
    }

    def held_box(self, q: dict) -> tuple[np.ndarray, np.ndarray] | None:
        """A cube around the object's centre in the hand, as large as the object's largest extent."""
        grasp, old = self.read("grasp", None), self.read("target")
        if grasp is None or "object_offset" not in grasp:
            return None
        hand = grasp_frame_pose(self.robot, q)
        pose = hand.copy()
        pose[:3, 3] = hand[:3, :3] @ np.asarray(grasp["object_offset"], dtype=float) + hand[:3, 3]
        size = old.get("size", [0.0, 0.0, 0.0])
        half = max(float(size[0]), float(size[1]), float(old.get("height", 0.0))) / 2.0 + HELD_MARGIN
        return pose, np.full(3, half)

    def run(self):
        prm = self.params
        old = self.read("target")
        if prm.use_gripper:
            closed = self.read("opening", None)
            live = float(self.body.gripper.opening())
            opening = live if closed is None else min(float(closed), live)
            if closed_on_nothing(self.robot, opening, prm.empty_opening):
                self.feedback_message = f"the fingers closed on nothing ({opening * 1000:.0f} mm)"
                return False
        if prm.look:
            odom = self.body.odometry()
            point = odom.inverse_transform_point(old["centroid"])
            pan, tilt = look_angles(self.robot, point, current_joints(self.robot, self.body))
            yield self.body.head.look(pan, tilt)
        frame, odom = yield from self.take_frame()
        found, records = self.detect(frame, odom)
        self.write("objects", records)
        hit = still_there(records, old, prm.use_distance, prm.distance, prm.use_box, prm.box_margin)
        ok = hit is None
        what = f"{old['colour']} {old['class']}"
        if ok:
            self.feedback_message = f"the {what} has left the table"
        else:
            d = math.dist(hit["centroid"], old["centroid"])
            self.feedback_message = f"the {what} is still on the table ({d * 100:.1f} cm from where it was)"
        self.save(frame, found, records, prm.tag, f"{self.name}: {self.feedback_message}")
        return ok
