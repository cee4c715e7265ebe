"""What the skills remember about the table and the objects on it, in the map frame.

Perception reports objects in the robot's base frame at the moment a frame was taken (`ObjectInfo`). The base then
moves, so the skills keep each detection as a record in the map frame, computed with the odometry of that
moment. A record is a plain dict (JSON-friendly apart from `info`), the value of `/perception/objects` (a list)
and of `/task/target`:

    class, colour, confidence, priority        as perception gave them
    hue                                        of colour `unknown` (found by its geometry): a basic colour name
    centroid, center, nearest                  map-frame points [x, y, z]
    axis                                       map-frame unit vector [x, y] of the principal axis (table plane)
    size, height                               extents along the table-frame axes, height above the table top
    radius                                     half the larger horizontal extent
    length, width                              along and across the principal axis (from the PCA variances)
    box_min, box_max                           map-frame axis-aligned box around the object
    bbox, centroid_px                          image box (x, y, w, h) and centroid in the frame it came from
    key                                        class/colour/position key for per-object failure counts
    odom [x, y, yaw], stamp                    where the robot stood and when
    info                                       the original ObjectInfo (base frame of that moment)

Nothing here touches the body: these are pure functions used by several skills.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np

from robots.body import ArenaMap, Pose2D

FAILURES_KEY = "object_failures"


def _vec(v: Sequence[float]) -> np.ndarray:
    return np.asarray(v, dtype=float)


def object_key(object_class: str, colour: str, centroid_map: Sequence[float], cell: float = 0.15) -> str:
    """A key naming one physical object across detections: class, colour and its map position on a grid."""
    gx = int(math.floor(float(centroid_map[0]) / cell))
    gy = int(math.floor(float(centroid_map[1]) / cell))
    return f"{object_class}/{colour}/{gx}:{gy}"


def principal_axis_base(info) -> np.ndarray:
    """Unit XY direction (base frame) of the object's principal axis from its PCA eigenvectors.

    The eigenvectors are columns in the table frame, whose x and y lie in the table plane and whose z is the
    table normal; on a level table, its x, y axes are those of the robot's base, so the XY part of the first
    eigenvector (largest eigenvalue) is the axis in the base frame.
    """
    vecs = np.asarray(info.eigenvectors, dtype=float)
    e = vecs[:2, 0] if vecs.shape == (3, 3) else np.array([1.0, 0.0])
    n = float(np.linalg.norm(e))
    if n < 1e-9:
        return np.array([1.0, 0.0])
    return e / n


def to_record(info, odom: Pose2D, stamp: float = 0.0, key_cell: float = 0.15) -> dict:
    """A map-frame record of one detection (see the module docstring)."""
    centroid = odom.transform_point(_vec(info.centroid))
    center = odom.transform_point(_vec(info.center_point))
    nearest = odom.transform_point(_vec(info.nearest_point))
    axis_b = principal_axis_base(info)
    c, s = math.cos(odom.yaw), math.sin(odom.yaw)
    axis = np.array([c * axis_b[0] - s * axis_b[1], s * axis_b[0] + c * axis_b[1]])
    size = np.abs(_vec(info.size)) if np.size(info.size) == 3 else np.zeros(3)
    radius = 0.5 * float(max(size[0], size[1]))
    # length and width along and across the principal axis: a uniform bar of length L has variance L^2 / 12
    ev = np.abs(_vec(info.eigenvalues)) if np.size(info.eigenvalues) >= 2 else np.zeros(2)
    along = abs(axis_b[0]) * size[0] + abs(axis_b[1]) * size[1]
    length = float(np.sqrt(12.0 * ev[0])) if ev[0] > 0 else along
    width = float(np.sqrt(12.0 * ev[1])) if ev[1] > 0 else min(size[0], size[1])
    # Box around the object: its horizontal extent about the centre point, from the table top to its height.
    half = np.array([size[0], size[1]]) / 2.0
    corners = np.array([[sx * half[0], sy * half[1]] for sx in (-1, 1) for sy in (-1, 1)])
    rot = np.array([[c, -s], [s, c]])
    xy = center[:2] + corners @ rot.T
    z_top = float(center[2]) + 0.5 * float(size[2])
    z_bottom = float(center[2]) - 0.5 * float(size[2])
    return {
        "class": str(info.object_class),
        "colour": str(info.colour),
        "hue": str(getattr(info, "hue", "") or ""),
        "confidence": float(info.confidence),
        "priority": float(info.priority),
        "centroid": centroid.tolist(),
        "center": center.tolist(),
        "nearest": nearest.tolist(),
        "axis": axis.tolist(),
        "size": size.tolist(),
        "height": float(info.height),
        "radius": radius,
        "length": length,
        "width": width,
        "box_min": [float(xy[:, 0].min()), float(xy[:, 1].min()), z_bottom],
        "box_max": [float(xy[:, 0].max()), float(xy[:, 1].max()), z_top],
        "bbox": [int(v) for v in info.bbox],
        "centroid_px": [float(v) for v in info.centroid_px],
        "key": object_key(info.object_class, info.colour, centroid, key_cell),
        "odom": [odom.x, odom.y, odom.yaw],
        "stamp": float(stamp),
        "info": info,
    }


# --- failure counts (per run, in SkillContext.shared) ---------------------------------------------------------
#
# Each entry names one physical object by class, colour and approximate map position: a detection belongs to
# an entry when class and colour agree and its centroid lies within the entry's radius of the entry's place
# (a radius rather than a grid, so an object on a cell boundary is not split in two).


def failure_entries(shared: dict) -> list[dict]:
    """The per-object failure entries of this run: [{"class", "colour", "xy", "count", "key"}] (made on use)."""
    return shared.setdefault(FAILURES_KEY, [])


def _entry_for(shared: dict, record: dict, radius: float) -> dict | None:
    xy = record["centroid"][:2]
    best, best_d = None, float(radius)
    for e in failure_entries(shared):
        if e["class"] != record["class"] or e["colour"] != record["colour"]:
            continue
        d = math.dist(e["xy"], xy)
        if d <= best_d:
            best, best_d = e, d
    return best


def failures_of(shared: dict, record: dict, radius: float = 0.1) -> int:
    """How often picking the object of `record` has failed in this run."""
    e = _entry_for(shared, record, radius)
    return 0 if e is None else int(e["count"])


def add_failure(shared: dict, record: dict, radius: float = 0.1) -> int:
    """Count one more failure for the object of `record`; returns its new count."""
    e = _entry_for(shared, record, radius)
    if e is None:
        e = {
            "class": record["class"],
            "colour": record["colour"],
            "xy": [float(v) for v in record["centroid"][:2]],
            "count": 0,
            "key": record.get("key", ""),
        }
        failure_entries(shared).append(e)
    e["count"] += 1
    e["xy"] = [float(v) for v in record["centroid"][:2]]  # follow the object if it was pushed
    return int(e["count"])


# --- association ----------------------------------------------------------------------------------------------


def associate(
    records: Iterable[dict], reference: dict, max_distance: float, same_class: bool = True, same_colour: bool = True
) -> dict | None:
    """The record nearest (XY, map frame) to `reference` within `max_distance`, optionally of its class/colour."""
    best, best_d = None, float(max_distance)
    ref = _vec(reference["centroid"])[:2]
    for r in records:
        if same_colour and r["colour"] != reference["colour"]:
            continue
        if same_class and r["class"] != reference["class"]:
            continue
        d = float(np.linalg.norm(_vec(r["centroid"])[:2] - ref))
        if d <= best_d:
            best, best_d = r, d
    return best


# --- the table -------------------------------------------------------------------------------------------------


def table_frame(arena: ArenaMap) -> Pose2D:
    """The table rectangle's centre and orientation as a planar pose in the map frame."""
    cx, cy = arena.table_center
    return Pose2D(float(cx), float(cy), float(arena.table_yaw))


def table_local(arena: ArenaMap, xy: Sequence[float]) -> np.ndarray:
    """A map-frame XY point in the table's own frame (origin at its centre, axes along its sides)."""
    return table_frame(arena).inverse_transform_point([xy[0], xy[1], 0.0])[:2]


def on_table(arena: ArenaMap, xy: Sequence[float], margin: float = 0.0) -> bool:
    """Whether an XY point lies over the table top (grown by `margin`; a negative margin shrinks it)."""
    lx, ly = table_local(arena, xy)
    hx, hy = arena.table_size[0] / 2.0 + margin, arena.table_size[1] / 2.0 + margin
    return abs(lx) <= hx and abs(ly) <= hy


def distance_outside_table(arena: ArenaMap, xy: Sequence[float]) -> float:
    """Distance from an XY point to the table rectangle (0 inside it)."""
    lx, ly = table_local(arena, xy)
    dx = max(abs(lx) - arena.table_size[0] / 2.0, 0.0)
    dy = max(abs(ly) - arena.table_size[1] / 2.0, 0.0)
    return math.hypot(dx, dy)


def nearest_table_edge(arena: ArenaMap, xy: Sequence[float], toward: Sequence[float] | None = None) -> tuple:
    """The table side nearest to `xy` (or, given `toward`, the side facing that point).

    Returns (point on the edge in the map frame, outward unit normal in the map frame).
    """
    frame = table_frame(arena)
    lx, ly = table_local(arena, xy)
    hx, hy = arena.table_size[0] / 2.0, arena.table_size[1] / 2.0
    if toward is not None:
        tx, ty = table_local(arena, toward)
        # the side whose outward half-plane contains `toward` most
        scores = {(1, 0): tx - hx, (-1, 0): -tx - hx, (0, 1): ty - hy, (0, -1): -ty - hy}
    else:
        scores = {(1, 0): lx - hx, (-1, 0): -lx - hx, (0, 1): ly - hy, (0, -1): -ly - hy}
    nx, ny = max(scores, key=scores.get)
    local = np.array([nx * hx, float(np.clip(ly, -hy, hy))]) if nx else np.array([float(np.clip(lx, -hx, hx)), ny * hy])
    point = frame.transform_point([local[0], local[1], 0.0])[:2]
    c, s = math.cos(frame.yaw), math.sin(frame.yaw)
    normal = np.array([c * nx - s * ny, s * nx + c * ny])
    return point, normal


def wrap_angle(a: float) -> float:
    """An angle in [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi
