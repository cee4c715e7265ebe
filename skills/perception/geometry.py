"""Geometry: the table plane (RANSAC), deprojection into the robot base frame, and per-object 3D features.

Frames: the camera's optical frame (z forward, x right, y down) is given in the robot base frame by
`CameraFrame.camera_pose`. The table frame has its z along the table normal (up), its x along the base x axis
projected on the table, and its origin on the table below the base origin. PCA runs in the table frame: two
axes in the table plane (2D PCA of the XY coordinates) and the normal, as in the paper.

An object whose depth is mostly missing (a transparent glass) is measured from its silhouette instead: the
ray through its lowest image point meets the table at its front foot, its width gives the radius and its
highest image point the height, as for an upright cylinder. Depth read through the glass (from what stands behind
it) is left out; when its foot is hidden behind another object, its width and the training glasses' radius give
its range.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import cv2
import numpy as np


@dataclass(frozen=True)
class GeometryParams:
    """Tunable constants of the geometry stage (saved with the model)."""

    grid_step: int = 8  # px between depth samples for the table plane
    table_z_range: tuple[float, float] = (0.25, 1.6)  # plausible table heights in the base frame (m)
    max_tilt_deg: float = 20.0  # table normal within this angle of the base z axis
    ransac_iterations: int = 64
    inlier_distance: float = 0.008  # m
    max_object_height: float = 0.35  # m above the table; points above are outliers
    max_object_radius: float = 0.30  # m from the object's median XY; points farther are outliers
    min_depth_fraction: float = 0.3  # below this share of valid depth pixels, use the silhouette
    min_points: int = 20
    max_points: int = 600  # PCA and extents on at most this many points (a regular subsample)
    height_percentile: float = 97.0
    see_through_holes: float = 0.2  # an object with this share of its cells without depth ...
    see_through_raised: float = 0.15  # ... and less than this share raised above the table is see-through: its
    # depth on the table is the table seen through it (a translucent cup), not the object
    raised_height: float = 0.003  # m above the table: a point of an object, not of the table


@dataclass(frozen=True)
class TablePlane:
    """The table plane in the base frame: height(p) = normal . p + offset (metres above the table)."""

    normal: np.ndarray
    offset: float
    inliers: int = 0
    rms: float = 0.0
    rotation: np.ndarray = field(init=False, repr=False)  # columns: table x, y, z in the base frame
    origin: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        nx, ny, nz = (float(v) for v in np.asarray(self.normal, dtype=float))
        norm = math.sqrt(nx * nx + ny * ny + nz * nz)
        sign = -1.0 if nz < 0 else 1.0
        nx, ny, nz = sign * nx / norm, sign * ny / norm, sign * nz / norm
        off = sign * float(self.offset) / norm
        # table x: the base x axis projected on the plane; y = n x x
        xx, xy, xz = 1.0 - nx * nx, -nx * ny, -nx * nz
        xn = math.sqrt(xx * xx + xy * xy + xz * xz)
        xx, xy, xz = xx / xn, xy / xn, xz / xn
        yx, yy, yz = ny * xz - nz * xy, nz * xx - nx * xz, nx * xy - ny * xx
        object.__setattr__(self, "normal", np.array([nx, ny, nz]))
        object.__setattr__(self, "offset", off)
        object.__setattr__(self, "rotation", np.array([[xx, yx, nx], [xy, yy, ny], [xz, yz, nz]]))
        object.__setattr__(self, "origin", np.array([-off * nx, -off * ny, -off * nz]))

    @property
    def height(self) -> float:
        """Height of the table top above the base origin along the normal (m)."""
        return -self.offset

    def to_table(self, points: np.ndarray) -> np.ndarray:
        """Base-frame points (N,3) in the table frame."""
        return (points - self.origin) @ self.rotation

    def to_base(self, points: np.ndarray) -> np.ndarray:
        """Table-frame points (N,3) in the base frame."""
        return points @ self.rotation.T + self.origin

    def intersect(self, origin: np.ndarray, directions: np.ndarray, lift: float = 0.0) -> np.ndarray:
        """Where rays (base frame) meet the plane raised by `lift`; NaN for rays parallel to or away from it."""
        d = np.atleast_2d(directions)
        denom = d @ self.normal
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (lift - (origin @ self.normal + self.offset)) / denom
        t = np.where(t > 0, t, np.nan)
        return origin[None, :] + t[:, None] * d


def pixel_rays(u: np.ndarray, v: np.ndarray, k) -> np.ndarray:
    """Optical-frame rays (N,3) with unit z through pixels (u, v) of intrinsics `k`."""
    return np.stack([(u - k.cx) / k.fx, (v - k.cy) / k.fy, np.ones_like(u, dtype=float)], axis=1)


_RANSAC_DRAWS = np.random.default_rng(20240607).random((1024, 3))  # fixed draws: a frame gives one answer


def _lsq_plane(p: np.ndarray) -> tuple[np.ndarray, float] | None:
    """Least-squares plane z = a x + b y + c through points (3, N) (the table is near horizontal)."""
    n = p.shape[1]
    if n < 3:
        return None
    x, y, z = p
    mx, my, mz = x.sum() / n, y.sum() / n, z.sum() / n
    dx, dy, dz = x - mx, y - my, z - mz
    sxx, sxy, syy, sxz, syz = dx @ dx, dx @ dy, dy @ dy, dx @ dz, dy @ dz
    det = sxx * syy - sxy * sxy
    if abs(det) < 1e-12:
        return None
    a = (sxz * syy - syz * sxy) / det
    b = (syz * sxx - sxz * sxy) / det
    normal = np.array([-a, -b, 1.0]) / math.sqrt(a * a + b * b + 1.0)
    return normal, -float(normal @ np.array([mx, my, mz]))


def fit_plane_ransac(points: np.ndarray, params: GeometryParams) -> tuple[np.ndarray, float, np.ndarray] | None:
    """RANSAC plane with a horizontal prior on points (3, N): (normal, offset, inlier mask), or None.

    Hypotheses whose normal tilts more than `max_tilt_deg` from the base z axis are discarded; the winner is
    refined by least squares on its inliers (twice). The draws are fixed, so a frame always gives one answer.
    """
    n = points.shape[1]
    if n < 30:
        return None
    k = min(params.ransac_iterations, _RANSAC_DRAWS.shape[0])
    idx = (_RANSAC_DRAWS[:k] * n).astype(np.intp)
    a, b, c = points[:, idx[:, 0]], points[:, idx[:, 1]], points[:, idx[:, 2]]
    u, v = b - a, c - a
    normals = np.empty((3, k))
    normals[0] = u[1] * v[2] - u[2] * v[1]
    normals[1] = u[2] * v[0] - u[0] * v[2]
    normals[2] = u[0] * v[1] - u[1] * v[0]
    norm = np.sqrt((normals * normals).sum(axis=0))
    norm[norm < 1e-12] = np.inf
    normals /= norm * np.where(normals[2] < 0, -1.0, 1.0)
    ok = normals[2] >= math.cos(math.radians(params.max_tilt_deg))
    if not ok.any():
        return None
    normals, a = normals[:, ok], a[:, ok]
    offsets = -(normals * a).sum(axis=0)
    score = points[:, :: max(1, n // 1000)]
    dist = np.abs(normals.T @ score + offsets[:, None])
    best = int(np.argmax((dist < params.inlier_distance).sum(axis=1)))
    normal, offset = normals[:, best], float(offsets[best])
    inl = np.abs(normal @ points + offset) < params.inlier_distance
    for _ in range(2):
        fit = _lsq_plane(np.compress(inl, points, axis=1))
        if fit is None:
            return None
        normal, offset = fit
        inl = np.abs(normal @ points + offset) < params.inlier_distance
    return normal, offset, inl


@dataclass
class ObjectFeatures:
    """Everything measured of one segmented object, before classification.

    Areas are in m^2 (pixel area scaled by depth^2 / (fx fy)); `point_area` is the same for the pixels with a
    valid depth (the paper's point count, normalised by depth). Counts are in full-resolution pixels.
    Eigenvectors are columns in the base frame: two in the table plane and the table normal, in descending order
    of their eigenvalues. `from_silhouette` says the 3D figures come from the image outline (too few depth
    points), not from the points.
    """

    colour: str
    bbox: tuple[int, int, int, int]
    centroid_px: tuple[float, float]
    pixel_area: int
    point_count: int
    depth_fraction: float
    metric_area: float
    point_area: float
    height: float
    xy_ratio: float
    image_ratio: float
    eigenvalues: np.ndarray
    eigenvectors: np.ndarray
    principal_axis: np.ndarray  # unit in-plane principal axis, base frame
    centroid: np.ndarray
    center_point: np.ndarray
    nearest_point: np.ndarray
    size: np.ndarray
    depth: float  # reference depth of the object along the optical axis (m)
    from_silhouette: bool
    mask: np.ndarray | None = field(default=None, repr=False)  # full-resolution mask cropped to bbox
    truncated: bool = False  # cut by the image border, the table region's edge or an ignored region
    hue: str = ""  # of an object of a colour the model does not know (colour `unknown`): a basic colour name
    rim_radius: float = 0.0  # measured from its silhouette with its foot in view: the radius its widest rows (a
    # tumbler's rim) show at the range the foot gives (0 otherwise); training glasses teach `glass_radius` by it

    def vector(self) -> dict[str, float]:
        """The scalar features the classifier uses."""
        return {
            "metric_area": self.metric_area,
            "point_area": self.point_area,
            "depth_fraction": self.depth_fraction,
            "height": self.height,
            "xy_ratio": self.xy_ratio,
            "image_ratio": self.image_ratio,
        }


def _eig2(a: float, b: float, c: float) -> tuple[float, float, float, float]:
    """Eigenvalues (large, small) of the symmetric 2x2 matrix [[a, b], [b, c]] and the unit eigenvector
    (ex, ey) of the large one (the small one's is (-ey, ex))."""
    tr, det = a + c, a * c - b * b
    disc = math.sqrt(max(tr * tr / 4 - det, 0.0))
    l1, l2 = tr / 2 + disc, tr / 2 - disc
    if abs(b) > 1e-15:
        ex, ey = l1 - c, b
    else:
        ex, ey = (1.0, 0.0) if a >= c else (0.0, 1.0)
    norm = math.hypot(ex, ey)
    return l1, l2, ex / norm, ey / norm


class CameraTable:
    """One frame's camera and table, precomputed once: the camera-to-table map and pixel helpers."""

    def __init__(self, frame, plane: TablePlane):
        k = frame.intrinsics
        pose = np.asarray(frame.camera_pose, dtype=float)
        self.frame = frame
        self.plane = plane
        self.k = k
        self.fx, self.fy, self.cx, self.cy = float(k.fx), float(k.fy), float(k.cx), float(k.cy)
        self.rot, self.eye = pose[:3, :3], pose[:3, 3].copy()
        self.m = self.rot.T @ plane.rotation  # row i: camera axis i in the table frame
        self.t0 = (self.eye - plane.origin) @ plane.rotation  # camera centre in the table frame
        self.foot = plane.to_table(np.zeros((1, 3)))[0]  # base origin in the table frame
        self._mz = [float(v) for v in self.m[:, 2]]
        self.mt = np.ascontiguousarray(self.m.T)
        self.t0c = self.t0[:, None].copy()

    def table_depth(self, u: float, v: float, lift: float = 0.0) -> float:
        """Optical depth at which the ray through pixel (u, v) meets the table raised by `lift` (inf if never)."""
        a, b = (u - self.cx) / self.fx, (v - self.cy) / self.fy
        dz = a * self._mz[0] + b * self._mz[1] + self._mz[2]
        t = (lift - float(self.t0[2])) / dz if dz != 0 else math.inf
        return t if t > 0 else math.inf

    def to_table(self, u: np.ndarray, v: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Table-frame points of full-resolution pixels (u, v) with optical depth z, as rows x, y, z (3, N)."""
        cam = np.empty((3, z.size))
        cam[0] = (u - self.cx) * (z / self.fx)
        cam[1] = (v - self.cy) * (z / self.fy)
        cam[2] = z
        return self.mt @ cam + self.t0c


# A glass's depth points lie mostly on its near wall: the axis is ~0.8 radius beyond their median. Their estimate
# replaces the foot ray's when the two disagree by more than 2.5 cm (an occluded foot). Points more than 2 cm
# beyond the far wall the foot ray gives are something seen through the glass, not the glass.
SIL_OFFSET = 0.8
SIL_AGREE = 0.025
SIL_BEHIND = 0.02
SIL_MIN_POINTS = 10


def measure(
    colour: str,
    mask: np.ndarray,
    origin: tuple[int, int],
    scale: int,
    view: CameraTable,
    params: GeometryParams,
    glass_radius: float | None = None,
    foot_hidden: Callable[[], bool] | None = None,
    see_through: bool = False,
) -> ObjectFeatures:
    """3D features of one object from its mask and the frame's depth (`view`: the frame and its table).

    `mask` is cropped to the object: its cell (i, j) covers the full-resolution pixels from
    (origin[0] + j * scale, origin[1] + i * scale), `scale` x `scale` of them; depth is read at that corner.
    `glass_radius` (the training glasses') places an object measured from its silhouette without depth points by
    its width when `foot_hidden()` says something stands in front of its bottom (asked only then; `_silhouette`).
    `see_through`: the object is known to be see-through (its colour is): it is measured from its silhouette,
    whatever depth is read through it.
    """
    plane = view.plane
    ox, oy = origin
    mh, mw = mask.shape
    cell = scale * scale
    mom = cv2.moments(mask.view(np.uint8), binaryImage=True)
    n_mask = int(round(mom["m00"]))
    cu, cv_ = mom["m10"] / mom["m00"], mom["m01"] / mom["m00"]
    l_big, l_small = _eig2(mom["mu20"], mom["mu11"], mom["mu02"])[:2]
    ratio_img = math.sqrt(max(l_small, 0.0) / l_big) if l_big > 0 else 1.0
    centroid_px = (ox + cu * scale + (scale - 1) / 2, oy + cv_ * scale + (scale - 1) / 2)
    bbox = (int(ox), int(oy), int(mw * scale), int(mh * scale))

    dcrop = view.frame.depth[oy : oy + mh * scale : scale, ox : ox + mw * scale : scale]
    nz = cv2.findNonZero((mask & (dcrop > 0)).view(np.uint8))  # NaN compares False; rows of (x, y)
    n_valid = 0 if nz is None else nz.shape[0]
    nz = np.zeros((0, 2), np.int32) if nz is None else nz.reshape(-1, 2)
    if n_valid > params.max_points:
        # a regular subsample for the 3D statistics; the counts stay those of the whole mask
        nz = nz[:: -(-n_valid // params.max_points)]
    xs, ys = nz[:, 0], nz[:, 1]
    zv = dcrop[ys, xs].astype(float)
    tab = view.to_table(ox + xs * scale, oy + ys * scale, zv)  # (3, N)
    hz = tab[2]
    keep = (hz > -0.015) & (hz < params.max_object_height)
    if see_through or n_mask - n_valid >= params.see_through_holes * n_mask:
        up = keep & (hz > params.raised_height)
        if see_through or n_valid * np.count_nonzero(up) < params.see_through_raised * n_mask * max(hz.size, 1):
            keep = up  # see-through: what lies on the table is the table behind it
    n_keep = int(np.count_nonzero(keep))
    if n_keep >= params.min_points:
        cxy = (tab[:2] @ keep) / n_keep
        rx, ry = tab[0] - cxy[0], tab[1] - cxy[1]
        keep &= rx * rx + ry * ry < params.max_object_radius**2
    n_sampled = max(tab.shape[1], 1)
    tab, zv = np.compress(keep, tab, axis=1), zv[keep]  # compress keeps rows contiguous
    n_pts = tab.shape[1]
    n_object = round(n_valid * n_pts / n_sampled)  # valid points on the object, whole mask
    fraction = n_object / max(n_mask, 1)

    if not see_through and n_pts >= params.min_points and fraction >= params.min_depth_fraction:
        top_k = int(params.height_percentile / 100.0 * (n_pts - 1))
        height = float(np.partition(tab[2], top_k)[top_k])
        if height > 0.01:
            # a raised object: the table seen around it (mask border, behind a tall rim) is not the object
            on = tab[2] > 0.25 * height
            if np.count_nonzero(on) >= params.min_points:
                tab, zv = np.compress(on, tab, axis=1), zv[on]
        n_o = tab.shape[1]
        centre_t = tab.sum(axis=1) / n_o
        d = tab - centre_t[:, None]
        cov = (d @ d.T) / max(n_o - 1, 1)
        l1, l2, ex, ey = _eig2(cov[0, 0], cov[0, 1], cov[1, 1])
        l1, l2, lz = max(l1, 0.0), max(l2, 0.0), float(cov[2, 2])
        proj = np.array([[ex, ey], [-ey, ex]]) @ d[:2]  # along the major and the minor axis
        plo, phi = proj.min(axis=1), proj.max(axis=1)
        xlo, xhi = tab[:2].min(axis=1), tab[:2].max(axis=1)
        ref_depth = float(zv.sum() / n_o)
        xy_ratio = math.sqrt(l2 / l1) if l1 > 0 else 1.0
        h0 = max(height, 0.0)
        size = np.array([xhi[0] - xlo[0], xhi[1] - xlo[1], h0])
        a1, a2 = (plo[0] + phi[0]) / 2, (plo[1] + phi[1]) / 2
        # nearest to the robot in the table plane: the point at the 1 % rank of distance (robust to noise)
        fx_, fy_ = tab[0] - view.foot[0], tab[1] - view.foot[1]
        dist2 = fx_ * fx_ + fy_ * fy_
        near_k = int(0.01 * (n_o - 1))
        near_i = int(np.argpartition(dist2, near_k)[near_k])
        pts = np.empty((3, 3))
        pts[0] = centre_t
        pts[1] = (centre_t[0] + ex * a1 - ey * a2, centre_t[1] + ey * a1 + ex * a2, h0 / 2)
        pts[2] = tab[:, near_i]
        centroid, center_point, nearest = plane.to_base(pts)
        vecs_t = np.array([[ex, ey, 0.0], [-ey, ex, 0.0], [0.0, 0.0, 1.0]])
        vals = [l1, l2, lz]
        silhouette = False
        rim_radius = 0.0
    else:
        raised = np.compress(tab[2] > 0.01, tab, axis=1)  # points on the object itself, not the table around it
        (centroid, center_point, nearest, height, radius, ref_depth, rim_radius) = _silhouette(
            mask, origin, scale, view, raised, glass_radius, foot_hidden
        )
        vals = [radius * radius / 4.0, radius * radius / 4.0, height * height / 12.0]
        vecs_t = np.eye(3)
        xy_ratio = 1.0
        size = np.array([2 * radius, 2 * radius, height])
        silhouette = True
    order = sorted(range(3), key=lambda i: -vals[i])
    eigenvectors = plane.rotation @ vecs_t[order].T  # columns
    metric_area = n_mask * cell * ref_depth**2 / (view.fx * view.fy)
    return ObjectFeatures(
        colour=colour,
        bbox=bbox,
        centroid_px=(float(centroid_px[0]), float(centroid_px[1])),
        pixel_area=int(n_mask * cell),
        point_count=int(n_object * cell),
        depth_fraction=float(fraction),
        metric_area=float(metric_area),
        point_area=float(metric_area * fraction),
        height=float(height),
        xy_ratio=float(xy_ratio),
        image_ratio=float(ratio_img),
        eigenvalues=np.array([vals[i] for i in order]),
        eigenvectors=eigenvectors,
        principal_axis=plane.rotation @ vecs_t[0],
        centroid=centroid,
        center_point=center_point,
        nearest_point=nearest,
        size=size,
        depth=ref_depth,
        from_silhouette=silhouette,
        rim_radius=float(rim_radius),
    )


def _quantile(x: np.ndarray, q: float) -> float:
    """The q-quantile of x by selection (lower element; cheaper than np.percentile)."""
    k = int(q * (x.size - 1))
    return float(np.partition(x, k)[k])


def _silhouette(
    mask,
    origin,
    scale: int,
    view: CameraTable,
    points: np.ndarray | None = None,
    known_radius: float | None = None,
    foot_hidden: Callable[[], bool] | None = None,
):
    """Centroid, centre, nearest point, height, radius and depth of an upright cylinder fitting the outline.

    Worked in the table frame (table z = 0). The foot comes from the ray through the outline's lowest point, or,
    when a few depth points on the object exist (`points`, table frame, (3, N)), the axis from their median
    position: that survives an occluded foot. Points beyond the far wall of the foot ray's cylinder are seen
    through the glass and left out. The height comes from the ray through the outline's top. When the foot is
    hidden (`foot_hidden()`: behind another object) and no depth points are left, the axis lies on the ray through
    the outline's centre, at the range at which a cylinder of `known_radius` looks as wide as its widest rows.
    """
    ox, oy = origin
    half = (scale - 1) / 2
    widths = np.count_nonzero(mask, axis=1)
    rows = np.flatnonzero(widths)
    r_top, r_bot = int(rows[0]), int(rows[-1])
    cb = np.flatnonzero(mask[r_bot])
    ct = np.flatnonzero(mask[r_top])
    widths = widths[rows]
    width_px = float(np.partition(widths, widths.size // 2)[widths.size // 2]) * scale
    m, t0 = view.m, view.t0
    tx, ty, tz = float(t0[0]), float(t0[1]), float(t0[2])

    def ray(u: float, v: float) -> tuple[float, float, float]:
        a, b = (u - view.cx) / view.fx, (v - view.cy) / view.fy
        return tuple(float(a * m[0, i] + b * m[1, i] + m[2, i]) for i in range(3))

    u_bot = ox + float(cb[0] + cb[-1]) / 2 * scale + half
    dbx, dby, dbz = ray(u_bot, oy + r_bot * scale + 2 * half)
    z_per_d = _depth_per_diameter(view, u_bot, width_px)
    # the foot: where the bottom ray meets the table (if it never does, a point 1 m along the ray)
    t = -tz / dbz if dbz < 0 else 1.0
    fx_, fy_ = tx + t * dbx, ty + t * dby
    radius = max(t / z_per_d / 2.0, 0.005)
    norm = math.hypot(dbx, dby) or 1.0
    ax, ay = dbx / norm, dby / norm  # away from the camera, along the table
    bx, by = fx_ + radius * ax, fy_ + radius * ay

    def axis_of(pts: np.ndarray) -> tuple[float, float, float]:
        # points on the walls (near outer wall, far inner wall): their median lies close to the axis
        k = pts.shape[1] // 2
        px_, py_ = float(np.partition(pts[0], k)[k]), float(np.partition(pts[1], k)[k])
        depth_c = (px_ - tx) * m[2, 0] + (py_ - ty) * m[2, 1] + (0.0 - tz) * m[2, 2]
        r_pts = max(float(depth_c) / z_per_d / 2.0, 0.005)
        # most depth points lie on the near wall: the axis is about a radius further away
        return px_ + SIL_OFFSET * r_pts * ax, py_ + SIL_OFFSET * r_pts * ay, r_pts

    if points is not None and points.shape[1] < SIL_MIN_POINTS:
        points = None
    if points is not None:
        px_, py_, r_pts = axis_of(points)
        if dbz < 0 and math.hypot(px_ - bx, py_ - by) > SIL_AGREE:
            # they disagree with the foot: first drop what is seen through the glass, beyond its far wall
            beyond = np.array([ax, ay]) @ points[:2] >= fx_ * ax + fy_ * ay + 2 * radius + SIL_BEHIND
            points = np.compress(~beyond, points, axis=1) if np.count_nonzero(~beyond) >= SIL_MIN_POINTS else None
            if points is not None:
                px_, py_, r_pts = axis_of(points)
        if points is not None and (dbz >= 0 or math.hypot(px_ - bx, py_ - by) > SIL_AGREE):  # the foot is hidden
            bx, by, radius = px_, py_, r_pts
    # the widest rows are the ones seen whole (a tumbler's rim); the outline's centre lies on the axis
    my, mx = np.nonzero(mask)
    u_c = ox + float(mx.mean()) * scale + half
    cx_, cy_, _ = ray(u_c, oy + float(my.mean()) * scale + half)
    k = int(0.9 * (widths.size - 1))
    zpd_rim = _depth_per_diameter(view, u_c, float(np.partition(widths, k)[k]) * scale)
    hidden = points is None and foot_hidden is not None and foot_hidden()
    by_foot = points is None and dbz < 0 and not hidden
    if hidden and known_radius is not None:
        depth_c = 2.0 * known_radius * zpd_rim
        bx, by, radius = tx + depth_c * cx_, ty + depth_c * cy_, known_radius  # rays have unit optical depth
    # height: where the top ray passes closest to the vertical line through the far rim
    rx, ry = bx + radius * ax, by + radius * ay
    dx, dy, dz = ray(ox + (ct[0] + ct[-1]) / 2 * scale + half, float(oy + r_top * scale))
    # minimise |t0 + s d - (rim + h ez)|: normal equations in (s, h)
    dd = dx * dx + dy * dy + dz * dz
    wx, wy, wz = rx - tx, ry - ty, -tz
    det = dd - dz * dz
    h = 0.0
    if det > 1e-12:
        s_ = ((wx * dx + wy * dy + wz * dz) - dz * wz) / det
        h = tz + s_ * dz
    h = max(float(h), 0.0)
    if points is not None:
        k = int(0.97 * (points.shape[1] - 1))
        h = max(h, float(np.partition(points[2], k)[k]))
    # nearest point: from the axis towards the robot, at half height
    gx, gy = float(view.foot[0]) - bx, float(view.foot[1]) - by
    gn = math.hypot(gx, gy) or 1.0
    pts = np.array([[bx, by, h / 2], [bx + radius * gx / gn, by + radius * gy / gn, h / 2]])
    centroid, nearest = view.plane.to_base(pts)
    ref_depth = float((bx - tx) * m[2, 0] + (by - ty) * m[2, 1] + (h / 2 - tz) * m[2, 2])
    rim = 0.0
    if by_foot:  # the rim's radius at the range the foot gives: along the centre ray, where it passes the axis
        dxy = math.hypot(cx_, cy_) or 1.0
        depth_c = ((bx - tx) * cx_ + (by - ty) * cy_) / (dxy * dxy)
        rim = max(depth_c, 0.0) / zpd_rim / 2.0
    return centroid, centroid.copy(), nearest, h, radius, ref_depth, rim


def _depth_per_diameter(view: CameraTable, u: float, width_px: float) -> float:
    """Optical depth per metre of diameter of an upright cylinder `width_px` wide about image column `u`: seen
    a = (u - cx) / fx off-axis, a cylinder of radius r at depth z is 2 r fx sqrt(1 + a^2) / z pixels wide."""
    return view.fx * math.hypot(1.0, (u - view.cx) / view.fx) / width_px


def _away(v: np.ndarray, n: np.ndarray) -> np.ndarray:
    """Unit horizontal (in-plane) component of `v`: the direction away from the camera along the table."""
    a = v - (v @ n) * n
    return a / max(float(np.linalg.norm(a)), 1e-9)
