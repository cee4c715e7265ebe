"""Self-filter: the pixels of a camera image that show the robot's own body, from its kinematics.

The robot knows its own shape (the URDF's visual geometry, or its collision geometry where a link has no visual)
and its measured joint states. Each shape is taken as a convex polytope (a box; a cylinder as a circumscribed
prism; a sphere as its cube; a mesh as its bounding box), grown by a margin, put where the joint states say, cut
at the camera's near plane and projected; the filled convex hull of its projection is masked. The links rigidly
attached to the camera (the head itself) are left out: they contain the camera or never move in its image.

Used by `perceive_table` to give the perception pipeline an `ignore_mask`, so the arm in a close-up frame is not
segmented as an object. Only the robot's own model and joint states are used (no simulator state).
"""

from __future__ import annotations

import math
import re
import struct
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from pathlib import Path

import cv2
import numpy as np

from skills.kinematics import _origin

_BOX_CORNERS = np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)], dtype=float)
_BOX_EDGES = np.array([(i, j) for i in range(8) for j in range(i + 1, 8) if bin(i ^ j).count("1") == 1])


def box_polytope(half: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (8, 3) and edges (12, 2) of a box centred at the origin with half extents `half`."""
    return _BOX_CORNERS * np.asarray(half, dtype=float), _BOX_EDGES


def prism_polytope(radius: float, half_length: float, sides: int = 10) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and edges of a `sides`-gon prism around the z axis that contains the cylinder (radius, length)."""
    r = radius / math.cos(math.pi / sides)  # circumscribed: the polygon's edges touch the circle
    a = np.arange(sides) * 2.0 * math.pi / sides
    ring = np.stack([r * np.cos(a), r * np.sin(a)], 1)
    verts = np.vstack([np.c_[ring, np.full(sides, -half_length)], np.c_[ring, np.full(sides, half_length)]])
    i = np.arange(sides)
    edges = np.vstack([np.c_[i, (i + 1) % sides], np.c_[i + sides, (i + 1) % sides + sides], np.c_[i, i + sides]])
    return verts, edges


def mesh_bounds(path: Path) -> tuple[np.ndarray, np.ndarray] | None:
    """(min, max) corner of a mesh file's vertices (STL binary or ASCII, OBJ, COLLADA); None when unreadable."""
    try:
        data = path.read_bytes()
    except OSError:
        return None
    suffix = path.suffix.lower()
    pts = None
    if suffix == ".stl":
        n = struct.unpack_from("<I", data, 80)[0] if len(data) >= 84 else -1
        if n >= 0 and len(data) == 84 + 50 * n:
            tri = np.frombuffer(data, dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]), offset=84)
            pts = tri["v"].reshape(-1, 3)
        else:
            nums = re.findall(rb"vertex\s+(\S+)\s+(\S+)\s+(\S+)", data)
            pts = np.array(nums, dtype=float) if nums else None
    elif suffix == ".obj":
        nums = re.findall(rb"^v\s+(\S+)\s+(\S+)\s+(\S+)", data, flags=re.MULTILINE)
        pts = np.array(nums, dtype=float) if nums else None
    elif suffix == ".dae":
        pts = _collada_points(data)
    if pts is None or len(pts) == 0 or not np.all(np.isfinite(pts)):
        return None
    return pts.min(axis=0).astype(float), pts.max(axis=0).astype(float)


def _collada_points(data: bytes) -> np.ndarray | None:
    """The vertex positions of a COLLADA file, in metres (its <unit>); node transforms are not applied."""
    try:
        root = ET.fromstring(data)
    except ET.ParseError:
        return None
    unit = 1.0
    arrays = []
    for el in root.iter():
        tag = el.tag.rsplit("}", 1)[-1]
        if tag == "unit" and el.get("meter"):
            unit = float(el.get("meter"))
        elif tag == "float_array" and "position" in (el.get("id") or "").lower() and el.text:
            arrays.append(np.array(el.text.split(), dtype=float).reshape(-1, 3))
    return np.vstack(arrays) * unit if arrays else None


def _resolve(filename: str, urdf_dir: Path) -> Path:
    if filename.startswith("file://"):
        filename = filename[len("file://") :]
    p = Path(filename)
    return p if p.is_absolute() else urdf_dir / p


def shape_polytope(geom, urdf_dir: Path, margin: float) -> tuple[np.ndarray, np.ndarray] | None:
    """Vertices (shape frame) and edges of a URDF <geometry> grown by `margin`; None for what cannot be read."""
    box, cyl, sph, mesh = geom.find("box"), geom.find("cylinder"), geom.find("sphere"), geom.find("mesh")
    if box is not None:
        return box_polytope(np.array(box.get("size").split(), dtype=float) / 2.0 + margin)
    if cyl is not None:
        return prism_polytope(float(cyl.get("radius")) + margin, float(cyl.get("length")) / 2.0 + margin)
    if sph is not None:
        return box_polytope(np.full(3, float(sph.get("radius")) + margin))
    if mesh is not None and mesh.get("filename"):
        bounds = mesh_bounds(_resolve(mesh.get("filename"), urdf_dir))
        if bounds is None:
            return None
        scale = np.array((mesh.get("scale") or "1 1 1").split(), dtype=float)
        lo, hi = np.sort(np.stack([bounds[0] * scale, bounds[1] * scale]), axis=0)
        verts, edges = box_polytope((hi - lo) / 2.0 + margin)
        return verts + (lo + hi) / 2.0, edges
    return None


def link_polytopes(urdf_path: Path, margin: float) -> dict[str, list[tuple[np.ndarray, np.ndarray]]]:
    """Per link: its shapes as (vertices in the link frame, edges), from the visual elements (collision ones
    where a link has no visual)."""
    urdf_path = Path(urdf_path)
    root = ET.parse(urdf_path).getroot()
    out: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}
    for link in root.findall("link"):
        elements = link.findall("visual") or link.findall("collision")
        shapes = []
        for el in elements:
            geom = el.find("geometry")
            poly = None if geom is None else shape_polytope(geom, urdf_path.parent, margin)
            if poly is None:
                continue
            t = _origin(el.find("origin"))
            shapes.append((poly[0] @ t[:3, :3].T + t[:3, 3], poly[1]))
        if shapes:
            out[link.get("name")] = shapes
    return out


class SelfFilter:
    """Masks the robot's links in its camera images (see the module docstring).

    `margin` (m) grows every shape (calibration error, shading at the silhouette); `near` (m) is the plane in
    front of the camera at which shapes are cut before projecting.
    """

    def __init__(self, robot, margin: float = 0.01, near: float = 0.05):
        self.robot = robot
        self.near = float(near)
        model = robot.model
        cam_joint = model.frames[robot.frame_id(robot.profile.camera.frame)].parentJoint
        shapes = link_polytopes(robot.urdf_path, margin)
        self.links = [
            name
            for name in shapes
            if model.existFrame(name) and model.frames[robot.frame_id(name)].parentJoint != cam_joint
        ]
        # all vertices of a link stacked, with each shape's slice and edges offset into the stack
        self._verts: dict[str, np.ndarray] = {}
        self._shapes: dict[str, list[tuple[int, int, np.ndarray]]] = {}
        for name in self.links:
            start, parts = 0, []
            for verts, edges in shapes[name]:
                parts.append((start, start + len(verts), edges))
                start += len(verts)
            self._verts[name] = np.vstack([v for v, _ in shapes[name]])
            self._shapes[name] = parts

    def mask(
        self,
        q: Mapping[str, float],
        camera_pose: np.ndarray,
        intrinsics,
        held: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> np.ndarray:
        """HxW bool: True where a link of the robot at joint values `q` may appear in the image of a camera at
        `camera_pose` (base frame) with `intrinsics`. `held`: (pose 4x4 in the base frame, half extents) of a box
        around an object in the hand, masked too (a clear glass held in front of the camera would otherwise
        look like one on the table behind it)."""
        k = intrinsics
        out = np.zeros((k.height, k.width), dtype=np.uint8)
        poses = self.robot.frame_poses(self.links, q)
        cam_inv = np.linalg.inv(np.asarray(camera_pose, dtype=float))
        limit = 50.0 * max(k.width, k.height)  # keeps projected coordinates in int32 range
        solids = [(poses[name], self._verts[name], self._shapes[name]) for name in self.links]
        if held is not None:
            verts, edges = box_polytope(held[1])
            solids.append((np.asarray(held[0], dtype=float), verts, [(0, len(verts), edges)]))
        for pose, verts, shapes in solids:
            t = cam_inv @ pose
            pts = verts @ t[:3, :3].T + t[:3, 3]
            for a, b, edges in shapes:
                p = pts[a:b]
                z = p[:, 2]
                front = z > self.near
                if not front.any():
                    continue
                keep = p[front]
                if not front.all():  # the polytope cut at the near plane: its vertices in front + edge crossings
                    e0, e1 = p[edges[:, 0]], p[edges[:, 1]]
                    cross = (e0[:, 2] > self.near) != (e1[:, 2] > self.near)
                    s = (self.near - e0[cross, 2]) / (e1[cross, 2] - e0[cross, 2])
                    keep = np.vstack([keep, e0[cross] + s[:, None] * (e1[cross] - e0[cross])])
                u = k.fx * keep[:, 0] / keep[:, 2] + k.cx
                v = k.fy * keep[:, 1] / keep[:, 2] + k.cy
                uv = np.clip(np.stack([u, v], 1), -limit, limit)
                lo, hi = uv.min(axis=0), uv.max(axis=0)
                if hi[0] < 0 or hi[1] < 0 or lo[0] >= k.width or lo[1] >= k.height:
                    continue
                hull = cv2.convexHull(np.round(uv).astype(np.int32))
                cv2.fillConvexPoly(out, hull, 1)
        return out.view(bool)
