"""Segmentation: colour labels -> per-colour masks -> closing, dilation -> components -> convex hull instances.

Each colour is its own mask, so touching objects of different colours stay apart. The dilation joins the pieces
of an object into one component; its hull, shrunk back by the dilation, is the object's outline. The hull fills
what the colour ranges missed (highlights, shadows: the paper's reason for the hull), and the pixels another
colour claims are then taken out of it again, so a hull never swallows a neighbour of another colour.

A blob of one colour that lies wholly inside other objects' hulls (its surrounding ring is covered by them) is a
highlight or reflection on an object, or a blend seen through a glass, not an object: it is merged into the
object covering most of its ring. An object standing in
front of another is not enclosed, since its foot meets the table outside the other's outline. Two touching
objects of the same colour stay one instance.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import cv2
import numpy as np

BRIDGE_AREA = 30  # px at the mask resolution: a part this large may be joined across a highlight
OBJECT_PIXELS = 6  # times min_pixels: a raised part this large could be an object of its own
SOLID_SHARE = 0.15  # an instance this much raised stands out of the table: it is not seen through


@dataclass(frozen=True)
class SegmentationParams:
    """Tunable constants of the segmentation stage (saved with the model). Sizes at the mask resolution."""

    scale: int = 2  # colour masks at 1/scale of the image resolution
    close_kernel: int = 5  # ellipse, px
    dilate_kernel: int = 3  # ellipse, px
    min_pixels: int = 10  # components smaller than this are specks
    join_gap: int = 4  # hulls of one colour closer than this (px) are one object broken by a highlight
    enclosed_fraction: float = 0.8  # a blob whose ring lies this much inside another object's hull merges
    blend_fraction: float = 0.35  # ... or inside several hulls, when at most this size of the main container
    see_through_open: int = 3  # opening (px) of the cells found by geometry alone (raised cells no colour claims,
    # holes in the table's depth): thinner ones are depth edges, not an object
    roi_margin: int = 8  # px (full resolution) around the table region
    min_area: float = 3e-4  # m^2: objects outside [min_area, max_area] are dropped while no thresholds are
    max_area: float = 0.25  # learnt (after that the class area ranges set the bounds)


@dataclass
class Instance:
    """One segmented object at the mask resolution: colour label, box (x, y, w, h) and its mask cropped to it."""

    label: int
    colour: str
    box: tuple[int, int, int, int]
    mask: np.ndarray  # bool, box-sized
    hull: np.ndarray | None = None  # bool, box-sized: the filled convex hull before other colours are removed
    pixels: int = -1  # mask pixel count (computed when not given)

    def __post_init__(self) -> None:
        if self.pixels < 0:
            self.pixels = int(np.count_nonzero(self.mask))


@dataclass(frozen=True)
class GeometryLabels:
    """The labels a geometric stage adds to a label image, and how they go with the colours' labels.

    `raised`: raised cells no colour claims; `hole`: cells of the table top without depth (and not a highlight)
    no colour claims; `table`: the bare table (flat cells of the table's colour, or far from anything raised),
    which an opaque object's hull does not take. `see_through`: the colour labels with a see-through entry
    (their objects show holes); `clear`: those that are see-through only (a clear glass: its few raised cells
    are not its own).
    """

    raised: int
    hole: int
    table: int
    see_through: frozenset[int] = frozenset()
    clear: frozenset[int] = frozenset()

    def free_for(self, lab: int) -> tuple[int, ...]:
        """The labels a hull of colour `lab` takes like uncoloured cells: raised cells; for a see-through colour
        also holes and the bare table (seen through it), and for one that is see-through only not raised cells
        (what stands out of the table inside a clear glass's outline is behind it or in front of it)."""
        if lab in self.clear:
            return (0, self.hole, self.table)
        return (0, self.raised, self.hole, self.table) if lab in self.see_through else (0, self.raised)

    def may_join(self, part: int, coloured: int, solid: bool = True) -> bool:
        """Whether a left-over instance of geometry label `part` may join a touching instance of colour
        `coloured` (`solid`: that instance stands out of the table, it is not seen through): raised parts an
        object that is not clear, holes a see-through one."""
        if part == self.hole:
            return coloured in self.see_through and not solid
        return coloured not in self.clear


def foot_hidden(inst: Instance, labels: np.ndarray, rows: int = 3) -> bool:
    """Whether, under most of an instance's bottom outline, the next `rows` cells hold another label: an object
    (or an ignored region) in front hides its foot."""
    x, y, w, h = inst.box
    cols = np.flatnonzero(inst.mask.any(axis=0))
    low = y + h - 1 - np.argmax(inst.mask[::-1, cols], axis=0)  # the lowest mask row of each column
    below = np.minimum(low[None, :] + np.arange(1, rows + 1)[:, None], labels.shape[0] - 1)
    lab = labels[below, x + cols[None, :]]
    return bool(np.mean(((lab != 0) & (lab != inst.label)).any(axis=0)) > 0.5)


def _kernel(size: int) -> np.ndarray | None:
    if size <= 1:
        return None
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size, size))


class Segmenter:
    """Turns a colour-label image into object instances (see the module docstring)."""

    def __init__(self, colour_names: list[str], params: SegmentationParams):
        self.names = list(colour_names)
        self.params = params
        self._close = _kernel(params.close_kernel)
        self._dilate = _kernel(params.dilate_kernel)

    def segment(
        self,
        labels: np.ndarray,
        bare_table=None,
        geometry: GeometryLabels | None = None,
        solid: np.ndarray | None = None,
        alike: Callable[[Instance, Instance], bool] | None = None,
    ) -> list[Instance]:
        """Instances of every colour present in `labels` (uint8, 0 = no colour).

        `bare_table(ys, xs) -> bool array`, when given, says which label-image pixels show the bare table (valid
        depth on the plane); two parts of one colour separated by no colour and no bare table (a highlight cut
        across an object: bright, and often without depth) are then joined into one object.

        `geometry` names the labels of cells found by their geometry alone (no colour claims them): raised cells
        and holes in the table's depth. A coloured object's hull takes raised cells as it takes uncoloured ones,
        holes only when the colour is see-through (an opaque object has depth). What is left over, opened by
        `see_through_open` so that slivers at depth edges go, is segmented last; each such instance joins the
        coloured instance it touches most (a part of that object its colour ranges missed: a shadowed side, the
        holes of a translucent cup) when it may (`GeometryLabels.may_join`; `solid`, the raised cells, tells an
        opaque object from a see-through one); a raised part as large as an object stays apart unless
        `alike(part, coloured)` says it looks like that object (a shadowed side, not a neighbour of a colour the
        model does not know); one touching none stays an instance of its geometry label.
        """
        p = self.params
        out: list[Instance] = []
        extra = () if geometry is None else (geometry.raised, geometry.hole, geometry.table)
        for lab in range(1, len(self.names) + 1):
            if lab not in extra:
                out += self._colour_instances(labels, lab, bare_table, geometry)
        out = self._merge_enclosed(out, labels.shape)
        if geometry is not None:
            found = []
            opening = _kernel(p.see_through_open)
            for lab in extra[:2]:
                rest = cv2.compare(labels, lab, cv2.CMP_EQ)
                for inst in out:  # what the coloured objects took is theirs
                    x, y, w, h = inst.box
                    rest[y : y + h, x : x + w][inst.mask] = 0
                if opening is not None:
                    rest = cv2.morphologyEx(rest, cv2.MORPH_OPEN, opening)
                if cv2.countNonZero(rest) >= p.min_pixels:
                    own = np.where((labels == lab) & (rest == 0), 0, labels).astype(labels.dtype)
                    found += self._colour_instances(own, lab, None, None)
            out = self._attach(out, found, geometry, solid, alike)
        return self._unshare(out, labels.shape)

    def _colour_instances(
        self, labels: np.ndarray, lab: int, bare_table, geometry: GeometryLabels | None
    ) -> list[Instance]:
        """The instances of one colour label: closing, dilation, components, hulls (see the module docstring)."""
        p = self.params
        out: list[Instance] = []
        pad = p.close_kernel + p.dilate_kernel
        H, W = labels.shape
        raw = cv2.compare(labels, lab, cv2.CMP_EQ)  # 255 where the label is lab
        if cv2.countNonZero(raw) < p.min_pixels:
            return out
        bx, by, bw, bh = cv2.boundingRect(raw)
        x0, y0 = max(bx - pad, 0), max(by - pad, 0)
        x1, y1 = min(bx + bw + pad, W), min(by + bh + pad, H)
        mask = raw[y0:y1, x0:x1]
        if self._close is not None:
            mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, self._close)
        if self._dilate is not None:
            mask = cv2.dilate(mask, self._dilate)
        contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE, offset=(x0, y0))
        hulls = []
        for c in contours:
            # pixel count of the blob ~ polygon area + half its perimeter + 1 (Pick)
            if len(c) < 2 or cv2.contourArea(c) + cv2.arcLength(c, True) / 2 + 1 < p.min_pixels:
                continue
            hulls.append(cv2.convexHull(c))
        free_labels = (0,) if geometry is None else geometry.free_for(lab)
        free_lut = np.zeros(256, dtype=bool)
        free_lut[list(free_labels)] = True
        # parts of one object may be bridged across raised cells even where its hull does not take them (a clear
        # glass cut by something standing in front of it)
        bridging = free_labels if geometry is None else tuple(sorted({*free_labels, geometry.raised}))
        for hull in self._group_hulls(hulls, labels, p.join_gap, bare_table, bridging):
            x, y, w, h = cv2.boundingRect(hull)
            filled = np.zeros((h, w), dtype=np.uint8)
            cv2.fillConvexPoly(filled, hull - np.array([x, y], dtype=hull.dtype), 1)
            if self._dilate is not None:  # the dilation joined the pieces; take it back off the outline
                filled = cv2.erode(filled, self._dilate, borderType=cv2.BORDER_CONSTANT, borderValue=0)
            crop = labels[y : y + h, x : x + w]
            own = crop == lab
            fill = filled.astype(bool)
            if np.count_nonzero(own & fill) < p.min_pixels:  # specks grown by the closing
                continue
            free = free_lut[crop] if len(free_labels) > 1 else crop == 0
            inst = _main_pieces(fill & (own | free), p.min_pixels)
            n_px = int(np.count_nonzero(inst))
            if n_px >= p.min_pixels:
                out.append(Instance(int(lab), self.names[lab - 1], (x, y, w, h), inst, fill, n_px))
        return out

    def _attach(
        self,
        coloured: list[Instance],
        found: list[Instance],
        geometry: GeometryLabels,
        solid: np.ndarray | None,
        alike: Callable[[Instance, Instance], bool] | None,
    ) -> list[Instance]:
        """Give each geometry-only instance to the coloured instance it touches most, if it may join that one
        (`GeometryLabels.may_join`); otherwise, or touching none, it is an object of its own."""
        alone = []
        for a in found:
            x, y, w, h = a.box
            x0, y0, x1, y1 = x - 1, y - 1, x + w + 1, y + h + 1
            grown = np.zeros((h + 2, w + 2), dtype=np.uint8)
            grown[1:-1, 1:-1] = a.mask
            grown = cv2.dilate(grown, np.ones((3, 3), np.uint8)).view(bool)
            touching = []
            for b in coloured:
                bx, by, bw, bh = b.box
                ox0, oy0, ox1, oy1 = max(bx, x0), max(by, y0), min(bx + bw, x1), min(by + bh, y1)
                if ox1 <= ox0 or oy1 <= oy0:
                    continue
                mine = grown[oy0 - y0 : oy1 - y0, ox0 - x0 : ox1 - x0]
                n = int(np.count_nonzero(mine & b.mask[oy0 - by : oy1 - by, ox0 - bx : ox1 - bx]))
                if n > 0:
                    touching.append((n, b))
            touching.sort(key=lambda t: -t[0])
            best = touching[0][1] if touching else None
            opaque = True
            if best is not None and solid is not None:
                bx, by, bw, bh = best.box
                up = np.count_nonzero(solid[by : by + bh, bx : bx + bw] & best.mask)
                opaque = up >= SOLID_SHARE * max(best.pixels, 1)
            big = a.label == geometry.raised and a.pixels >= OBJECT_PIXELS * self.params.min_pixels
            apart = big and alike is not None and not alike(a, best) if best is not None else True
            if best is None or apart or not geometry.may_join(a.label, best.label, opaque):
                alone.append(a)
            else:
                _join(best, a)
        return coloured + alone

    @staticmethod
    def _unshare(instances: list[Instance], shape: tuple[int, int]) -> list[Instance]:
        """Take uncoloured pixels that two hulls both claim (the notch where two objects touch) from both."""
        for i, a in enumerate(instances):
            ax, ay, aw, ah = a.box
            for b in instances[i + 1 :]:
                bx, by, bw, bh = b.box
                x0, y0 = max(ax, bx), max(ay, by)
                x1, y1 = min(ax + aw, bx + bw), min(ay + ah, by + bh)
                if x1 <= x0 or y1 <= y0:
                    continue
                sa = a.mask[y0 - ay : y1 - ay, x0 - ax : x1 - ax]
                sb = b.mask[y0 - by : y1 - by, x0 - bx : x1 - bx]
                shared = sa & sb
                if shared.any():
                    sa &= ~shared  # views: this edits the masks in place
                    sb &= ~shared
                    a.pixels = int(np.count_nonzero(a.mask))
                    b.pixels = int(np.count_nonzero(b.mask))
        return [inst for inst in instances if inst.pixels > 0]

    @staticmethod
    def _group_hulls(
        hulls: list[np.ndarray], labels: np.ndarray, gap: int, bare_table=None, free_labels: tuple[int, ...] = (0,)
    ) -> list[np.ndarray]:
        """Join hulls of one colour that are less than `gap` px apart, or bridged by pixels that are neither
        another colour nor the bare table (the labels `free_labels` count as no colour)."""
        if len(hulls) < 2:
            return hulls
        n = len(hulls)
        parent = list(range(n))

        def root(i: int) -> int:
            while parent[i] != i:
                parent[i] = parent[parent[i]]
                i = parent[i]
            return i

        rects = [cv2.boundingRect(h) for h in hulls]
        free_lut = np.zeros(256, dtype=bool)
        free_lut[list(free_labels)] = True
        # hulls less than `gap` apart: one pass, the filled hulls grown by half the gap and their components
        x0 = min(r[0] for r in rects) - gap
        y0 = min(r[1] for r in rects) - gap
        x1 = max(r[0] + r[2] for r in rects) + gap
        y1 = max(r[1] + r[3] for r in rects) + gap
        off0 = np.array([x0, y0], dtype=hulls[0].dtype)
        canvas = np.zeros((y1 - y0, x1 - x0), dtype=np.uint8)
        for hull in hulls:
            cv2.fillConvexPoly(canvas, hull - off0, 1)
        k = gap // 2 + 1
        grown = cv2.dilate(canvas, cv2.getStructuringElement(cv2.MORPH_RECT, (2 * k - 1, 2 * k - 1)))
        _, comp = cv2.connectedComponents(grown, connectivity=8)
        first: dict[int, int] = {}
        for i, hull in enumerate(hulls):
            px, py = (hull[0, 0] - off0).tolist()
            c = int(comp[py, px])
            if c in first:
                parent[root(i)] = root(first[c])
            else:
                first[c] = i
        big = [i for i, h in enumerate(hulls) if bare_table is not None and cv2.contourArea(h) >= BRIDGE_AREA]
        # two large parts with no colour between them and no bare table: one object cut by a highlight
        pairs: list[tuple[int, int]] = []
        if big:
            r = np.asarray(rects, dtype=np.int64)
            lo, hi = r[:, :2], r[:, :2] + r[:, 2:]
            apart = (np.maximum(lo[:, None], lo[None]) - np.minimum(hi[:, None], hi[None])).max(axis=2)
            is_big = np.zeros(n, dtype=bool)
            is_big[big] = True
            # two large parts, or a fragment beside a large part (two gaps at most)
            reach = np.where(is_big[None, :], 4 * gap + 20, 2 * gap)
            ok = is_big[:, None] & (apart <= reach) & ~np.eye(n, dtype=bool)
            ok &= ~(is_big[None, :] & (np.arange(n)[None, :] < np.arange(n)[:, None]))  # each large pair once
            pairs = [(int(i), int(j)) for i, j in np.argwhere(ok)]
        for i, j in pairs:
            if root(i) == root(j):
                continue
            (xi, yi, wi, hi), (xj, yj, wj, hj) = rects[i], rects[j]
            bx0, by0 = min(xi, xj), min(yi, yj)
            bx1, by1 = max(xi + wi, xj + wj), max(yi + hi, yj + hj)
            off = np.array([bx0, by0], dtype=hulls[i].dtype)
            both = np.zeros((by1 - by0, bx1 - bx0), dtype=np.uint8)
            cv2.fillConvexPoly(both, hulls[i] - off, 1)
            cv2.fillConvexPoly(both, hulls[j] - off, 2)
            bridge = np.zeros_like(both)
            cv2.fillConvexPoly(bridge, cv2.convexHull(np.concatenate([hulls[i], hulls[j]])) - off, 1)
            by, bx = np.nonzero(bridge.astype(bool) & (both == 0))
            if by.size == 0:
                parent[root(j)] = root(i)
                continue
            if by.size > 400:
                pick = np.linspace(0, by.size - 1, 400).astype(int)
                by, bx = by[pick], bx[pick]
            free = free_lut[labels[by + by0, bx + bx0]]
            if free.mean() < 0.7:
                continue
            if np.mean(bare_table(by[free] + by0, bx[free] + bx0)) < 0.3:
                parent[root(j)] = root(i)
        members: dict[int, list[np.ndarray]] = {}
        for i, hull in enumerate(hulls):
            members.setdefault(root(i), []).append(hull)
        return [hs[0] if len(hs) == 1 else cv2.convexHull(np.concatenate(hs)) for hs in members.values()]

    def _merge_enclosed(self, instances: list[Instance], shape: tuple[int, int]) -> list[Instance]:
        """Merge every blob enclosed by other colours' hulls into the object covering most of its ring.

        Enclosed by one hull: a highlight or a reflection. Enclosed by several together and much smaller than
        them: the blended colour where a translucent glass overlaps another object. Smallest blobs first.
        """
        if len(instances) < 2:
            return instances
        order = sorted(range(len(instances)), key=lambda i: instances[i].pixels)
        alive = [True] * len(instances)
        ring_kernel = np.ones((5, 5), np.uint8)
        boxes = [inst.box for inst in instances]
        for i in order:
            a = instances[i]
            x, y, w, h = a.box
            x0, y0, x1, y1 = max(x - 2, 0), max(y - 2, 0), min(x + w + 2, shape[1]), min(y + h + 2, shape[0])
            # quick rejection: other objects' boxes must cover most of the ring's box for the hulls to do so
            overlap = 0
            for j, (bx, by, bw, bh) in enumerate(boxes):
                if j != i and alive[j] and instances[j].label != a.label:
                    ow = min(bx + bw, x1) - max(bx, x0)
                    oh = min(by + bh, y1) - max(by, y0)
                    if ow > 0 and oh > 0:
                        overlap += ow * oh
            if overlap < 0.5 * (x1 - x0) * (y1 - y0):
                continue
            own = np.zeros((y1 - y0, x1 - x0), dtype=np.uint8)
            own[y - y0 : y - y0 + h, x - x0 : x - x0 + w] = a.mask
            ring = cv2.dilate(own, ring_kernel).astype(bool) & ~own.astype(bool)
            n_ring = np.count_nonzero(ring)
            if n_ring == 0:
                continue
            union = np.zeros_like(ring)
            best, best_cover = None, 0
            for j in order:
                b = instances[j]
                if j == i or not alive[j] or b.label == a.label or b.pixels <= a.pixels:
                    continue
                bx, by, bw, bh = b.box
                ox0, oy0, ox1, oy1 = max(bx, x0), max(by, y0), min(bx + bw, x1), min(by + bh, y1)
                if ox1 <= ox0 or oy1 <= oy0:
                    continue
                cover = np.zeros_like(ring)
                cover[oy0 - y0 : oy1 - y0, ox0 - x0 : ox1 - x0] = b.hull[oy0 - by : oy1 - by, ox0 - bx : ox1 - bx]
                cover &= ring
                union |= cover
                n = np.count_nonzero(cover)
                if n > best_cover:
                    best, best_cover = j, n
            if best is None:
                continue
            need = self.params.enclosed_fraction * n_ring
            alone = best_cover >= need  # inside one object: a highlight or a reflection on it
            # inside several: a blend seen through a glass, small beside them (a real object wedged in a
            # cluster is as large as its neighbours)
            blend = np.count_nonzero(union) >= need and a.pixels <= self.params.blend_fraction * instances[best].pixels
            if not (alone or blend):
                continue
            b = instances[best]
            _join(b, a)
            boxes[best] = b.box
            alive[i] = False
        return [inst for inst, ok in zip(instances, alive, strict=True) if ok]


def _join(b: Instance, a: Instance) -> None:
    """Merge instance `a` into `b` (in place): masks and hulls united on the union of their boxes."""
    x, y, w, h = a.box
    bx, by, bw, bh = b.box
    nx0, ny0 = min(x, bx), min(y, by)
    nx1, ny1 = max(x + w, bx + bw), max(y + h, by + bh)
    mask = np.zeros((ny1 - ny0, nx1 - nx0), dtype=bool)
    hull = np.zeros_like(mask)
    mask[by - ny0 : by - ny0 + bh, bx - nx0 : bx - nx0 + bw] = b.mask
    hull[by - ny0 : by - ny0 + bh, bx - nx0 : bx - nx0 + bw] = b.hull
    mask[y - ny0 : y - ny0 + h, x - nx0 : x - nx0 + w] |= a.mask
    hull[y - ny0 : y - ny0 + h, x - nx0 : x - nx0 + w] |= a.hull
    b.box, b.mask, b.hull = (nx0, ny0, nx1 - nx0, ny1 - ny0), mask, hull
    b.pixels = int(np.count_nonzero(mask))


def _main_pieces(mask: np.ndarray, min_pixels: int, share: float = 0.15) -> np.ndarray:
    """The pieces of a hull's mask that belong to its object: the largest piece (cells at most one apart) and those
    at least `share` of its size. Specks of the colour on a neighbouring object (a shaded side taken for black),
    joined to the hull by the closing, are left out."""
    m8 = mask.view(np.uint8)
    n, lab = cv2.connectedComponents(cv2.dilate(m8, np.ones((3, 3), np.uint8)), connectivity=8)  # 1-cell gaps
    if n <= 2:
        return mask
    sizes = np.bincount(lab[mask], minlength=n)[1:]
    keep = sizes >= max(share * sizes.max(), min_pixels)
    if keep.all():
        return mask
    return mask & np.concatenate([[False], keep])[lab]
