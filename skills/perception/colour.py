"""Colour models: per-colour, per-channel ranges in RGB, HSV and HLS, learnt from a couple of labelled images.

A colour is described, as in the paper, by a [lo, hi] range per channel in each of three colour spaces (OpenCV
8-bit scales: RGB 0-255; HSV and HLS with hue 0-179, which wraps around). Training takes robust percentiles of
the labelled pixels, widens them by a margin, and then picks the subset of spaces (AND-ed together) that best
separates the colour from the other colours and from the background pixels (F1 score, leave-one-image-out).
Ranges may be learnt under a white-balance reference: the table's colour in the training images; an image is
then scaled per channel so that its own table looks that colour before the ranges apply.

For speed a model is compiled once into a lookup table over quantised RGB (`lut_bits` bits per channel): one
indexing pass gives the colour label of every pixel (the white-balance gains fold into the same pass). Where the
ranges of two colours overlap, a cell goes to the colour whose training pixels it is likelier to belong to
(Mahalanobis distance in RGB).
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

SPACES = ("rgb", "hsv", "hls")
HUE_PERIOD = 180  # OpenCV 8-bit hue
_CONVERT = {"hsv": cv2.COLOR_RGB2HSV, "hls": cv2.COLOR_RGB2HLS}
MAX_PAD = 40.0  # widest margin added to a learnt range (levels)


def _grey_probes() -> np.ndarray:
    """Near-grey RGB pixels (chroma <= 12): no saturated colour may claim them (their hue is noise)."""
    v = np.arange(8, 256, 8)
    off = np.array([-6, 0, 6])
    d = np.stack(np.meshgrid(off, off, off, indexing="ij"), -1).reshape(-1, 3)
    return np.clip(v[:, None, None] + d[None, :, :], 0, 255).reshape(-1, 3).astype(np.uint8)


GREY_PROBES = _grey_probes()


class ColourError(ValueError):
    """Bad training data or a bad colour model (the message says what to change)."""


def convert(pixels: np.ndarray, space: str) -> np.ndarray:
    """RGB uint8 pixels (..., 3) converted to `space` (same shape, uint8)."""
    if space == "rgb":
        return pixels
    if space not in _CONVERT:
        raise ColourError(f"unknown colour space {space!r}; use one of {', '.join(SPACES)}")
    flat = np.ascontiguousarray(pixels.reshape(-1, 1, 3))
    return cv2.cvtColor(flat, _CONVERT[space]).reshape(pixels.shape)


def in_ranges(values: np.ndarray, ranges: np.ndarray, space: str) -> np.ndarray:
    """Boolean (N,) of the (N,3) `values` lying inside the (3,2) inclusive ranges; hue lo > hi wraps."""
    out = np.ones(values.shape[0], dtype=bool)
    for c in range(3):
        lo, hi = int(ranges[c, 0]), int(ranges[c, 1])
        x = values[:, c]
        if space != "rgb" and c == 0 and lo > hi:
            out &= (x >= lo) | (x <= hi)
        else:
            out &= (x >= lo) & (x <= hi)
    return out


def _range_distance(values: np.ndarray, ranges: np.ndarray, space: str) -> np.ndarray:
    """Max over channels of |x - centre| / half-width (<= 1 inside the ranges); hue measured around the circle."""
    dist = np.zeros(values.shape[0])
    for c in range(3):
        lo, hi = float(ranges[c, 0]), float(ranges[c, 1])
        x = values[:, c].astype(float)
        if space != "rgb" and c == 0:
            width = (hi - lo) % HUE_PERIOD
            centre = (lo + width / 2.0) % HUE_PERIOD
            diff = np.abs((x - centre + HUE_PERIOD / 2) % HUE_PERIOD - HUE_PERIOD / 2)
        else:
            width = hi - lo
            diff = np.abs(x - (lo + hi) / 2.0)
        dist = np.maximum(dist, diff / max(width / 2.0, 0.5))
    return dist


@dataclass
class ColourRanges:
    """One colour: its ranges in every space, the spaces that are AND-ed, and a display colour."""

    name: str
    spaces: tuple[str, ...]
    ranges: dict[str, np.ndarray]  # space -> (3, 2) int [lo, hi] per channel
    display_rgb: tuple[int, int, int] = (255, 255, 255)
    mode: str = ""  # a second entry of the same colour, e.g. "glass" for translucent red: key "red/glass"
    mean_rgb: np.ndarray | None = None  # (3,) mean and (3, 3) covariance of the training pixels (RGB), used
    cov_rgb: np.ndarray | None = None  # to give a pixel that two colours' ranges claim to the likelier one

    @property
    def key(self) -> str:
        """Unique key of the entry: the colour name, or `name/mode`."""
        return f"{self.name}/{self.mode}" if self.mode else self.name

    def contains(self, rgb: np.ndarray, converted: Mapping[str, np.ndarray] | None = None) -> np.ndarray:
        """Boolean (N,) of the (N,3) RGB pixels inside the ranges of every selected space (exact, no LUT).

        `converted` may hold the same pixels already converted to the spaces (to convert once for many colours).
        """
        out = np.ones(rgb.shape[0], dtype=bool)
        for space in self.spaces:
            values = converted[space] if converted is not None else convert(rgb, space)
            out &= in_ranges(values, self.ranges[space], space)
        return out

    def distance(self, rgb: np.ndarray) -> np.ndarray:
        """How far the (N,3) RGB pixels lie from this colour: the Mahalanobis distance to its training pixels
        when known, else the distance to the range centres in half-widths."""
        if self.mean_rgb is not None and self.cov_rgb is not None:
            inv = np.linalg.inv(np.asarray(self.cov_rgb, float) + np.eye(3) * 4.0)
            diff = rgb.astype(float) - np.asarray(self.mean_rgb, float)[None, :]
            return np.sqrt(np.einsum("ni,ij,nj->n", diff, inv, diff))
        dist = np.zeros(rgb.shape[0])
        for space in self.spaces:
            dist = np.maximum(dist, _range_distance(convert(rgb, space), self.ranges[space], space))
        return dist


@dataclass
class ColourModel:
    """A set of colour entries and their compiled lookup table.

    Labels are per colour name: 0 is "no colour", i + 1 is `colour_names[i]` (the entries of one name, e.g.
    `red` and `red/glass`, share a label). `reference_rgb`, when set, is the table colour the ranges were learnt
    under: an image is first scaled per channel so that its table looks that colour again (white balance).
    """

    colours: list[ColourRanges]
    lut_bits: int = 6
    reference_rgb: tuple[float, float, float] | None = None
    _lut: np.ndarray | None = field(default=None, init=False, repr=False, compare=False)
    _channel_luts: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not 4 <= self.lut_bits <= 8:
            raise ColourError(f"lut_bits must be 4..8, got {self.lut_bits}")
        if len(self.colours) > 254:
            raise ColourError("at most 254 colours in one model")
        keys = [c.key for c in self.colours]
        if len(set(keys)) != len(keys):
            raise ColourError(f"colour entries must be unique (name or name/mode), got {keys}")

    @property
    def colour_names(self) -> list[str]:
        """The distinct colour names, in label order (label i + 1 is colour_names[i])."""
        return list(dict.fromkeys(c.name for c in self.colours))

    @property
    def see_through_names(self) -> list[str]:
        """The colour names all of whose entries are see-through (mode `glass`, e.g. `clear`): objects of these
        colours show what lies behind them and give almost no depth."""
        return [n for n in self.colour_names if all(c.mode == "glass" for c in self.colours if c.name == n)]

    @property
    def keys(self) -> list[str]:
        """The unique key of each entry (`name` or `name/mode`)."""
        return [c.key for c in self.colours]

    def lut(self) -> np.ndarray:
        """The flat uint8 lookup table over quantised RGB (computed once per model)."""
        if self._lut is None:
            self._lut = self._compile()
        return self._lut

    def _compile(self) -> np.ndarray:
        b = self.lut_bits
        shift = 8 - b
        q = np.arange(1 << b, dtype=np.int32)
        centre = ((q << shift) + ((1 << shift) >> 1)).astype(np.uint8)
        r, g, bl = np.meshgrid(centre, centre, centre, indexing="ij")
        cells = np.stack([r.ravel(), g.ravel(), bl.ravel()], axis=1)
        return self._nearest_label(cells)

    def _nearest_label(self, flat: np.ndarray) -> np.ndarray:
        """Label per pixel: the colour whose ranges hold it; where several names do, the nearest one."""
        names = self.colour_names
        conv = {sp: convert(flat, sp) for sp in SPACES}
        inside = [colour.contains(flat, conv) for colour in self.colours]
        name_idx = [names.index(c.name) for c in self.colours]
        claims = np.zeros((len(names), flat.shape[0]), dtype=bool)
        for i, m in zip(name_idx, inside, strict=True):
            claims[i] |= m
        n_claims = claims.sum(axis=0)
        labels = np.zeros(flat.shape[0], dtype=np.uint8)
        single = n_claims == 1
        labels[single] = np.argmax(claims[:, single], axis=0) + 1
        contested = np.flatnonzero(n_claims > 1)
        if contested.size:
            sub = flat[contested]
            best = np.full(contested.size, np.inf)
            for colour, i, m in zip(self.colours, name_idx, inside, strict=True):
                mine = m[contested]
                if not mine.any():
                    continue
                dist = np.full(contested.size, np.inf)
                dist[mine] = colour.distance(sub[mine])
                better = dist < best
                labels[contested[better]] = i + 1
                best[better] = dist[better]
        return labels

    def gains(self, table_rgb: np.ndarray | None) -> np.ndarray | None:
        """Per-channel gains that bring the observed table colour back to the reference (None: no correction)."""
        if self.reference_rgb is None or table_rgb is None:
            return None
        observed = np.maximum(np.asarray(table_rgb, dtype=float), 1.0)
        return np.clip(np.asarray(self.reference_rgb, dtype=float) / observed, 0.5, 2.0)

    def _index_luts(self, gains: np.ndarray | None) -> np.ndarray:
        """(1, 256, 3) int32 table: per channel, gain, clip, quantise and shift into the LUT index position."""
        key = None if gains is None else tuple(np.round(gains, 3))
        tab = self._channel_luts.get(key)
        if tab is None:
            b, shift = self.lut_bits, 8 - self.lut_bits
            v = np.arange(256, dtype=float)
            g = np.ones(3) if gains is None else np.asarray(key, dtype=float)
            cols = [(np.clip(np.round(v * g[c]), 0, 255).astype(np.int32) >> shift) << (b * (2 - c)) for c in range(3)]
            tab = np.stack(cols, axis=1).reshape(1, 256, 3)
            if len(self._channel_luts) > 64:
                self._channel_luts.clear()
            self._channel_luts[key] = tab
        return tab

    def label_image(self, rgb: np.ndarray, gains: np.ndarray | None = None) -> np.ndarray:
        """Colour label (uint8, 0 = none) of every pixel of an HxWx3 RGB image, through the lookup table.

        `gains` (from `gains()`) scales the channels first, folded into the same pass.
        """
        rgb = np.ascontiguousarray(rgb)
        idx = cv2.LUT(rgb, self._index_luts(gains)).reshape(-1, 3)
        flat = idx[:, 0] + idx[:, 1] + idx[:, 2]
        return np.take(self.lut(), flat).reshape(rgb.shape[:2])

    def label_exact(self, rgb: np.ndarray, gains: np.ndarray | None = None) -> np.ndarray:
        """The same labels computed from the ranges directly (slow; for checks and training reports)."""
        flat = rgb.reshape(-1, 3)
        if gains is not None:
            flat = np.clip(np.round(flat * np.asarray(gains)[None, :]), 0, 255).astype(np.uint8)
        return self._nearest_label(flat).reshape(rgb.shape[:-1])


# --- training ---------------------------------------------------------------------------------------------------


@dataclass
class ColourSample:
    """One labelled training image: RGB, a boolean mask per colour, optionally the background to reject.

    `background` None means: every pixel that no colour mask claims. `table` marks table-top pixels; when every
    sample has one, the model learns white-balance-normalised ranges (see `ColourModel.reference_rgb`).
    `source` names the files in messages.
    """

    rgb: np.ndarray
    masks: Mapping[str, np.ndarray]
    background: np.ndarray | None = None
    table: np.ndarray | None = None  # pixels of the table top: the white-balance reference
    source: str = "sample"

    def validate(self) -> None:
        """Raise ColourError when the image or a mask has the wrong type or shape."""
        if not (isinstance(self.rgb, np.ndarray) and self.rgb.ndim == 3 and self.rgb.shape[2] == 3):
            raise ColourError(f"{self.source}: the image must be HxWx3 RGB, got shape {np.shape(self.rgb)}")
        if self.rgb.dtype != np.uint8:
            raise ColourError(f"{self.source}: the image must be uint8, got {self.rgb.dtype}")
        if not self.masks:
            raise ColourError(f"{self.source}: no colour masks given")
        for name, mask in list(self.masks.items()) + [("background", self.background), ("table", self.table)]:
            if mask is None:
                continue
            if np.shape(mask) != self.rgb.shape[:2]:
                raise ColourError(
                    f"{self.source}: mask {name!r} has shape {np.shape(mask)}, the image {self.rgb.shape[:2]}"
                )


def _erode(mask: np.ndarray, px: int) -> np.ndarray:
    if px <= 0:
        return mask.astype(bool)
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * px + 1, 2 * px + 1))
    return cv2.erode(mask.astype(np.uint8), kernel).astype(bool)


def _robust_ranges(values: np.ndarray, space: str, pct: float, margin: float) -> np.ndarray:
    """[lo, hi] per channel: the pct / 100-pct percentiles widened by margin x width (at least 3 levels)."""
    out = np.zeros((3, 2), dtype=np.int32)
    for c in range(3):
        x = values[:, c].astype(float)
        hue = space != "rgb" and c == 0
        if hue:
            ang = x * (2 * np.pi / HUE_PERIOD)
            mean = (np.arctan2(np.sin(ang).mean(), np.cos(ang).mean()) * HUE_PERIOD / (2 * np.pi)) % HUE_PERIOD
            x = (x - mean + HUE_PERIOD / 2) % HUE_PERIOD
        lo, hi = np.percentile(x, [pct, 100.0 - pct])
        pad = min(max(3.0, margin * (hi - lo)), MAX_PAD)
        lo, hi = np.floor(lo - pad), np.ceil(hi + pad)
        if hue:
            if hi - lo >= HUE_PERIOD - 1:
                out[c] = (0, HUE_PERIOD - 1)
            else:
                out[c] = (
                    int((lo + mean - HUE_PERIOD / 2) % HUE_PERIOD),
                    int((hi + mean - HUE_PERIOD / 2) % HUE_PERIOD),
                )
        else:
            out[c] = (max(0, int(lo)), min(255, int(hi)))
    return out


def _split_key(key: str) -> tuple[str, str]:
    name, _, mode = str(key).partition("/")
    if not name:
        raise ColourError(f"bad colour label {key!r}: use 'colour' or 'colour/mode' (e.g. 'red/glass')")
    return name, mode


def _f1(hit: np.ndarray, mine: np.ndarray, w: np.ndarray) -> float:
    tp = w[hit & mine].sum()
    fp = w[hit & ~mine].sum()
    fn = w[~hit & mine].sum()
    return float(2 * tp / max(2 * tp + fp + fn, 1e-9))


def train_colour_model(
    samples: Iterable[ColourSample],
    *,
    percentiles: Sequence[float] = (0.5, 1.0, 2.0),
    margins: Sequence[float] = (0.1, 0.25, 0.5, 1.0),
    erode_px: int = 1,
    max_pixels: int = 3000,
    lut_bits: int = 6,
    seed: int = 0,
) -> ColourModel:
    """Learn a colour model from labelled images (rendered scenes with ground-truth masks, or PNG files).

    Mask keys are colour names, or `colour/mode` to give one colour several entries (e.g. `red` for opaque
    plastic and `red/glass` for a translucent red glass, whose pixels blend with what lies behind); detections
    report the colour name. Per entry, every (percentile, margin) pair gives ranges in each space, and every
    non-empty subset of spaces is scored by F1 against the other entries' and the background pixels, in their
    real proportions. With two or more images holding the entry the score is leave-one-image-out (ranges from
    the other images, F1 on the held-out one), so the margins that survive a change of lighting win. Ties go to
    fewer spaces, then to the wider margin (at most MAX_PAD levels). Ranges that accept near-grey pixels are
    avoided where any candidate does not (a grey's hue is noise). Masks are eroded by `erode_px` so that mixed
    boundary pixels train nothing; the background excludes a 2-pixel band around every mask.
    """
    samples = list(samples)
    if not samples:
        raise ColourError("no training samples given")
    for sample in samples:
        sample.validate()
    with_table = [s.table is not None and np.count_nonzero(s.table) >= 50 for s in samples]
    if any(with_table) and not all(with_table):
        missing = [s.source for s, ok in zip(samples, with_table, strict=True) if not ok]
        raise ColourError(f"give a table mask (>= 50 pixels) for every sample or for none; missing: {missing}")
    reference = None
    images = [s.rgb for s in samples]
    if all(with_table):
        medians = np.array([np.median(s.rgb[np.asarray(s.table, bool)], axis=0) for s in samples])
        reference = tuple(float(v) for v in np.median(medians, axis=0))
        probe = ColourModel([], lut_bits=lut_bits, reference_rgb=reference)
        images = [
            np.clip(np.round(s.rgb * probe.gains(m)[None, None, :]), 0, 255).astype(np.uint8)
            for s, m in zip(samples, medians, strict=True)
        ]
    rng = np.random.default_rng(seed)
    keys: list[str] = []
    per_sample: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []  # pixels, owner index (-1 bg), weight
    for sample, rgb in zip(samples, images, strict=True):
        union = np.zeros(sample.rgb.shape[:2], dtype=bool)
        px_list, own_list, w_list = [], [], []

        def add(px: np.ndarray, owner: int, cap: int, px_list=px_list, own_list=own_list, w_list=w_list) -> None:
            take = min(len(px), cap)
            if take == 0:
                return
            idx = rng.choice(len(px), size=take, replace=False) if take < len(px) else np.arange(len(px))
            px_list.append(px[idx])
            own_list.append(np.full(take, owner))
            w_list.append(np.full(take, len(px) / take))

        for key, mask in sample.masks.items():
            _split_key(key)
            m = np.asarray(mask, dtype=bool)
            union |= m
            if str(key) not in keys:
                keys.append(str(key))
            add(rgb[_erode(m, erode_px)], keys.index(str(key)), max_pixels)
        bg = np.asarray(sample.background, dtype=bool) if sample.background is not None else ~union
        bg &= ~cv2.dilate(union.astype(np.uint8), np.ones((5, 5), np.uint8)).astype(bool)
        add(rgb[bg], -1, 4 * max_pixels)
        per_sample.append(tuple(np.concatenate(x) for x in (px_list, own_list, w_list)))
    for ki, key in enumerate(keys):
        if not any(np.count_nonzero(own == ki) >= 20 for _, own, _ in per_sample):
            raise ColourError(f"colour {key!r} has fewer than 20 labelled pixels (after erosion) in every image")
    conv = [{sp: convert(px, sp) for sp in SPACES} for px, _, _ in per_sample]
    grey = {sp: convert(GREY_PROBES, sp) for sp in SPACES}

    colours = []
    for ki, key in enumerate(keys):
        holders = [i for i, (_, own, _) in enumerate(per_sample) if np.count_nonzero(own == ki) >= 20]
        folds = [(i, [j for j in holders if j != i]) for i in holders] if len(holders) >= 2 else [(holders[0], holders)]
        scores: dict[tuple, list[float]] = {}
        grey_hits: dict[tuple, float] = {}
        for test, train in folds:
            own = {sp: np.concatenate([conv[j][sp][per_sample[j][1] == ki] for j in train]) for sp in SPACES}
            _, owner, w = per_sample[test]
            mine = owner == ki
            for pct, margin in itertools.product(percentiles, margins):
                rng_sp = {sp: _robust_ranges(own[sp], sp, pct, margin) for sp in SPACES}
                inside = {sp: in_ranges(conv[test][sp], rng_sp[sp], sp) for sp in SPACES}
                grey_in = {sp: in_ranges(grey[sp], rng_sp[sp], sp) for sp in SPACES}
                for k in (1, 2, 3):
                    for subset in itertools.combinations(SPACES, k):
                        hit = np.logical_and.reduce([inside[sp] for sp in subset])
                        greys = np.logical_and.reduce([grey_in[sp] for sp in subset]).mean()
                        cand = (pct, margin, subset)
                        scores.setdefault(cand, []).append(_f1(hit, mine, w))
                        grey_hits[cand] = max(grey_hits.get(cand, 0.0), float(greys))
        # a colour that claims greys fails on any grey surface under another light: avoid that when possible
        pool = {k: v for k, v in scores.items() if grey_hits[k] <= 0.005} or scores
        (pct, margin, subset), _ = max(
            pool.items(), key=lambda kv: (round(float(np.mean(kv[1])), 3), -len(kv[0][2]), kv[0][1])
        )
        own_all = {sp: np.concatenate([conv[j][sp][per_sample[j][1] == ki] for j in holders]) for sp in SPACES}
        ranges = {sp: _robust_ranges(own_all[sp], sp, pct, margin) for sp in SPACES}
        rgb_all = np.concatenate([per_sample[j][0][per_sample[j][1] == ki] for j in holders]).astype(float)
        med = np.median(rgb_all, axis=0).round().astype(int)
        name, mode = _split_key(key)
        colours.append(
            ColourRanges(
                name,
                tuple(subset),
                ranges,
                (int(med[0]), int(med[1]), int(med[2])),
                mode,
                mean_rgb=rgb_all.mean(axis=0).round(2),
                cov_rgb=np.cov(rgb_all.T).round(2),
            )
        )
    return ColourModel(colours, lut_bits=lut_bits, reference_rgb=reference)


def colour_report(
    model: ColourModel, samples: Iterable[ColourSample], gains: Sequence[np.ndarray | None] | None = None
) -> dict[str, dict[str, float]]:
    """Per colour name: recall of its labelled pixels and the share of its detections that belong to it.

    Masks `name/mode` count for `name`. `gains` (one per sample) applies white balance as detection would.
    """
    samples = list(samples)
    names = model.colour_names
    stats = {n: {"tp": 0, "fp": 0, "fn": 0} for n in names}
    for i, sample in enumerate(samples):
        labels = model.label_image(sample.rgb, None if gains is None else gains[i])
        for li, name in enumerate(names):
            mask = np.zeros(labels.shape, dtype=bool)
            for key, m in sample.masks.items():
                if _split_key(key)[0] == name:
                    mask |= np.asarray(m, dtype=bool)
            hit = labels == li + 1
            stats[name]["tp"] += int((hit & mask).sum())
            stats[name]["fp"] += int((hit & ~mask).sum())
            stats[name]["fn"] += int((~hit & mask).sum())
    return {
        name: {
            "recall": s["tp"] / max(s["tp"] + s["fn"], 1),
            "precision": s["tp"] / max(s["tp"] + s["fp"], 1),
        }
        for name, s in stats.items()
    }


# --- user images ------------------------------------------------------------------------------------------------


def _read_png(path: Path, what: str) -> np.ndarray:
    if not path.is_file():
        raise ColourError(f"{path}: {what} not found")
    img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if img is None:
        raise ColourError(f"{path}: cannot read this {what} (is it a PNG or JPEG image?)")
    return img


def load_sample(
    image: str | Path,
    masks: Mapping[str, str | Path],
    background: str | Path | None = None,
    table: str | Path | None = None,
) -> ColourSample:
    """A training sample from an image file and one mask file per colour (non-zero = the colour)."""
    image = Path(image)
    img = _read_png(image, "image")
    if img.ndim == 2:
        raise ColourError(f"{image}: the image is grey-scale; a colour image is needed")
    rgb = cv2.cvtColor(img[:, :, :3], cv2.COLOR_BGR2RGB)

    def read_mask(path: str | Path, name: str) -> np.ndarray:
        m = _read_png(Path(path), f"mask of {name!r}")
        m = m if m.ndim == 2 else m[:, :, :3].max(axis=2)
        if m.shape != rgb.shape[:2]:
            raise ColourError(
                f"{path}: mask is {m.shape[1]}x{m.shape[0]}, image {image} is {rgb.shape[1]}x{rgb.shape[0]}"
            )
        return m > 0

    mask_arrays = {name: read_mask(p, name) for name, p in masks.items()}
    bg = read_mask(background, "background") if background is not None else None
    tab = read_mask(table, "table") if table is not None else None
    return ColourSample(rgb, mask_arrays, bg, tab, source=str(image))


def samples_from_directory(directory: str | Path) -> list[ColourSample]:
    """Training samples from a folder: `<stem>.png` images with masks `<stem>.<colour>.png`.

    An optional `<stem>.background.png` marks the background pixels to reject (default: all unlabelled pixels),
    and `<stem>.table.png` the table top (the white-balance reference; give it for all images or none). A mask
    for a second entry of a colour is `<stem>.<colour>~<mode>.png` (e.g. `red~glass`, the entry `red/glass`).
    """
    directory = Path(directory)
    if not directory.is_dir():
        raise ColourError(f"{directory}: not a directory")
    files = sorted(directory.glob("*.png"))
    images = [f for f in files if "." not in f.stem]
    if not images:
        raise ColourError(f"{directory}: no images named <stem>.png (masks are <stem>.<colour>.png)")
    samples = []
    for img in images:
        masks = {f.stem.split(".", 1)[1].replace("~", "/"): f for f in files if f.stem.startswith(img.stem + ".")}
        bg = masks.pop("background", None)
        table = masks.pop("table", None)
        if not masks:
            raise ColourError(f"{img}: no masks {img.stem}.<colour>.png beside it")
        samples.append(load_sample(img, masks, bg, table))
    return samples
