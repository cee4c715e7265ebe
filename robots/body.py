"""The `Body` protocol: everything a skill may know of, and do with, a robot.

A skill sees the robot only through this protocol, so the simulated body (`world.SimBody`) can be replaced by a
ROS body on the real robot. What it offers is what a real robot senses and commands:

- sensing: RGB-D frames from the head camera, joint states, base odometry, the gripper's opening;
- commanding: base motion, head pan/tilt, arm (and torso) joint trajectories, gripper open/close.

Every command is non-blocking. It returns a `Motion` handle at once; the motion advances while the world is
stepped, and the skill polls `handle.status` on each tick. `handle.cancel()` stops the motion and leaves the
robot still. Nothing here blocks, sleeps or steps physics.

Frames: the world ("map") frame has z up. The robot's base frame is its base footprint on the floor, x forward,
y left. `odometry()` gives the base pose in the map frame.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np


class MotionStatus(enum.Enum):
    """Life cycle of a commanded motion."""

    RUNNING = "running"
    SUCCEEDED = "succeeded"
    FAILED = "failed"  # blocked, collided, out of limits: see Motion.message
    CANCELLED = "cancelled"


@runtime_checkable
class Motion(Protocol):
    """Handle of a commanded motion, polled by the skill that started it."""

    @property
    def status(self) -> MotionStatus: ...

    @property
    def message(self) -> str: ...

    def cancel(self) -> None:
        """Stop the motion where it is; the robot stays still afterwards."""


@dataclass(frozen=True)
class Pose2D:
    """A planar pose (x, y in metres, yaw in radians)."""

    x: float
    y: float
    yaw: float

    def matrix(self) -> np.ndarray:
        """The 4x4 homogeneous transform of this pose (z = 0)."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        t = np.eye(4)
        t[:2, :2] = [[c, -s], [s, c]]
        t[0, 3], t[1, 3] = self.x, self.y
        return t

    def transform_point(self, point: Sequence[float]) -> np.ndarray:
        """Map a point from this pose's frame into the parent frame."""
        p = np.asarray(point, dtype=float)
        out = self.matrix()[:3, :3] @ p[:3] + np.array([self.x, self.y, 0.0])
        return out

    def inverse_transform_point(self, point: Sequence[float]) -> np.ndarray:
        """Map a point from the parent frame into this pose's frame."""
        p = np.asarray(point, dtype=float)
        return self.matrix()[:3, :3].T @ (p[:3] - np.array([self.x, self.y, 0.0]))


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics of a camera image (pixels)."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    @classmethod
    def from_fov(cls, width: int, height: int, horizontal_fov: float) -> CameraIntrinsics:
        """Square-pixel intrinsics from the horizontal field of view (radians)."""
        f = (width / 2.0) / math.tan(horizontal_fov / 2.0)
        return cls(width, height, f, f, (width - 1) / 2.0, (height - 1) / 2.0)

    def matrix(self) -> np.ndarray:
        """The 3x3 camera matrix K."""
        return np.array([[self.fx, 0, self.cx], [0, self.fy, self.cy], [0, 0, 1.0]])


@dataclass
class CameraFrame:
    """One RGB-D frame as the robot's camera delivers it.

    `rgb` is HxWx3 uint8, `depth` HxW float32 in metres along the optical axis with NaN where the sensor gave no
    reading. `camera_pose` is the optical frame (z forward, x right, y down) in the robot's base frame, computed
    from the joint states the robot measured when the frame was taken.
    """

    rgb: np.ndarray
    depth: np.ndarray
    intrinsics: CameraIntrinsics
    camera_pose: np.ndarray
    stamp: float


@dataclass(frozen=True)
class Region:
    """An axis-aligned box in the map frame: a placing target known from the arena map."""

    center: tuple[float, float, float]
    size: tuple[float, float, float]


@dataclass
class ArenaMap:
    """What a team knows of the arena before the run, as it would from its own map.

    Named places are base poses in the map frame (`table`, `dishwasher`, `exit`, ...). The table is given by
    its top height and its rectangle; the dishwasher by its placing regions (`rack`, `basket`, optionally
    `tray`). `keep_out` holds the floor areas besides the table that the base must stay out of (the dishwasher
    and its open door), convex polygons in the map frame. It carries no knowledge of the objects on the table.
    """

    places: dict[str, Pose2D]
    table_height: float
    table_center: tuple[float, float]
    table_size: tuple[float, float]
    table_yaw: float = 0.0
    placing_regions: dict[str, Region] = field(default_factory=dict)
    keep_out: dict[str, tuple[tuple[float, float], ...]] = field(default_factory=dict)

    def keep_out_distance(self, x: float, y: float) -> float:
        """Distance (m) from a floor point to the nearest keep-out area (0 inside one; inf when there are none)."""
        return min((point_polygon_distance((x, y), poly) for poly in self.keep_out.values()), default=math.inf)


def point_polygon_distance(point: Sequence[float], poly: np.ndarray) -> float:
    """Distance from a point to a convex polygon (0 inside). Plain Python: the polygons here are small."""
    px, py = float(point[0]), float(point[1])
    verts = poly.tolist() if isinstance(poly, np.ndarray) else list(poly)
    n = len(verts)
    sign = 0
    best = math.inf
    for i in range(n):
        ax, ay = verts[i]
        bx, by = verts[(i + 1) % n]
        ex, ey = bx - ax, by - ay
        cross = ex * (py - ay) - ey * (px - ax)
        if cross != 0:
            s = 1 if cross > 0 else -1
            sign = s if sign == 0 else (sign if sign == s else 2)
        denom = ex * ex + ey * ey
        t = 0.0 if denom <= 1e-18 else min(max(((px - ax) * ex + (py - ay) * ey) / denom, 0.0), 1.0)
        best = min(best, math.hypot(px - (ax + t * ex), py - (ay + t * ey)))
    return 0.0 if sign != 2 else best


class BaseController(Protocol):
    def move_to(self, goal: Pose2D) -> Motion:
        """Drive to `goal` (map frame) along a velocity-limited path."""

    def move_relative(self, dx: float, dy: float, dyaw: float) -> Motion:
        """Drive by an offset in the robot's own frame."""


class HeadController(Protocol):
    def look(self, pan: float, tilt: float) -> Motion:
        """Turn the head to the given joint angles."""


class ArmController(Protocol):
    def follow(self, waypoints: Sequence[Mapping[str, float]], speed_scale: float = 1.0) -> Motion:
        """Move through joint-space waypoints (joint name -> value) under the profile's velocity limits.

        Joints not named keep their current value. The torso joints of the planning group may be included.
        `speed_scale` (0, 1] slows the motion, e.g. for a slow descent onto an object.
        """


class GripperController(Protocol):
    def open(self, width: float | None = None) -> Motion:
        """Open to `width` metres (the profile's maximum when None)."""

    def close(self) -> Motion:
        """Close until the fingers stop; SUCCEEDED once they no longer move."""

    def opening(self) -> float:
        """The measured distance between the finger pads, in metres."""


class Camera(Protocol):
    def capture(self) -> CameraFrame | None:
        """Take a frame now. None when the sensor delivered nothing (a dropped frame)."""


@runtime_checkable
class Body(Protocol):
    """A robot as the skills see it. Implemented by `world.SimBody`; a ROS body could implement it too."""

    base: BaseController
    head: HeadController
    arm: ArmController
    gripper: GripperController
    camera: Camera

    def joint_positions(self) -> dict[str, float]:
        """Measured joint positions by name."""

    def odometry(self) -> Pose2D:
        """The base pose in the map frame."""

    def time(self) -> float:
        """The body's clock (simulated seconds in simulation)."""
