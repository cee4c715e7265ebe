"""The perception entry point the skills call: `Perception(model).detect(frame) -> list[ObjectInfo]`.

Per frame: the table plane by RANSAC on a sparse depth grid; the table's image region (ROI, raised by the
tallest object) and its colour (white balance); colour labels of the ROI at 1/scale resolution through the
model's lookup table, the table-top cells without depth going to a see-through colour (a clear glass);
segmentation; a depth-dependent area check; 3D features of the masked pixels only; the paper's classification;
the `ObjectInfo` message with class-specific grasp angles and the priority constant.

An optional `ignore_mask` (full resolution, True = not the scene, e.g. the robot's own arm projected from its
kinematics) takes pixels out of the segmentation; an object whose mask touches it, the image border or the edge
of the table region is flagged `truncated` (its area and PCA describe only the visible part).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING

import cv2
import numpy as np

from skills.perception.classify import classify, grasp_angles
from skills.perception.colour import ColourSample
from skills.perception.geometry import (
    CameraTable,
    GeometryParams,
    ObjectFeatures,
    TablePlane,
    fit_plane_ransac,
    measure,
    pixel_rays,
)
from skills.perception.model import ModelError, PerceptionModel
from skills.perception.objects import PRIORITY, ObjectInfo
from skills.perception.segmentation import GeometryLabels, SegmentationParams, Segmenter, foot_hidden
from skills.perception.standing import (
    UNKNOWN,
    StandingParams,
    TableColour,
    cell_map,
    extend_up,
    floating,
    gate_labels,
    hue_name,
    supported,
)

if TYPE_CHECKING:  # only for annotations: the library needs no robot code at run time
    from robots.body import CameraFrame


IGNORED = 255  # label of the pixels an ignore mask takes out (never a colour index)


class FrameError(ValueError):
    """A camera frame that cannot be processed (the message says what is wrong with it)."""


@dataclass
class TableView:
    """What the first stage found: the plane, the image ROI (x0, y0, x1, y1), the table colour and its pixels."""

    plane: TablePlane | None
    roi: tuple[int, int, int, int]
    table_rgb: np.ndarray | None
    table_pixels: tuple[np.ndarray, np.ndarray]  # (v, u) of the grid samples on the table
    outline: np.ndarray | None = None  # convex hull (N, 1, 2) float32 of those samples in table-frame XY
    outline_px: np.ndarray | None = None  # that outline on the table projected into the image: (u, v) rows

    def on_table(self, point: np.ndarray, margin: float = 0.05) -> bool:
        """Whether a base-frame point lies over the seen table (within `margin` m of its outline)."""
        if self.plane is None or self.outline is None:
            return True
        xy = self.plane.to_table(np.asarray(point, dtype=float)[None, :])[0, :2]
        return cv2.pointPolygonTest(self.outline, (float(xy[0]), float(xy[1])), True) >= -margin


def check_frame(frame) -> None:
    """Raise FrameError unless `frame` is a usable CameraFrame."""
    for attr in ("rgb", "depth", "intrinsics", "camera_pose"):
        if not hasattr(frame, attr):
            raise FrameError(f"the frame has no {attr!r}: pass a robots.body.CameraFrame")
    rgb, depth, k = frame.rgb, frame.depth, frame.intrinsics
    if not (isinstance(rgb, np.ndarray) and rgb.ndim == 3 and rgb.shape[2] == 3 and rgb.dtype == np.uint8):
        raise FrameError(f"frame.rgb must be an HxWx3 uint8 array, got {getattr(rgb, 'shape', None)}")
    if not (isinstance(depth, np.ndarray) and depth.shape == rgb.shape[:2]):
        raise FrameError(f"frame.depth must be HxW like rgb {rgb.shape[:2]}, got {getattr(depth, 'shape', None)}")
    if not np.issubdtype(depth.dtype, np.floating):
        raise FrameError(f"frame.depth must be float metres (NaN = no reading), got {depth.dtype}")
    if (k.width, k.height) != (rgb.shape[1], rgb.shape[0]):
        raise FrameError(f"intrinsics are {k.width}x{k.height} but the image is {rgb.shape[1]}x{rgb.shape[0]}")
    if np.shape(frame.camera_pose) != (4, 4):
        raise FrameError(f"frame.camera_pose must be 4x4, got shape {np.shape(frame.camera_pose)}")


class Perception:
    """Detects and classifies the objects on the table in one RGB-D frame.

    `model` is a PerceptionModel, a model name (`skills/perception/models/<name>.yaml`) or a YAML path.
    `table_height` (base frame, m), when known from the arena map, narrows the plane search and stands in for
    the plane when RANSAC finds none. `last_view` keeps the table stage of the last frame (for reports).
    """

    def __init__(self, model: PerceptionModel | str | Path, table_height: float | None = None):
        self.model = model if isinstance(model, PerceptionModel) else PerceptionModel.load(model)
        self.table_height = table_height
        names = self.model.colours.colour_names
        self.standing = StandingParams()
        see_through = self.model.colours.see_through_names
        glassy = {c.name for c in self.model.colours.colours if c.mode == "glass"}
        # the labels of cells found by geometry only (raised, holes) follow the colours' labels
        self.geometry_labels = GeometryLabels(
            raised=len(names) + 1,
            hole=len(names) + 2,
            table=len(names) + 3,
            see_through=frozenset(i + 1 for i, n in enumerate(names) if n in glassy),
            clear=frozenset(names.index(n) + 1 for n in see_through),
        )
        self.segmenter = Segmenter(names + [UNKNOWN, UNKNOWN, "table"], self.model.segmentation)
        self.last_view: TableView | None = None
        self._rays: dict = {}

    def table(self, frame: CameraFrame) -> TableView:
        """Fit the table plane and find the table's image region and colour."""
        return find_table(frame, self.model.geometry, self.model.segmentation, self.table_height, self._rays)

    # --- stages 2 and 3: segmentation and geometry ---------------------------------------------------------------

    def labels(self, frame: CameraFrame, view: TableView) -> np.ndarray:
        """Colour labels of the ROI at the mask resolution (white-balanced by the table colour)."""
        return self._labels(frame, view)[0]

    def _labels(self, frame: CameraFrame, view: TableView) -> tuple[np.ndarray, np.ndarray]:
        """(labels, the cells' RGB they were computed from, before white balance)."""
        x0, y0, x1, y1 = view.roi
        s = self.model.segmentation.scale
        crop = frame.rgb[y0:y1, x0:x1]
        if s > 1:
            crop = cv2.resize(crop, ((x1 - x0) // s, (y1 - y0) // s), interpolation=cv2.INTER_NEAREST)
        return self.model.colours.label_image(crop, self.model.colours.gains(view.table_rgb)), crop

    def features(self, frame: CameraFrame, ignore_mask: np.ndarray | None = None) -> list[ObjectFeatures]:
        """Segment the frame and measure every object (no classification): the training input.

        `ignore_mask` (HxW bool, optional): pixels that are not the scene (see the module docstring)."""
        check_frame(frame)
        if ignore_mask is not None and np.shape(ignore_mask) != frame.rgb.shape[:2]:
            raise FrameError(f"ignore_mask must be HxW like rgb {frame.rgb.shape[:2]}, got {np.shape(ignore_mask)}")
        view = self.table(frame)
        self.last_view = view
        if view.plane is None:
            return []
        x0, y0, x1, y1 = view.roi
        if x1 - x0 < 2 or y1 - y0 < 2:
            return []
        labels, rgb_cells = self._labels(frame, view)
        s = self.model.segmentation.scale
        plane = view.plane
        geo = CameraTable(frame, plane)
        cells = cell_map(
            frame, view, geo, view.roi, labels.shape, s, self.model.geometry.max_object_height, self.standing
        )
        table_colour = None
        if view.table_pixels[0].size >= 8:
            table_colour = TableColour(frame.rgb[view.table_pixels])
        geometry = self.geometry_labels
        gate_labels(labels, rgb_cells, cells, table_colour, geometry, self.standing)
        ignored = _label_mask(ignore_mask, view.roi, s) if ignore_mask is not None else None
        if ignored is not None:
            labels[ignored] = IGNORED
        k = frame.intrinsics
        th = self.model.thresholds
        sp = self.model.segmentation
        a_lo, a_hi = th.area_bounds() if th is not None else (sp.min_area, sp.max_area)
        depth = frame.depth

        def bare_table(my: np.ndarray, mx: np.ndarray) -> np.ndarray:
            v, u = y0 + my * s, x0 + mx * s
            z = depth[v, u].astype(float)
            ok = z > 0
            out = np.zeros(my.size, dtype=bool)
            out[ok] = geo.to_table(u[ok], v[ok], z[ok])[2] < 0.006  # the table, or the floor beyond it
            return out

        out = []
        gains = self.model.colours.gains(view.table_rgb)

        in_front = labels.copy()  # what may hide a glass's foot: an object's label, not a hole (a glass's cells)
        in_front[(labels == geometry.hole) | (labels == geometry.table)] = 0

        def chroma(inst) -> np.ndarray:  # mean chromaticity of an instance's own cells
            x, y, w, h = inst.box
            px = rgb_cells[y : y + h, x : x + w][inst.mask].astype(np.float32).mean(axis=0)
            return px / max(float(px.sum()), 1.0)

        def alike(part, coloured) -> bool:  # a raised part of the object's own hue (a shadowed side)
            return float(np.abs(chroma(part) - chroma(coloured)).max()) < self.standing.part_chroma

        for inst in self.segmenter.segment(labels, bare_table, geometry, cells.raised, alike):
            if not supported(inst.mask, inst.box, cells, self.standing):
                continue  # nothing stands there: the table's edge, a shadow, a patch of table-like colour
            if inst.label == geometry.hole and geometry.clear:
                self._name_see_through(inst, rgb_cells, gains)
            if (
                inst.label == geometry.raised
                and floating(inst, cells, self.standing)
                and not foot_hidden(inst, in_front)
            ):
                continue  # found by its geometry, but held above the table: the robot's own hand, say
            if inst.label in geometry.clear:  # a glass's top above the table's far edge: by its colour alone
                inst.mask, inst.box = extend_up(inst.mask, inst.box, rgb_cells, cells.in_image, self.standing)
                inst.pixels = int(np.count_nonzero(inst.mask))
            mask, ox, oy = inst.mask, x0 + inst.box[0] * s, y0 + inst.box[1] * s
            # depth-dependent area check, with the table depth under the middle of the box
            z_ref = geo.table_depth(ox + mask.shape[1] * s / 2, oy + mask.shape[0] * s / 2)
            if math.isfinite(z_ref) and not a_lo <= inst.pixels * s * s * z_ref**2 / (k.fx * k.fy) <= a_hi:
                continue
            f = measure(
                inst.colour,
                mask,
                (ox, oy),
                s,
                geo,
                self.model.geometry,
                th.radius_of(inst.colour) if th is not None else None,
                partial(foot_hidden, inst, in_front),
                see_through=inst.label in geometry.clear,
            )
            if not view.on_table(f.center_point):
                continue
            if f.from_silhouette and f.bbox[3] < self.standing.min_glass_aspect * f.bbox[2]:
                continue  # measured from missing depth, and a strip in the image: a depth edge, not a glass
            f.mask = _full_mask(mask, s)
            f.truncated = _touches_edge(inst.box, mask, ignored, view.roi, s, frame.rgb.shape[:2])
            if inst.label in (geometry.raised, geometry.hole):
                bx, by, bw, bh = inst.box
                mean = rgb_cells[by : by + bh, bx : bx + bw][mask].mean(axis=0)
                f.hue = hue_name(mean if gains is None else mean * gains)
            out.append(f)
        return out

    def _name_see_through(self, inst, rgb_cells: np.ndarray, gains: np.ndarray | None) -> None:
        """An object found by its missing depth alone is of the model's see-through colour (in place); of several,
        the one whose training pixels its mean colour is nearest."""
        names = self.model.colours.colour_names
        clear = sorted(self.geometry_labels.clear)
        best = clear[0]
        if len(clear) > 1:
            x, y, w, h = inst.box
            mean = rgb_cells[y : y + h, x : x + w][inst.mask].mean(axis=0)
            mean = mean if gains is None else np.clip(mean * gains, 0, 255)
            entries = [c for c in self.model.colours.colours if names.index(c.name) + 1 in clear]
            best = names.index(min(entries, key=lambda c: float(c.distance(mean[None, :])[0])).name) + 1
        inst.colour, inst.label = names[best - 1], best

    # --- the entry point ---------------------------------------------------------------------------------------

    def detect(self, frame: CameraFrame, ignore_mask: np.ndarray | None = None) -> list[ObjectInfo]:
        """Every object on the table, classified, nearest first. [] when no table is in view.

        `ignore_mask` (HxW bool, optional): pixels to leave out, e.g. the robot's own links."""
        if self.model.thresholds is None:
            raise ModelError(
                f"model {self.model.name!r} has no thresholds: train them (learn_thresholds) before detect()"
            )
        objects = []
        for f in self.features(frame, ignore_mask):
            label, conf = classify(f, self.model.thresholds)
            objects.append(to_object_info(f, label, conf))
        objects.sort(key=lambda o: float(np.hypot(o.nearest_point[0], o.nearest_point[1])))
        return objects

    def annotate(self, frame: CameraFrame, objects: list[ObjectInfo]) -> np.ndarray:
        """The frame's RGB image with masks, boxes, PCA axes and labels drawn (see `annotate`)."""
        from skills.perception.annotate import annotate

        return annotate(frame.rgb, objects, frame.intrinsics, frame.camera_pose)


def _grid(k, step: int, cache: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[int, int]]:
    key = (k.width, k.height, k.fx, k.fy, k.cx, k.cy, step)
    if key not in cache:
        vs, us = np.mgrid[step // 2 : k.height : step, step // 2 : k.width : step]
        shape = vs.shape
        vs, us = vs.ravel(), us.ravel()
        cache[key] = (vs, us, np.ascontiguousarray(pixel_rays(us.astype(float), vs.astype(float), k).T), shape)
    return cache[key]


def find_table(
    frame,
    gp: GeometryParams | None = None,
    sp: SegmentationParams | None = None,
    table_height: float | None = None,
    cache: dict | None = None,
) -> TableView:
    """The table plane (RANSAC on a sparse depth grid), its image region raised by the tallest object, and the
    table colour (median RGB of the grid samples on the plane)."""
    gp = gp or GeometryParams()
    sp = sp or SegmentationParams()
    k = frame.intrinsics
    pose = np.asarray(frame.camera_pose, dtype=float)
    rot, eye = pose[:3, :3], pose[:3, 3]
    vs, us, rays, grid_shape = _grid(k, gp.grid_step, {} if cache is None else cache)
    z = frame.depth[vs, us].astype(float)
    ok = np.flatnonzero(z > 0)
    pts = rot @ (rays[:, ok] * z[ok]) + eye[:, None]  # (3, N) base frame
    zlo, zhi = gp.table_z_range
    if table_height is not None:
        zlo, zhi = table_height - 0.1, table_height + 0.1
    inz = np.flatnonzero((pts[2] > zlo) & (pts[2] < zhi))
    pts = pts.take(inz, axis=1)
    fit = fit_plane_ransac(pts, gp)
    h, w = frame.rgb.shape[:2]
    none = (np.zeros(0, int), np.zeros(0, int))
    if fit is None:
        if table_height is None:
            return TableView(None, (0, 0, w, h), None, none)
        return TableView(TablePlane(np.array([0.0, 0.0, 1.0]), -table_height), (0, 0, w, h), None, none)
    normal, offset, inl = fit
    plane = TablePlane(normal, offset, int(inl.sum()))
    inl = np.flatnonzero(inl)
    sel = ok[inz[inl]]
    # the table is the largest connected patch of inliers (a wall band at table height is not the table)
    on = np.zeros(vs.size, dtype=np.uint8)
    on[sel] = 1
    n_cc, cc, stats, _ = cv2.connectedComponentsWithStats(on.reshape(grid_shape), connectivity=8)
    if n_cc > 2:
        biggest = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
        keep = np.flatnonzero(cc.ravel()[sel] == biggest)
        sel, inl = sel[keep], inl[keep]
    tv, tu = vs[sel], us[sel]
    table_rgb = None
    if sel.size:
        px = frame.rgb[tv[::3], tu[::3]]
        mid = px.shape[0] // 2
        table_rgb = np.array([float(np.partition(px[:, c], mid)[mid]) for c in range(3)])
    # the table's outline (convex hull in the table plane) and the ROI: the outline on the table and raised
    # by the tallest object, projected into the image
    txy = (plane.rotation[:, :2].T @ (pts.take(inl, axis=1) - plane.origin[:, None])).T
    outline = cv2.convexHull(np.ascontiguousarray(txy, dtype=np.float32))
    corners = outline.reshape(-1, 2).astype(float)
    ring = np.zeros((3, 2 * corners.shape[0]))
    ring[:2, : corners.shape[0]] = corners.T
    ring[:2, corners.shape[0] :] = corners.T
    ring[2, corners.shape[0] :] = gp.max_object_height
    cam = rot.T @ (plane.rotation @ ring + (plane.origin - eye)[:, None])
    front = cam[2] > 0.05
    m = sp.roi_margin + gp.grid_step
    s = sp.scale
    lu = k.fx * cam[0, front] / cam[2, front] + k.cx
    lv = k.fy * cam[1, front] / cam[2, front] + k.cy
    n_top = int(np.count_nonzero(front[: corners.shape[0]]))  # the front corners on the table come first
    outline_px = np.column_stack([lu[:n_top], lv[:n_top]]) if n_top >= 3 else None
    lu, lv = np.concatenate([lu, tu]), np.concatenate([lv, tv])
    x0 = int(np.clip(lu.min() - m, 0, w)) // s * s
    y0 = int(np.clip(lv.min() - m, 0, h)) // s * s
    x1 = int(np.clip(lu.max() + m, 0, w)) // s * s
    y1 = int(np.clip(lv.max() + m, 0, h)) // s * s
    return TableView(plane, (x0, y0, x1, y1), table_rgb, (tv, tu), outline, outline_px)


def training_sample(
    frame, masks: dict[str, np.ndarray], gp: GeometryParams | None = None, table_height: float | None = None
) -> ColourSample:
    """A colour-training sample from a rendered frame and its per-colour masks (keys `colour` or
    `colour/mode`), with the table pixels the pipeline itself finds as the white-balance reference.

    The colours must be told apart from what the pipeline looks at, the table top and what stands on it: the
    background to reject is the table's image region (its outline on the table, raised by the tallest object)
    outside the masks. The wall and the floor beyond the table never reach the segmentation (their depth is not
    over the table), so ranges tightened against them would only lose object pixels."""
    check_frame(frame)
    gp = gp or GeometryParams()
    view = find_table(frame, gp, None, table_height)
    table = background = None
    if view.plane is not None and view.table_pixels[0].size:
        union = np.zeros(frame.rgb.shape[:2], dtype=bool)
        for m in masks.values():
            union |= np.asarray(m, dtype=bool)
        table = np.zeros(frame.rgb.shape[:2], dtype=bool)
        table[view.table_pixels] = True
        table &= ~union
        region = _table_region(frame, view, gp)
        if region is not None:
            background = region & ~union
    return ColourSample(
        frame.rgb, masks, background=background, table=table, source=f"frame@{getattr(frame, 'stamp', 0.0)}"
    )


def _table_region(frame, view: TableView, gp: GeometryParams) -> np.ndarray | None:
    """HxW bool: the table top's outline in the image and the same outline raised by the tallest object (their
    convex hull): where objects standing on the table can appear."""
    if view.plane is None or view.outline is None:
        return None
    corners = view.outline.reshape(-1, 2).astype(float)
    n = corners.shape[0]
    ring = np.zeros((3, 2 * n))
    ring[:2, :n] = corners.T
    ring[:2, n:] = corners.T
    ring[2, n:] = gp.max_object_height
    pose = np.asarray(frame.camera_pose, dtype=float)
    rot, eye = pose[:3, :3], pose[:3, 3]
    cam = rot.T @ (view.plane.rotation @ ring + (view.plane.origin - eye)[:, None])
    front = cam[2] > 0.05
    if np.count_nonzero(front) < 3:
        return None
    k = frame.intrinsics
    uv = np.column_stack([k.fx * cam[0, front] / cam[2, front] + k.cx, k.fy * cam[1, front] / cam[2, front] + k.cy])
    h, w = frame.rgb.shape[:2]
    uv = np.clip(uv, -4 * w, 4 * w)
    out = np.zeros((h, w), dtype=np.uint8)
    cv2.fillConvexPoly(out, cv2.convexHull(np.round(uv).astype(np.int32)), 1)
    return out.view(bool)


def _full_mask(mask: np.ndarray, s: int) -> np.ndarray:
    """A mask at the label resolution scaled up to full resolution."""
    if s == 1:
        return mask.copy()
    h, w = mask.shape
    return cv2.resize(mask.view(np.uint8), (w * s, h * s), interpolation=cv2.INTER_NEAREST).view(bool)


def _label_mask(ignore_mask: np.ndarray, roi: tuple[int, int, int, int], s: int) -> np.ndarray | None:
    """The ROI part of a full-resolution ignore mask at the label resolution (a cell is ignored when any of its
    pixels is); None when it ignores nothing there."""
    x0, y0, x1, y1 = roi
    crop = np.ascontiguousarray(ignore_mask[y0:y1, x0:x1], dtype=np.uint8)
    if not crop.any():
        return None
    if s > 1:
        crop = cv2.resize(crop, ((x1 - x0) // s, (y1 - y0) // s), interpolation=cv2.INTER_AREA)
    return crop > 0


def _touches_edge(
    box, mask: np.ndarray, ignored: np.ndarray | None, roi: tuple[int, int, int, int], s: int, image: tuple[int, int]
) -> bool:
    """Whether an instance (box and mask at the label resolution of the ROI) reaches the image border or lies next
    to ignored cells: then only part of the object is seen."""
    x, y, w, h = box
    x0, y0, x1, y1 = roi
    H, W = ignored.shape if ignored is not None else mask.shape
    hl, wl = (y1 - y0) // s, (x1 - x0) // s
    if (x <= 0 and x0 <= 0) or (y <= 0 and y0 <= 0):
        return True
    if (x + w >= wl and x1 > image[1] - s) or (y + h >= hl and y1 > image[0] - s):
        return True
    if ignored is None:
        return False
    bx0, by0, bx1, by1 = max(x - 2, 0), max(y - 2, 0), min(x + w + 2, W), min(y + h + 2, H)
    near = ignored[by0:by1, bx0:bx1]
    if not near.any():
        return False
    grown = np.zeros(near.shape, dtype=np.uint8)
    grown[y - by0 : y - by0 + h, x - bx0 : x - bx0 + w] = mask
    grown = cv2.dilate(grown, np.ones((5, 5), np.uint8))
    return bool(np.any(grown.view(bool) & near))


def to_object_info(f: ObjectFeatures, object_class: str, confidence: float) -> ObjectInfo:
    """The paper's per-object message from the features and the class."""
    roll, pitch, yaw = grasp_angles(object_class, f)
    return ObjectInfo(
        object_class=object_class,
        colour=f.colour,
        centroid=f.centroid,
        center_point=f.center_point,
        nearest_point=f.nearest_point,
        eigenvalues=f.eigenvalues,
        eigenvectors=f.eigenvectors,
        size=f.size,
        height=f.height,
        bbox=f.bbox,
        centroid_px=f.centroid_px,
        pixel_area=f.pixel_area,
        metric_area=f.metric_area,
        point_count=f.point_count,
        roll=roll,
        pitch=pitch,
        yaw=yaw,
        priority=PRIORITY[object_class],
        confidence=confidence,
        mask=f.mask,
        truncated=f.truncated,
        hue=f.hue,
    )
