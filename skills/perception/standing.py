"""What stands on the table: the table plane's map of the label cells, and the geometric evidence of objects.

Colour alone fails where an object looks like the table (white on a white table, a clear glass, warm dim light)
and where the table looks like an object (a dark wood edge taken for orange). The Pumas' own pipeline ANDed
the colour mask with a mask of what stands on the table plane; so does this stage. Every cell of the label
image (the ROI at 1/scale) is put into the table frame from its depth:

- `raised`: higher than `raised_height` above the plane, lower than the tallest object, and over the table
  (its foot, the point's XY in the table frame, lies inside the table's outline grown by `outline_margin`);
- `flat`: on the plane (within `raised_height`) and over the table: the bare table or a flat part of an
  object (a plate's floor, a spoon's bowl);
- `off`: a depth reading that is not over the table, below its top (its front face, the floor) or above the
  tallest object: nothing there is an object on the table.

`gate_labels` clears the colour labels of `off` cells and of `flat` cells that show the table's own colour (or
its shadow): a colour model that confuses the table with a colour then sees only what stands on it. Raised
cells that no colour claims get the label `unknown` (an object of a colour the model does not know, or the part
of a known one its ranges miss). `supported` tells, per segmented instance, whether the depth shows an object:
enough raised cells, or (a clear glass) enough cells without depth over the table.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from skills.perception.segmentation import GeometryLabels

UNKNOWN = "unknown"  # the colour of an object found by its geometry only
SEE_THROUGH_BRIGHT = 1.1  # a cell without depth brighter than this times the table (brightest channel) is a highlight

# Basic colour names for an object of a colour the model does not know (`hue_name`): OpenCV hue (0-179) sectors.
_HUES = (
    (8, "red"),
    (19, "orange"),
    (33, "yellow"),
    (43, "lime"),
    (78, "green"),
    (97, "cyan"),
    (128, "blue"),
    (148, "purple"),
    (172, "pink"),
    (180, "red"),
)


@dataclass(frozen=True)
class StandingParams:
    """Constants of the geometric stage (metres, cells)."""

    raised_height: float = 0.003  # above this, a cell stands out of the plane (the table's noise is ~0.6 mm)
    noise_sigmas: float = 4.0  # ... or this many times the table's own noise at the cell's depth, if more
    below_height: float = 0.004  # more than this below the plane: the table's front face, the floor
    outline_margin: float = 0.02  # a cell's foot may lie this far outside the seen table's outline
    foot_reach: int = 12  # cells: how far outside the seen table's outline (in the image) a point may lie
    beyond_table: float = 0.02  # m: a foot hidden by something at least this much nearer may be over the table
    flat_reach: int = 12  # cells: how far a flat part of an object reaches from its raised part or holes
    table_distance: float = 3.5  # colour distance (table-colour standard deviations) of the table's own cells
    shadow_chroma: float = 0.03  # chromaticity distance under which a darker cell is the table in shadow
    min_support: int = 4  # raised cells an instance needs (or the see-through share below)
    support_fraction: float = 0.03  # ... and at least this share of its cells
    part_chroma: float = 0.06  # chromaticity distance under which a large raised part is its neighbour's own
    rim_rows: int = 40  # cells a see-through object's silhouette may be continued above the table's far edge
    rim_contrast: int = 10  # levels (8-bit) a glass's cells differ from the wall beside it, and the wall's sides do not
    edge_cells: int = 3  # cells along the table's image outline where missing depth is a depth edge, not a hole
    min_glass_aspect: float = 0.25  # an object measured from its silhouette is at least this tall for its width
    float_height: float = 0.04  # m: an object found by geometry alone whose lowest part is higher does not stand
    hole_fraction: float = 0.2  # cells without depth over the table, share of an instance: a clear glass


@dataclass
class Cells:
    """The table-frame map of the label cells (all HxW like the label image)."""

    height: np.ndarray  # float32, m above the table (NaN without depth)
    valid: np.ndarray  # bool: a depth reading
    raised: np.ndarray  # bool
    flat: np.ndarray  # bool
    off: np.ndarray  # bool
    hole: np.ndarray  # bool: no depth, inside the table's image outline
    in_image: np.ndarray  # bool: inside the table's image outline (the table top's projection)
    strict: np.ndarray | None = None  # bool: raised above the table's own noise too (the same but in a noisy view)
    rise: float | np.ndarray = 0.003  # the height that noise asks for, per cell (a noisy view) or for the frame


def cell_map(frame, view, geo, roi, shape, scale: int, max_height: float, params: StandingParams) -> Cells:
    """Put every label cell (depth read at its corner, as the labels' colours are) into the table frame."""
    x0, y0 = roi[0], roi[1]
    h, w = shape
    s = scale
    z = np.ascontiguousarray(frame.depth[y0 : y0 + h * s : s, x0 : x0 + w * s : s], dtype=np.float32)
    a = ((x0 + s * np.arange(w, dtype=np.float32)) - np.float32(geo.cx)) / np.float32(geo.fx)
    b = ((y0 + s * np.arange(h, dtype=np.float32)) - np.float32(geo.cy)) / np.float32(geo.fy)
    m, t0 = geo.m.astype(np.float32), geo.t0.astype(np.float32)

    def coord(k: int, step: int = 1) -> np.ndarray:  # table-frame coordinate k of every cell (NaN without depth)
        zz, aa, bb = (z, a, b) if step == 1 else (z[::step, ::step], a[::step], b[::step])
        c = np.empty(zz.shape, dtype=np.float32)
        c[:] = bb[:, None] * m[1, k]
        c += aa[None, :] * m[0, k]
        c += m[2, k]
        c *= zz
        c += t0[k]
        return c

    height = coord(2)
    # over the table or not changes only at its edges: looked up on every other cell (~7 mm at 1 m)
    inside = _inside_outline(view.outline, coord(0, 2), coord(1, 2), params.outline_margin)
    if inside.shape != (h, w):
        inside = cv2.resize(inside.view(np.uint8), (w, h), interpolation=cv2.INTER_NEAREST).view(bool)
    valid = z > 0  # NaN compares False
    near = cv2.dilate(inside.view(np.uint8), np.ones((2 * params.foot_reach + 1,) * 2, np.uint8)).view(bool)
    with np.errstate(invalid="ignore"):  # raised cells just outside the outline: an object at the table's border?
        ys, xs = np.nonzero(near & ~inside & (height > params.raised_height) & (height < max_height))
    if ys.size:
        # the outline is the table seen: where the table under a point (its foot) is out of the image or hidden
        # behind something nearer (or a glass: no depth), the point may still be over the table; a foot whose
        # pixel shows it (or what lies beyond it: a wall's foot, the floor) is not over the table
        zz = z[ys, xs]
        foot = np.stack([zz * (a[xs] * m[0, k] + b[ys] * m[1, k] + m[2, k]) + t0[k] for k in range(2)])
        cam = geo.m[:, :2] @ (foot - geo.t0[:2, None]) - geo.m[:, 2:3] * geo.t0[2]
        with np.errstate(divide="ignore", invalid="ignore"):
            u = np.round(geo.fx * cam[0] / cam[2] + geo.cx)
            v = np.round(geo.fy * cam[1] / cam[2] + geo.cy)
        k_ = geo.k
        seen = (cam[2] > 0) & (u >= 0) & (u < k_.width) & (v >= 0) & (v < k_.height)
        over = ~seen
        at = np.flatnonzero(seen)
        shown = frame.depth[v[at].astype(np.intp), u[at].astype(np.intp)]
        over[at] = ~(shown >= cam[2, at] - params.beyond_table)  # NaN: a glass in front, say
        inside[ys[over], xs[over]] = True
    r = params.raised_height
    noise = raised_threshold(frame, view, geo, z, params)
    with np.errstate(invalid="ignore"):
        low = height <= r
        raised = inside & ~low & (height < max_height) & valid
        flat = inside & low & (height >= -r)
        below = np.maximum(noise, params.below_height) if not np.isscalar(noise) else params.below_height
        off = valid & ~((height >= -below) & (height < max_height) & inside)
        strict = raised if np.isscalar(noise) else raised & (height > noise)
    poly = np.zeros((h, w), dtype=np.uint8)
    if view.outline_px is not None:
        cv2.fillConvexPoly(poly, np.round((view.outline_px - (x0, y0)) / s).astype(np.int32), 1)
    in_image = poly.view(bool)
    # no depth along the table's outline is the sensor failing at the jump to what lies behind the table, not a
    # glass: holes are counted a few cells inside it
    k = 2 * params.edge_cells + 1
    interior = cv2.erode(poly, np.ones((k, k), np.uint8), borderType=cv2.BORDER_REPLICATE).view(bool)
    return Cells(height, valid, raised, flat, off, ~valid & interior, in_image, strict, noise)


def raised_threshold(frame, view, geo, z: np.ndarray, params: StandingParams) -> float | np.ndarray:
    """How high above the plane a cell must be to stand out of the table's own depth noise: `raised_height`, or
    `noise_sigmas` times the noise the table shows at the cell's depth (its plane samples' robust spread, in
    depth bins: a far, steep view of the table is noisier), whichever is more."""
    vs, us = view.table_pixels
    if vs.size < 40:
        return params.raised_height
    zt = frame.depth[vs, us].astype(np.float64)
    ht = geo.to_table(us.astype(np.float64), vs.astype(np.float64), zt)[2]
    order = np.argsort(zt)
    bins = np.array_split(order, 4)
    centres, sigmas = [], []
    for b in bins:
        d = ht[b]
        centres.append(float(np.median(zt[b])))
        sigmas.append(1.4826 * float(np.median(np.abs(d - np.median(d)))))
    t = params.noise_sigmas * np.asarray(sigmas)
    if float(t.max()) <= params.raised_height:
        return params.raised_height  # the usual case: one threshold for the frame
    zz = np.nan_to_num(z, nan=centres[0])
    return np.maximum(np.interp(zz, centres, t).astype(np.float32), np.float32(params.raised_height))


def _inside_outline(outline: np.ndarray | None, tx: np.ndarray, ty: np.ndarray, margin: float) -> np.ndarray:
    """Whether table-frame points (tx, ty; float32, NaN for none) lie within `margin` of the convex outline: a
    1 cm raster of it, looked up by `cv2.remap` (points off the raster, and NaN, are outside). Overwrites tx, ty."""
    if outline is None:
        return np.ones(tx.shape, dtype=bool)
    res = 0.01
    pts = outline.reshape(-1, 2).astype(float)
    lo = pts.min(axis=0) - margin - 2 * res
    hi = pts.max(axis=0) + margin + 2 * res
    size = np.ceil((hi - lo) / res).astype(int) + 1
    grid = np.zeros((size[1], size[0]), dtype=np.uint8)
    cv2.fillConvexPoly(grid, np.round((pts - lo) / res).astype(np.int32), 1)
    k = int(math.ceil(margin / res))
    if k > 0:
        grid = cv2.dilate(grid, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * k + 1, 2 * k + 1)))
    tx -= np.float32(lo[0])
    tx *= np.float32(1.0 / res)
    ty -= np.float32(lo[1])
    ty *= np.float32(1.0 / res)
    np.nan_to_num(tx, copy=False, nan=-10.0)
    np.nan_to_num(ty, copy=False, nan=-10.0)
    got = cv2.remap(grid, tx, ty, cv2.INTER_NEAREST, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
    return got.view(bool)


class TableColour:
    """The table's colour in this frame (from the plane's grid samples): mean and spread, for telling the table
    (and its shadows) from an object on it."""

    def __init__(self, samples: np.ndarray, max_samples: int = 250):
        px = np.asarray(samples, dtype=np.float32).reshape(-1, 3)
        if px.shape[0] > max_samples:
            px = px[:: -(-px.shape[0] // max_samples)]
        if px.shape[0] > 8:  # the plane's samples include flat parts of objects (a plate's floor): leave them out
            med = np.median(px, axis=0)
            mad = np.median(np.abs(px - med), axis=0) * 1.4826
            px = px[(np.abs(px - med) <= 4.0 * mad + 6.0).all(axis=1)]
        self.mean = px.mean(axis=0) if px.shape[0] else np.full(3, 128.0, dtype=np.float32)
        cov = np.cov(px.T) if px.shape[0] > 3 else np.eye(3) * 25.0
        self.inv = np.linalg.inv(cov + np.eye(3) * 9.0).astype(np.float32)
        s = max(float(self.mean.sum()), 1.0)
        self.chroma = (self.mean / s).astype(np.float32)
        self.brightness = s

    def like_table(self, rgb: np.ndarray, distance: float, shadow_chroma: float) -> np.ndarray:
        """(N,) bool: the (N,3) pixels look like the table: near its colour, or of its chromaticity in a shadow
        or in more light."""
        px = rgb.astype(np.float32)
        d = px - self.mean
        near = ((d @ self.inv) * d) @ _ONES < distance * distance
        s = px @ _ONES
        dev = np.abs(px - s[:, None] * self.chroma)  # chromaticity distance, times the brightness
        worst = np.maximum(np.maximum(dev[:, 0], dev[:, 1]), dev[:, 2])
        # the table's own chromaticity, darker (in an object's shadow) or brighter (lit more, a sheen): the table
        shade = (s < 1.6 * self.brightness) & (s > 0.2 * self.brightness) & (worst < shadow_chroma * s)
        return near | shade


_ONES = np.ones(3, dtype=np.float32)


def _lut(labels: frozenset[int] | tuple[int, ...]) -> np.ndarray:
    """A 256-entry bool table: which uint8 labels are in `labels` (a fast `np.isin` for label images)."""
    out = np.zeros(256, dtype=bool)
    out[list(labels)] = True
    return out


def gate_labels(
    labels: np.ndarray,
    rgb_cells: np.ndarray,
    cells: Cells,
    table: TableColour | None,
    geometry: GeometryLabels | None,
    params: StandingParams,
) -> None:
    """Clear the labels that the depth contradicts and give the geometry's labels to the cells no colour claims
    (in place; see the module docstring).

    `rgb_cells` (HxWx3) are the cells' colours as the labels were computed from (before white balance). Only a
    see-through colour may claim a cell without depth beyond the table's image outline (a clear glass's top
    seen against the wall; an opaque object there has depth), and only above a see-through object standing on
    the table. A see-through-only colour (`geometry.clear`) says nothing on a raised cell (a clear glass gives
    almost no depth of its own): such a cell is `geometry.raised`.
    """
    labels[cells.off] = 0
    # a flat part of an object (a plate's floor, a spoon's bowl) lies next to a raised part or to a glass's holes:
    # flat cells farther from both are the bare table, whatever their colour (a lit edge, a shadow, a reflection)
    k = 2 * params.flat_reach + 1
    near = cv2.dilate((cells.raised | cells.hole).view(np.uint8), cv2.getStructuringElement(cv2.MORPH_RECT, (k, k)))
    bare = cells.flat & ~near.view(bool)
    if table is not None:  # the coloured flat cells near objects that show the table's colour (or its shadow)
        ys, xs = np.nonzero(cells.flat & near.view(bool) & (labels > 0))
        if ys.size:
            like = table.like_table(rgb_cells[ys, xs], params.table_distance, params.shadow_chroma)
            bare[ys[like], xs[like]] = True
    labels[bare] = 0
    if geometry is not None:
        strict = cells.raised if cells.strict is None else cells.strict  # what no colour claims must stand out
        up = strict & (labels == 0)
        if geometry.clear:
            up |= strict & _lut(geometry.clear)[labels]
        ys, xs = np.nonzero(cells.hole & (labels == 0))
        if table is not None and ys.size:  # a hole brighter than the table is a highlight, which blinds depth too
            dull = rgb_cells[ys, xs].max(axis=1) <= SEE_THROUGH_BRIGHT * float(table.mean.max())
            ys, xs = ys[dull], xs[dull]
        labels[up] = geometry.raised
        labels[ys, xs] = geometry.hole
        if np.isscalar(cells.rise):  # no colour and flat: the table, as far as a hull goes
            labels[cells.flat & (labels == 0)] = geometry.table
        else:  # too noisy to call a thin object flat: only what looks like the table is the table
            labels[bare] = geometry.table
    overhang = ~cells.valid & ~cells.in_image
    if geometry is not None and geometry.see_through:
        kinds = _lut(geometry.see_through | {geometry.hole})
        overhang &= ~(_lut(geometry.see_through)[labels] & _below_continues(labels, cells.in_image, kinds))
    labels[overhang] = 0


def _below_continues(
    labels: np.ndarray, in_image: np.ndarray, kinds: np.ndarray, skip: int = 2, rows: int = 4, need: int = 2
) -> np.ndarray:
    """HxW bool: the columns where at least `need` of `rows` cells inside the table's image outline, `skip` cells
    below its far edge (where depth fails at the jump to the wall), hold one of the labels `kinds` (a `_lut`): a
    glass's top seen above the far edge continues a see-through object standing on the table there."""
    h, w = labels.shape
    top = np.argmax(in_image, axis=0)  # the far edge's row in each column (0 where the column has none)
    has = in_image.any(axis=0)
    r = np.minimum(top[None, :] + skip + np.arange(rows)[:, None], h - 1)
    cont = has & (kinds[labels[r, np.arange(w)[None, :]]].sum(axis=0) >= need)
    return np.broadcast_to(cont[None, :], (h, w))


def supported(mask: np.ndarray, box: tuple[int, int, int, int], cells: Cells, params: StandingParams) -> bool:
    """Whether an instance (mask cropped to `box` at the label resolution) shows an object standing on the
    table: enough raised cells, or enough of its cells over the table without depth (a clear glass)."""
    x, y, w, h = box
    n = int(np.count_nonzero(mask))
    if n == 0:
        return False
    up = int(np.count_nonzero(cells.raised[y : y + h, x : x + w] & mask))
    if up >= max(params.min_support, params.support_fraction * n):
        return True
    # no depth over the table (a glass's top above its far edge has none either, but the wall there neither)
    inside = mask & cells.in_image[y : y + h, x : x + w]
    holes = int(np.count_nonzero(inside & ~cells.valid[y : y + h, x : x + w]))
    return holes >= max(params.min_support, params.hole_fraction * int(np.count_nonzero(inside)))


def floating(inst, cells: Cells, params: StandingParams) -> bool:
    """Whether an instance's lowest raised cells are higher than `float_height` above the table: it does not
    stand on it (unless something in front hides its foot, which the caller asks)."""
    x, y, w, h = inst.box
    heights = cells.height[y : y + h, x : x + w][inst.mask & cells.raised[y : y + h, x : x + w]]
    if heights.size < params.min_support:
        return False
    k = int(0.05 * (heights.size - 1))
    return float(np.partition(heights, k)[k]) > params.float_height


def hue_name(rgb: np.ndarray) -> str:
    """A basic colour name for a mean RGB colour (white-balanced): black, white, grey, or the hue's name."""
    px = np.clip(np.asarray(rgb, dtype=float).reshape(1, 1, 3), 0, 255).astype(np.uint8)
    hue, sat, val = (int(v) for v in cv2.cvtColor(px, cv2.COLOR_RGB2HSV)[0, 0])
    if val < 45:
        return "black"
    if sat < 64:  # a quarter saturated: what white balance and shading leave of a white or a grey
        return "white" if val > 170 else "grey"
    return next(name for top, name in _HUES if hue < top)


def extend_up(
    mask: np.ndarray,
    box: tuple[int, int, int, int],
    rgb_cells: np.ndarray,
    in_image: np.ndarray,
    params: StandingParams,
) -> tuple[np.ndarray, tuple[int, int, int, int]]:
    """A see-through object's silhouette continued above the table's far edge, where neither colour nor depth
    shows it (a clear glass against a dark wall: the wall is out of range, and the glass there is only a paler
    wall): while the rows above its top differ in colour from the wall on both sides of it alike, they are the
    glass. Returns the mask and box (label resolution), unchanged when the object does not reach the far edge."""
    x, y, w, h = box
    rows = np.flatnonzero(mask.any(axis=1))
    if rows.size == 0 or w < 4:
        return mask, box
    top = int(rows[0])
    cols = np.flatnonzero(mask[top : top + 3].any(axis=0))
    c0, c1 = x + int(cols[0]), x + int(cols[-1])
    H, W = in_image.shape
    edge = np.argmax(in_image[:, c0 : c1 + 1], axis=0)  # the far edge's row in these columns
    if y + top > int(edge.min()) + params.edge_cells + 2:
        return mask, box  # its top is seen over the table: nothing to continue
    flank = max(2, (c1 - c0) // 3)
    lo, hi = c0 - 1 - flank, c1 + 1 + flank
    if lo < 0 or hi >= W or c1 - c0 < 3:
        return mask, box
    img = rgb_cells.astype(np.int16)
    # the rows between its top and the far edge (where depth fails at the edge) are the glass too
    gap = max(0, y + top - int(edge.min()))
    added = gap
    r = y + top - 1 - gap
    while r >= 0 and added < params.rim_rows + gap:
        inner = np.median(img[r, c0 + 1 : c1], axis=0)
        left = np.median(img[r, lo : c0 - 1], axis=0)
        right = np.median(img[r, c1 + 2 : hi + 1], axis=0)
        wall = np.abs(left - right).max() <= params.rim_contrast  # the same behind it on both sides
        if not (wall and min(np.abs(inner - left).max(), np.abs(inner - right).max()) > params.rim_contrast):
            break
        added += 1
        r -= 1
    if added == gap:  # nothing above the edge: leave it as it was
        return mask, box
    ny = min(y, y + top - added)
    grown = np.zeros((h + y - ny, w), dtype=bool)
    grown[y - ny :] = mask
    grown[y + top - added - ny : y + top - ny, c0 - x : c1 - x + 1] = True
    return grown, (x, ny, w, h + y - ny)
