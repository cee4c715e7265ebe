"""Class-specific grasp poses (the paper's §III-A), as pure geometry.

Given an object record (`skills.tabletop`) and the robot's base pose, `plan_grasp` returns where the grasp frame
(the point between the finger pads) goes, how the hand is turned, and along which line it comes in:

- glass: from the side, moving parallel to the table towards the centroid, at a safe height above the table
  (the paper's yaw = 90 deg: the approach axis is horizontal, the fingers close horizontally across the glass).
  A hand may come in pitched down by `glass_pitch` instead, its fingers still closing horizontally across the
  upright glass: its wrist then rides above the grasp point, which lets it lower the glass between a rack's
  walls that a level hand and arm would have to stay above;
- dish and bowl: from above at the rim point nearest to the robot (the Pumas' minPoint.x edge), the approach
  axis pointing down and the fingers closing radially across the rim (roll = pitch = yaw = 0 in the paper);
- cutlery: from above, the fingers closing across its principal axis, i.e. the hand's roll follows the axis,
  roll = atan2(e_y, e_x); where along the axis: the paper's centroid, moved by default to the middle of the
  object's length (the centroid is pulled towards a spoon's or fork's wide head, and fingers closing on the
  curved head let it slip; at the middle they close on the handle).

Each plan also gives a pre-grasp pose `pregrasp_distance` back along the approach axis (above the object for
top-down grasps, in front of it at the same height for the glass) from which the hand descends slowly.

All vectors are in the frame of the given pose (the map frame when the base pose is the odometry); `in_base`
expresses a plan in the robot's base frame for the arm's inverse kinematics.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from robots.body import Pose2D

DOWN = np.array([0.0, 0.0, -1.0])
UP = np.array([0.0, 0.0, 1.0])


class GraspGeometry(BaseModel):
    """Numbers of the class-specific grasps (skill parameters of `reach`, `approach_base` and `place`)."""

    model_config = ConfigDict(extra="forbid")

    glass_height_fraction: float = Field(0.65, gt=0, lt=1, description="glass grasp height, fraction of its height")
    glass_min_height: float = Field(
        0.06, ge=0, description="lowest glass grasp height above the table, m (a clear glass shows little depth)"
    )
    glass_max_height: float = Field(0.09, gt=0, description="highest glass grasp height above the table, m")
    glass_pitch: float = Field(
        0.0,
        ge=0.0,
        lt=math.pi / 3,
        description="the side approach to a glass comes down this much from the horizontal (rad; the fingers "
        "still close level across it); 0 is the paper's approach parallel to the table",
    )
    glass_depth_offset: float = Field(
        0.0,
        description="shift of the glass grasp along the approach, m (its "
        "depth is missing on the glass, so the centroid can sit at its front)",
    )
    rim_inset: float = Field(0.015, ge=0, description="grasp point this far inside the dish/bowl rim, m")
    rim_depth: float = Field(0.02, ge=0, description="pads reach this far below the rim of a bowl, m")
    tip_clearance: float = Field(
        0.002, ge=0, description="cutlery: finger tips this far above the table top (an upturned spoon lies lower), m"
    )
    pregrasp_distance: float = Field(0.15, gt=0, description="pre-grasp distance back along the approach, m")
    min_pregrasp_distance: float = Field(
        0.06, gt=0, description="shortest pre-grasp distance tried when the full one is out of reach, m"
    )
    side_pregrasp_distance: float = Field(0.12, gt=0, description="pre-grasp distance for a side grasp, m")
    lift_height: float = Field(0.15, ge=0, description="lift after closing, m")
    rim_yaw_tolerance: float = Field(
        0.5, ge=0, description="dish/bowl: fingers may close this far off the radial direction (rad)"
    )
    cutlery_yaw_tolerance: float = Field(
        0.2, ge=0, description="cutlery: fingers may close this far off square to its axis (rad)"
    )
    cutlery_toward_middle: float = Field(
        1.0,
        ge=0,
        le=1,
        description="cutlery: share of the way from the centroid (pulled towards the wide head) to the middle "
        "of its length where the fingers close (0: the centroid; 1: the middle, on the narrow handle)",
    )
    cutlery_propped_height: float = Field(
        0.025,
        gt=0,
        description="cutlery seen taller than this leans on something (a plate's rim): the finger tips close "
        "`cutlery_propped_tip_below` under its centroid instead of at the table, m",
    )
    cutlery_propped_tip_below: float = Field(0.005, ge=0, description="see `cutlery_propped_height`, m")
    dish_tip_clearance: float = Field(
        0.008, ge=0, description="dish: finger tips this far above the table, clear of the plate's base (m)"
    )


@dataclass
class GraspPlan:
    """A grasp of one object: the grasp-frame target, its approach line and the hand's axes.

    `approach` is the unit direction in which the hand moves when it closes in (down for top-down grasps);
    `closing` the unit direction along which the fingers close; `free_axis` (grasp-frame coordinates), when
    given, is an axis about which the hand may turn without changing the grasp (a glass from any side).
    `hold_depth` is how far the object reaches below the grasp point (used to release it at a low height).
    """

    object_class: str
    position: np.ndarray
    approach: np.ndarray
    closing: np.ndarray
    pregrasp_distance: float
    lift_height: float
    hold_depth: float
    opening: float | None = None
    free_vertical: bool = False
    yaw_tolerance: float = 0.0
    notes: dict = field(default_factory=dict)

    @property
    def pregrasp(self) -> np.ndarray:
        """The pre-grasp position, `pregrasp_distance` back along the approach."""
        return self.position - self.pregrasp_distance * self.approach

    @property
    def side_grasp(self) -> bool:
        """True when the hand holds the object from its side: the approach (nearly) parallel to the table, or
        pitched down towards an upright object the fingers close level across (a glass)."""
        return self.free_vertical or abs(float(self.approach[2])) < 0.5

    def line(self, step: float = 0.02) -> list[np.ndarray]:
        """Positions from the pre-grasp to the grasp, about `step` apart (both ends included)."""
        n = max(1, int(math.ceil(self.pregrasp_distance / step)))
        return [self.pregrasp + (self.position - self.pregrasp) * (i / n) for i in range(n + 1)]

    def in_base(self, base: Pose2D) -> GraspPlan:
        """The same plan expressed in the frame of `base` (a pose in this plan's frame)."""
        c, s = math.cos(base.yaw), math.sin(base.yaw)
        rot_t = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
        pos = base.inverse_transform_point(self.position)
        return replace(self, position=pos, approach=rot_t @ self.approach, closing=rot_t @ self.closing)

    def paper_angles(self) -> tuple[float, float, float]:
        """(roll, pitch, yaw) of the hand as the paper gives them.

        yaw is 90 deg when the hand moves parallel to the table (glass), else 0, and pitch how far a side
        approach comes down from the horizontal (`glass_pitch`; 0 in the paper); for a top-down grasp, roll is
        the direction (about the table normal) of the line between the finger pads' gap, i.e. perpendicular
        to the closing axis: for cutlery, its principal axis.
        """
        if self.side_grasp:
            return 0.0, math.asin(min(max(-float(self.approach[2]), -1.0), 1.0)), math.pi / 2.0
        gap = np.cross(UP, self.closing)
        return math.atan2(float(gap[1]), float(gap[0])), 0.0, 0.0


def _unit(v: np.ndarray) -> np.ndarray:
    n = float(np.linalg.norm(v))
    if n < 1e-9:
        raise ValueError("zero-length direction")
    return v / n


def _horizontal(v) -> np.ndarray:
    out = np.array([float(v[0]), float(v[1]), 0.0])
    return out


def plan_grasp(
    record: dict,
    base: Pose2D,
    table_height: float,
    geometry: GraspGeometry,
    tip_depth: float = 0.03,
    max_opening: float | None = None,
    reach_origin: np.ndarray | None = None,
) -> GraspPlan:
    """The class-specific grasp of `record` for a robot standing at `base` (both in the same frame).

    `tip_depth` is how far the finger tips reach beyond the grasp frame along the approach axis; top-down grasps
    keep the tips `tip_clearance` above the table. `reach_origin` (default: the base position) is the point from
    which a side grasp approaches horizontally.
    """
    cls = record["class"]
    g = geometry
    centroid = np.asarray(record["centroid"], dtype=float)
    height = max(float(record.get("height", 0.0)), 0.0)
    origin = np.array([base.x, base.y, 0.0]) if reach_origin is None else np.asarray(reach_origin, dtype=float)
    toward = _horizontal(centroid - origin)
    if np.linalg.norm(toward) < 1e-6:
        toward = np.array([math.cos(base.yaw), math.sin(base.yaw), 0.0])
    toward = _unit(toward)
    top_down_z = table_height + tip_depth + g.tip_clearance
    if cls == "glass":
        z = table_height + float(np.clip(g.glass_height_fraction * height, g.glass_min_height, g.glass_max_height))
        pos = np.array([centroid[0], centroid[1], z]) + g.glass_depth_offset * toward
        closing = _unit(np.cross(UP, toward))
        approach = math.cos(g.glass_pitch) * toward + math.sin(g.glass_pitch) * DOWN
        return GraspPlan(
            cls,
            pos,
            approach,
            closing,
            g.side_pregrasp_distance,
            g.lift_height,
            hold_depth=z - table_height,
            opening=max_opening,
            free_vertical=True,
        )
    if cls in ("dish", "bowl"):
        center = np.asarray(record.get("center", centroid), dtype=float)
        radius = float(record.get("radius", 0.0))
        radial = -toward  # from the centre towards the robot: the rim point nearest to it
        rim_r = max(radius - g.rim_inset, 0.0)
        rim_xy = center[:2] + rim_r * radial[:2]
        dish_z = table_height + tip_depth + g.dish_tip_clearance
        z = max(table_height + height - g.rim_depth, dish_z) if cls == "bowl" else dish_z
        pos = np.array([rim_xy[0], rim_xy[1], z])
        return GraspPlan(
            cls,
            pos,
            DOWN.copy(),
            radial,
            g.pregrasp_distance,
            g.lift_height,
            hold_depth=z - table_height,
            opening=max_opening,
            yaw_tolerance=g.rim_yaw_tolerance,
            notes={"rim_radius": rim_r},
        )
    if cls == "cutlery":
        axis = np.asarray(record.get("axis", [1.0, 0.0]), dtype=float)
        axis3 = _unit(np.array([axis[0], axis[1], 0.0]))
        closing = _unit(np.cross(UP, axis3))  # across the principal axis
        middle = np.asarray(record.get("center", centroid), dtype=float)
        along = float(np.dot(middle[:2] - centroid[:2], axis3[:2])) * g.cutlery_toward_middle
        z = top_down_z
        if height > g.cutlery_propped_height:  # it leans on something: close around its middle, not at the table
            z = max(z, centroid[2] + tip_depth - g.cutlery_propped_tip_below)
        pos = np.array([centroid[0] + along * axis3[0], centroid[1] + along * axis3[1], z])
        return GraspPlan(
            cls,
            pos,
            DOWN.copy(),
            closing,
            g.pregrasp_distance,
            g.lift_height,
            hold_depth=pos[2] - table_height,
            opening=max_opening,
            yaw_tolerance=g.cutlery_yaw_tolerance,
            notes={"roll": math.atan2(axis3[1], axis3[0])},
        )
    raise ValueError(f"no grasp for class {cls!r}; classes: glass, dish, bowl, cutlery")


def for_robot(geometry: GraspGeometry, profile) -> GraspGeometry:
    """`geometry` with the robot profile's `grasp_geometry` numbers (its hand's) in place of the defaults; a
    number the tree set explicitly stays as the tree set it."""
    own = dict(getattr(profile, "grasp_geometry", None) or {})
    keep = geometry.model_fields_set
    update = {k: v for k, v in own.items() if k not in keep}
    if not update:
        return geometry
    return GraspGeometry(**{**geometry.model_dump(exclude_unset=True), **update})


def flipped(plan: GraspPlan) -> GraspPlan:
    """The same grasp with the hand turned half a turn about the approach (fingers swapped)."""
    return replace(plan, closing=-plan.closing)
