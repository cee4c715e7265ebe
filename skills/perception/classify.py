"""Classification into glass, dish, bowl and cutlery with the paper's decision structure, and grasp angles.

1. Transparency (the Pumas rule, team Justina's 2018 `cubes_segmentation_node.cpp`: a contour of glass area
   with at most 200 depth points is a glass): a glass-sized object with few valid depth pixels is a glass.
   Used only when the training glasses were separable from everything else on this feature.
2. Point split (depth-normalised point count, `point_area`): small -> {cutlery, glass}, large -> {dish, bowl}.
3. Cutlery against glass: cutlery is low AND elongated (small height, small XY ratio), glass otherwise.
4. Dish against bowl: the height alone (a dish is flat, a bowl deep).
5. The area range of the chosen class: outside it, the confidence is halved. Except that an object the split
   calls a dish or bowl that is outside its area range, but nearer (in log area) the cutlery range than the dish
   and bowl ranges, flat and elongated, is cutlery (seen nearer than in training, cutlery keeps all its depth
   points and crosses the split); and the other way round, an object the split calls small and step 3 a glass,
   that is outside the glass range, nearer the dish range than the glass and cutlery ranges, and as flat as a
   dish, is a dish (a dish that lost most of its depth points, as on a specular or wet top, crosses the split).
   In both cases the split disagreed, so the confidence is at most half.

Every threshold is learnt from labelled features: the midpoint of the gap between the two groups when they
separate (geometric midpoint for areas), else the cut with the fewest balanced errors. The confidence of a
decision is 0.5 at its threshold and 1 at the median of the group it chose; a class's confidence is that of
its weakest decision on the path.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from skills.perception.geometry import ObjectFeatures
from skills.perception.objects import CLASSES


class ThresholdError(ValueError):
    """Training features that cannot give thresholds (the message says what is missing)."""


@dataclass(frozen=True)
class Split:
    """A learnt cut on one feature: values below `threshold` go to the low group, others to the high group.

    `low` and `high` are the groups' medians in the training data (they scale the confidence); `errors` is how
    many training samples the cut got wrong.
    """

    threshold: float
    low: float
    high: float
    errors: int = 0

    def is_low(self, x: float) -> bool:
        return x < self.threshold

    def confidence(self, x: float) -> float:
        """0.5 at the threshold, rising to 1 at the median of the side `x` falls on."""
        ref = self.low if x < self.threshold else self.high
        span = abs(ref - self.threshold)
        if span <= 0:
            return 1.0
        return 0.5 + 0.5 * min(1.0, abs(x - self.threshold) / span)


def learn_split(low_values: Iterable[float], high_values: Iterable[float], log: bool = False) -> Split:
    """The cut that best separates two groups of a 1D feature (the low group is expected below)."""
    lo = np.sort(np.asarray(list(low_values), dtype=float))
    hi = np.sort(np.asarray(list(high_values), dtype=float))
    if lo.size == 0 or hi.size == 0:
        raise ThresholdError("both groups need at least one sample")
    f = (lambda a: np.log(np.maximum(a, 1e-12))) if log else (lambda a: a)
    inv = np.exp if log else (lambda a: a)
    a, b = f(lo), f(hi)
    if a[-1] < b[0]:
        t = (a[-1] + b[0]) / 2
        errors = 0
    else:
        cands = np.unique(np.concatenate([a, b]))
        mids = (cands[:-1] + cands[1:]) / 2 if cands.size > 1 else cands
        err = np.array([(a >= m).mean() + (b < m).mean() for m in mids])
        best = np.flatnonzero(err == err.min())
        t = float(np.median(mids[best]))
        errors = int((a >= t).sum() + (b < t).sum())
    return Split(float(inv(t)), float(np.median(lo)), float(np.median(hi)), errors)


@dataclass
class Thresholds:
    """The learnt decision thresholds (saved in the model YAML under `thresholds`)."""

    area: dict[str, tuple[float, float]]  # m^2, per class
    point_area: Split  # {cutlery, glass} below, {dish, bowl} above (m^2)
    cutlery_height: Split  # cutlery below, glass above (m)
    cutlery_ratio: Split  # cutlery below, glass above (minor/major XY extent)
    dish_height: Split  # dish below, bowl above (m)
    glass_depth_fraction: Split | None = None  # transparent glass below; None when not separable in training
    glass_radius: float | None = None  # m: median radius of the training glasses measured from their outline
    glass_radii: dict[str, float] = field(default_factory=dict)  # the same per colour (a cup and a glass differ)

    def radius_of(self, colour: str) -> float | None:
        """The radius a see-through glass of `colour` is placed by when its foot is hidden."""
        return self.glass_radii.get(colour, self.glass_radius)

    def area_bounds(self, slack: float = 2.0) -> tuple[float, float]:
        """Metric areas outside these cannot be any object (a speck, or a coloured wall)."""
        lo = min(v[0] for v in self.area.values()) / slack
        hi = max(v[1] for v in self.area.values()) * slack
        return lo, hi

    def in_area(self, object_class: str, area: float) -> bool:
        lo, hi = self.area[object_class]
        return lo <= area <= hi

    def area_gap(self, object_class: str, area: float) -> float:
        """How far `area` lies outside the class's area range, as a log ratio (0 inside)."""
        lo, hi = self.area[object_class]
        return max(math.log(lo / area), math.log(area / hi), 0.0) if area > 0 else math.inf


def learn_thresholds(
    features_with_labels: Iterable[tuple[ObjectFeatures, str]],
    area_margin: float = 0.25,
    fallback: Thresholds | None = None,
) -> Thresholds:
    """Learn every threshold from (features, true class) pairs of training scenes.

    Needs at least one object of every class, or a `fallback` (another model's thresholds) for the classes the
    scenes do not have (a table without a glass): their area ranges, and the cuts that need them, come from it.
    Glass rows also teach the transparency rule, which is kept only if the training glasses' depth fractions all
    lie below every other object's, and the glass radius (of those measured from their outline).
    """
    by_class: dict[str, list[ObjectFeatures]] = {c: [] for c in CLASSES}
    for feat, label in features_with_labels:
        if label not in by_class:
            raise ThresholdError(f"unknown class {label!r}; the classes are {', '.join(CLASSES)}")
        by_class[label].append(feat)
    missing = [c for c, v in by_class.items() if not v]
    if missing and fallback is None:
        raise ThresholdError(f"no training objects of class {', '.join(missing)}: render scenes that contain them")

    def vals(classes, attr):
        return [getattr(f, attr) for c in classes for f in by_class[c]]

    def split(low: list[str], high: list[str], attr: str, borrowed: Split | None, log: bool = False) -> Split:
        lo_v, hi_v = vals(low, attr), vals(high, attr)
        if (not lo_v or not hi_v) and borrowed is not None:
            return borrowed
        return learn_split(lo_v, hi_v, log=log)

    fb = fallback
    area = {}
    for c, feats in by_class.items():
        if not feats:
            area[c] = fb.area[c]
            continue
        a = np.array([f.metric_area for f in feats])
        lo, hi = np.percentile(a, [1, 99]) if a.size >= 10 else (a.min(), a.max())
        area[c] = (float(lo * (1 - area_margin)), float(hi * (1 + area_margin)))
    point_area = split(["cutlery", "glass"], ["dish", "bowl"], "point_area", fb and fb.point_area, log=True)
    cut_h = split(["cutlery"], ["glass"], "height", fb and fb.cutlery_height)
    cut_r = split(["cutlery"], ["glass"], "xy_ratio", fb and fb.cutlery_ratio)
    dish_h = split(["dish"], ["bowl"], "height", fb and fb.dish_height)
    # the radius their widest rows show at the range their foot gives (the same measure that places a glass whose
    # foot is hidden), else half their width
    measured = [(f.colour, f.rim_radius or f.size[0] / 2) for f in by_class["glass"] if f.from_silhouette]
    glass_radius = float(np.median([r for _, r in measured])) if measured else (fb.glass_radius if fb else None)
    glass_radii = {c: float(np.median([r for cc, r in measured if cc == c])) for c in sorted({c for c, _ in measured})}
    glass_fraction = fb.glass_depth_fraction if fb is not None and not by_class["glass"] else None
    gf = vals(["glass"], "depth_fraction")
    other = vals(["dish", "bowl", "cutlery"], "depth_fraction")
    if gf and other and max(gf) < min(other):
        glass_fraction = learn_split(gf, other)
    for name, sp in (("point split", point_area), ("dish/bowl height", dish_h)):
        if sp.low >= sp.high:
            raise ThresholdError(f"{name}: the training features do not separate the classes (medians reversed)")
    return Thresholds(area, point_area, cut_h, cut_r, dish_h, glass_fraction, glass_radius, glass_radii)


def classify(f: ObjectFeatures, th: Thresholds) -> tuple[str, float]:
    """(class, confidence in [0, 1]) of one object."""
    if (
        th.glass_depth_fraction is not None
        and th.glass_depth_fraction.is_low(f.depth_fraction)
        and th.in_area("glass", f.metric_area)
    ):
        return "glass", th.glass_depth_fraction.confidence(f.depth_fraction)
    c_split = th.point_area.confidence(f.point_area)
    if th.point_area.is_low(f.point_area):
        low_h, low_r = th.cutlery_height.is_low(f.height), th.cutlery_ratio.is_low(f.xy_ratio)
        c_h, c_r = th.cutlery_height.confidence(f.height), th.cutlery_ratio.confidence(f.xy_ratio)
        if low_h and low_r:
            label, c_sub = "cutlery", min(c_h, c_r)
        else:
            label = "glass"
            c_sub = max(c if not low else 0.0 for c, low in ((c_h, low_h), (c_r, low_r)))
            if (
                not th.in_area("glass", f.metric_area)
                and th.area_gap("dish", f.metric_area)
                < min(th.area_gap(c, f.metric_area) for c in ("glass", "cutlery"))
                and th.dish_height.is_low(f.height)
            ):
                # dish-sized and flat: a dish that lost most of its depth (a specular or wet top), not a glass; the
                # split disagreed, so half the confidence
                label = "dish"
                c_split = 1.0
                c_sub = 0.5 * th.dish_height.confidence(f.height)
    else:
        label = "dish" if th.dish_height.is_low(f.height) else "bowl"
        c_sub = th.dish_height.confidence(f.height)
        if (
            not th.in_area(label, f.metric_area)
            and th.area_gap("cutlery", f.metric_area) < min(th.area_gap(c, f.metric_area) for c in ("dish", "bowl"))
            and th.cutlery_height.is_low(f.height)
            and th.cutlery_ratio.is_low(f.xy_ratio)
        ):
            # flat, elongated and cutlery-sized: cutlery whose depth came out whole (the split was learnt on views
            # where cutlery lost part of its depth); the split disagreed, so half the confidence
            label = "cutlery"
            c_split = 1.0
            c_sub = 0.5 * min(th.cutlery_height.confidence(f.height), th.cutlery_ratio.confidence(f.xy_ratio))
    conf = min(c_split, c_sub)
    if not th.in_area(label, f.metric_area):
        conf *= 0.5
    return label, float(conf)


def grasp_angles(object_class: str, f: ObjectFeatures) -> tuple[float, float, float]:
    """(roll, pitch, yaw) of the gripper for the class, in the base frame (the paper's section III-A).

    Glass: yaw 90 degrees, approached parallel to the table. Dish and bowl: from above at a rim point, all zero.
    Cutlery: from above, roll = atan2(e_y, e_x) of the principal in-plane axis (the paper's sign; the Pumas
    code used -atan2), folded into (-pi/2, pi/2] since the gripper is symmetric.
    """
    if object_class == "glass":
        return 0.0, 0.0, math.pi / 2
    if object_class == "cutlery":
        roll = math.atan2(float(f.principal_axis[1]), float(f.principal_axis[0]))
        if roll > math.pi / 2:
            roll -= math.pi
        elif roll <= -math.pi / 2:
            roll += math.pi
        return roll, 0.0, 0.0
    return 0.0, 0.0, 0.0
