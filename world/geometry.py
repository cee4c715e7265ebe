"""Small geometry helpers of the world: meshes written as OBJ files, planar polygons, obstacles.

pybullet's EGL renderer crashes on visual meshes given as vertex lists (and on plane visuals), so every mesh the
world needs is written once as an OBJ file into a cache directory, named by a hash of its content, and loaded by
file name. The same files serve as convex-hull collision parts inside compound shapes.
"""

from __future__ import annotations

import hashlib
import math
import os
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from robots.body import point_polygon_distance


def cache_dir() -> Path:
    """Where generated meshes live: $DISHWASHER_BT_CACHE, else ~/.cache/dishwasher-bt (else the temp dir)."""
    env = os.environ.get("DISHWASHER_BT_CACHE")
    if env:
        base = Path(env)
    else:
        home = Path(os.path.expanduser("~"))
        base = home / ".cache" / "dishwasher-bt" if home.is_dir() else Path(tempfile.gettempdir()) / "dishwasher-bt"
    path = base / "meshes"
    path.mkdir(parents=True, exist_ok=True)
    return path


@dataclass
class Mesh:
    """A triangle mesh: vertices (N, 3), faces (M, 3) vertex indices, counter-clockwise seen from outside."""

    vertices: np.ndarray
    faces: np.ndarray

    def transformed(self, position: Sequence[float], rotation: np.ndarray | None = None) -> Mesh:
        """This mesh moved by a rotation (3x3) and then a translation."""
        v = self.vertices if rotation is None else self.vertices @ np.asarray(rotation).T
        return Mesh(v + np.asarray(position, dtype=float), self.faces.copy())

    @staticmethod
    def merge(meshes: Sequence[Mesh]) -> Mesh:
        """One mesh holding all the given ones (no boolean union; overlapping parts are fine for rendering)."""
        verts, faces, offset = [], [], 0
        for m in meshes:
            verts.append(m.vertices)
            faces.append(m.faces + offset)
            offset += len(m.vertices)
        return Mesh(np.concatenate(verts), np.concatenate(faces))

    def vertex_normals(self) -> np.ndarray:
        """Area-weighted vertex normals."""
        v, f = self.vertices, self.faces
        fn = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
        n = np.zeros_like(v)
        for k in range(3):
            np.add.at(n, f[:, k], fn)
        norm = np.linalg.norm(n, axis=1, keepdims=True)
        return n / np.maximum(norm, 1e-12)

    def write_obj(self, tag: str) -> str:
        """Write the mesh as an OBJ file in the cache (once per content) and return its path."""
        v = np.round(self.vertices, 6)
        nrm = np.round(self.vertex_normals(), 5)
        lines = [f"# dishwasher-bt generated mesh: {tag}"]
        lines += [f"v {a:.6f} {b:.6f} {c:.6f}" for a, b, c in v]
        lines += [f"vn {a:.5f} {b:.5f} {c:.5f}" for a, b, c in nrm]
        lines += [f"f {a + 1}//{a + 1} {b + 1}//{b + 1} {c + 1}//{c + 1}" for a, b, c in self.faces]
        text = "\n".join(lines) + "\n"
        digest = hashlib.sha1(text.encode()).hexdigest()[:16]
        path = cache_dir() / f"{tag}-{digest}.obj"
        if not path.is_file():
            tmp = path.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_text(text)
            os.replace(tmp, path)
        return str(path)


def box_mesh(half: Sequence[float]) -> Mesh:
    """A box centred on the origin with half extents `half`."""
    hx, hy, hz = half
    v = np.array([[sx * hx, sy * hy, sz * hz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    # vertex index = 4*ix + 2*iy + iz
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    faces = []
    for a, b, c, d in quads:
        faces += [(a, b, c), (a, c, d)]
    return Mesh(v, np.array(faces, dtype=int))


def prism_mesh(outline: Sequence[Sequence[float]], z0: float, z1: float) -> Mesh:
    """A convex polygon `outline` (counter-clockwise, xy) extruded from z0 to z1."""
    pts = np.asarray(outline, dtype=float)
    n = len(pts)
    bottom = np.column_stack([pts, np.full(n, z0)])
    top = np.column_stack([pts, np.full(n, z1)])
    v = np.concatenate([bottom, top])
    faces = []
    for i in range(1, n - 1):
        faces.append((0, i + 1, i))  # bottom, seen from below
        faces.append((n, n + i, n + i + 1))  # top
    for i in range(n):
        j = (i + 1) % n
        faces += [(i, j, n + j), (i, n + j, n + i)]
    return Mesh(v, np.array(faces, dtype=int))


def revolve_mesh(profile: Sequence[tuple[float, float]], segments: int = 48) -> Mesh:
    """A surface of revolution about z from a closed (r, z) profile, counter-clockwise in the r-z half plane."""
    prof = np.asarray(profile, dtype=float)
    m = len(prof)
    ang = np.linspace(0.0, 2 * math.pi, segments, endpoint=False)
    v = np.array([[r * math.cos(a), r * math.sin(a), z] for a in ang for r, z in prof])
    faces = []
    for s in range(segments):
        t = (s + 1) % segments
        for k in range(m):
            k2 = (k + 1) % m
            a, b = s * m + k, s * m + k2
            c, d = t * m + k2, t * m + k
            faces += [(a, d, c), (a, c, b)]
    return Mesh(v, np.array(faces, dtype=int))


def ellipse(ax: float, ay: float, n: int = 20, cx: float = 0.0) -> list[tuple[float, float]]:
    """Counter-clockwise points of an ellipse with semi-axes ax, ay centred at (cx, 0)."""
    return [(cx + ax * math.cos(2 * math.pi * i / n), ay * math.sin(2 * math.pi * i / n)) for i in range(n)]


def yaw_matrix(yaw: float) -> np.ndarray:
    """Rotation about z."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_y(angle: float) -> np.ndarray:
    """Rotation about y."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def matrix_to_quat(r: np.ndarray) -> tuple[float, float, float, float]:
    """A rotation matrix as a pybullet quaternion (x, y, z, w)."""
    m = np.asarray(r, dtype=float)
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        w, x, y, z = 0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        w, x, y, z = (m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s
    elif m[1, 1] > m[2, 2]:
        s = math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        w, x, y, z = (m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s
    else:
        s = math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        w, x, y, z = (m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s
    return (x, y, z, w)


def yaw_quat(yaw: float) -> tuple[float, float, float, float]:
    """The quaternion of a rotation about z."""
    return (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


# ---------------------------------------------------------------------------------------------------------------
# planar convex polygons (layouts, footprints, straight-line drive checks)


def transform_polygon(poly: np.ndarray, x: float, y: float, yaw: float) -> np.ndarray:
    """A polygon (N, 2) rotated by yaw and moved to (x, y)."""
    c, s = math.cos(yaw), math.sin(yaw)
    rot = np.array([[c, -s], [s, c]])
    return np.asarray(poly, dtype=float) @ rot.T + np.array([x, y])


def circle_polygon(radius: float, n: int = 20) -> np.ndarray:
    """A regular n-gon that contains the circle of `radius` (so separation tests stay conservative)."""
    r = radius / math.cos(math.pi / n)
    a = np.linspace(0, 2 * math.pi, n, endpoint=False)
    return np.column_stack([r * np.cos(a), r * np.sin(a)])


def rect_polygon(x0: float, x1: float, y0: float, y1: float) -> np.ndarray:
    """An axis-aligned rectangle as a counter-clockwise polygon."""
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)


def _overlap_sat(a: np.ndarray, b: np.ndarray) -> bool:
    for poly in (a, b):
        edges = np.concatenate([poly[1:], poly[:1]]) - poly
        normals = np.column_stack([edges[:, 1], -edges[:, 0]])
        pa, pb = a @ normals.T, b @ normals.T
        if np.any(pa.max(0) < pb.min(0)) or np.any(pb.max(0) < pa.min(0)):
            return False
    return True


def _point_segment_distances(pts: np.ndarray, poly: np.ndarray) -> float:
    a = poly
    b = np.concatenate([poly[1:], poly[:1]])
    ab = b - a  # (E, 2)
    ap = pts[:, None, :] - a[None, :, :]  # (P, E, 2)
    denom = np.maximum((ab * ab).sum(-1), 1e-18)
    t = np.clip((ap * ab[None]).sum(-1) / denom, 0.0, 1.0)
    closest = a[None] + t[..., None] * ab[None]
    return float(np.sqrt(((pts[:, None, :] - closest) ** 2).sum(-1)).min())


def polygon_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Distance between two convex polygons; 0 when they touch or overlap."""
    if _overlap_sat(a, b):
        return 0.0
    return min(_point_segment_distances(a, b), _point_segment_distances(b, a))


def _segments_cross(a0, a1, b0, b1) -> bool:
    def orient(p, q, r):
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])

    d1, d2 = orient(b0, b1, a0), orient(b0, b1, a1)
    d3, d4 = orient(a0, a1, b0), orient(a0, a1, b1)
    return d1 * d2 <= 0 and d3 * d4 <= 0


def segment_polygon_distance(p0: Sequence[float], p1: Sequence[float], poly: np.ndarray) -> float:
    """Distance between the segment p0-p1 and a convex polygon (0 when they intersect)."""
    seg = np.array([p0[:2], p1[:2]], dtype=float)
    if point_polygon_distance(seg[0], poly) == 0.0 or point_polygon_distance(seg[1], poly) == 0.0:
        return 0.0
    nxt = np.concatenate([poly[1:], poly[:1]])
    if any(_segments_cross(seg[0], seg[1], poly[i], nxt[i]) for i in range(len(poly))):
        return 0.0
    return min(_point_segment_distances(seg, poly), _point_segment_distances(poly, seg))


@dataclass(frozen=True)
class Obstacle:
    """A static obstacle of the arena for base motion: its pybullet body, its floor footprint and height span."""

    name: str
    body_id: int
    footprint: tuple[tuple[float, float], ...]  # convex polygon in the map frame, counter-clockwise
    z_range: tuple[float, float]

    def polygon(self) -> np.ndarray:
        return np.asarray(self.footprint, dtype=float)


@dataclass(frozen=True)
class Footprint:
    """A planar footprint: a circle (exact) or a convex polygon, with a bounding radius for quick tests."""

    centre: tuple[float, float]
    radius: float = 0.0  # > 0: a circle of this radius
    polygon: np.ndarray | None = None

    @property
    def bound(self) -> float:
        if self.polygon is None:
            return self.radius
        return float(np.sqrt(((self.polygon - np.asarray(self.centre)) ** 2).sum(1)).max())

    def points(self) -> np.ndarray:
        """The polygon, or a polygon around the circle."""
        if self.polygon is not None:
            return self.polygon
        return circle_polygon(self.radius) + np.asarray(self.centre)

    def distance(self, other: Footprint) -> float:
        """Distance between two footprints (0 when they touch or overlap)."""
        return self._exact(other)

    def clear_of(self, other: Footprint, gap: float) -> bool:
        """Whether the two footprints are at least `gap` apart (bounding circles first, for speed)."""
        if math.dist(self.centre, other.centre) - self.bound - other.bound >= gap:
            return True
        return self._exact(other) >= gap

    def _exact(self, other: Footprint) -> float:
        if self.polygon is None and other.polygon is None:
            return max(math.dist(self.centre, other.centre) - self.radius - other.radius, 0.0)
        if self.polygon is None:
            return max(point_polygon_distance(self.centre, other.polygon) - self.radius, 0.0)
        if other.polygon is None:
            return max(point_polygon_distance(other.centre, self.polygon) - other.radius, 0.0)
        return polygon_distance(self.polygon, other.polygon)
