"""The paper's decision structure, learnt thresholds, confidences and class-specific grasp angles."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from skills.perception import Split, ThresholdError, Thresholds, classify, grasp_angles, learn_thresholds
from skills.perception.classify import learn_split
from skills.perception.geometry import ObjectFeatures


def feat(**kw) -> ObjectFeatures:
    """Features of a made-up object (a dish unless told otherwise)."""
    base = dict(
        colour="red",
        bbox=(0, 0, 10, 10),
        centroid_px=(5.0, 5.0),
        pixel_area=100,
        point_count=100,
        depth_fraction=1.0,
        metric_area=0.03,
        point_area=0.03,
        height=0.02,
        xy_ratio=0.95,
        image_ratio=0.6,
        eigenvalues=np.array([3e-3, 2e-3, 1e-5]),
        eigenvectors=np.eye(3),
        principal_axis=np.array([1.0, 0.0, 0.0]),
        centroid=np.zeros(3),
        center_point=np.zeros(3),
        nearest_point=np.zeros(3),
        size=np.array([0.2, 0.2, 0.02]),
        depth=0.8,
        from_silhouette=False,
    )
    base.update(kw)
    if "point_area" not in kw:
        base["point_area"] = base["metric_area"] * base["depth_fraction"]
    return ObjectFeatures(**base)


# typical objects: (class, features)
TYPICAL = {
    "dish": dict(metric_area=0.03, height=0.02, xy_ratio=0.95),
    "bowl": dict(metric_area=0.018, height=0.06, xy_ratio=0.95),
    "glass": dict(metric_area=0.01, height=0.12, xy_ratio=1.0, depth_fraction=0.15),
    "cutlery": dict(metric_area=0.004, height=0.007, xy_ratio=0.15),
}


def training_rows(rng, n=12):
    rows = []
    for cls, f in TYPICAL.items():
        for _ in range(n):
            jitter = {k: v * rng.uniform(0.85, 1.15) for k, v in f.items()}
            rows.append((feat(**jitter), cls))
    return rows


@pytest.fixture(scope="module")
def thresholds() -> Thresholds:
    return learn_thresholds(training_rows(np.random.default_rng(0)))


def test_split_midpoint_of_a_clean_gap():
    s = learn_split([1.0, 2.0, 3.0], [5.0, 6.0])
    assert s.threshold == 4.0 and s.errors == 0 and s.low == 2.0 and s.high == 5.5
    g = learn_split([0.01, 0.02], [0.08, 0.09], log=True)
    assert math.isclose(g.threshold, math.sqrt(0.02 * 0.08))


def test_split_with_overlap_minimises_errors():
    s = learn_split([1, 2, 3, 4, 10], [5, 6, 7, 8, 9])
    assert 4 < s.threshold < 5 and s.errors == 1


def test_confidence_is_half_at_the_threshold_and_one_at_the_median():
    s = Split(threshold=1.0, low=0.5, high=2.0)
    assert s.confidence(1.0) == 0.5
    assert s.confidence(0.5) == 1.0 and s.confidence(0.0) == 1.0
    assert s.confidence(1.5) == pytest.approx(0.75)
    assert s.confidence(2.0) == 1.0
    assert s.confidence(0.9) < s.confidence(0.7)


def test_learnt_thresholds_separate_the_training_set(thresholds):
    for f, cls in training_rows(np.random.default_rng(1)):
        label, conf = classify(f, thresholds)
        assert label == cls and 0.5 <= conf <= 1.0
    assert thresholds.glass_depth_fraction is not None  # the training glasses were transparent
    assert 0.02 < thresholds.dish_height.threshold < 0.06


def test_decision_structure(thresholds):
    # large and flat / large and deep
    assert classify(feat(**TYPICAL["dish"]), thresholds)[0] == "dish"
    assert classify(feat(**TYPICAL["bowl"]), thresholds)[0] == "bowl"
    # small: cutlery only when low AND elongated
    assert classify(feat(**TYPICAL["cutlery"]), thresholds)[0] == "cutlery"
    round_flat = dict(TYPICAL["cutlery"], xy_ratio=0.9)
    assert classify(feat(**round_flat), thresholds)[0] == "glass"
    tall_thin = dict(TYPICAL["cutlery"], height=0.11)
    assert classify(feat(**tall_thin), thresholds)[0] == "glass"


def test_transparency_rule_needs_a_glass_sized_area(thresholds):
    # few depth points on a glass-sized object: glass, with confidence from the depth fraction
    label, conf = classify(feat(metric_area=0.01, depth_fraction=0.05, height=0.0, xy_ratio=0.1), thresholds)
    assert label == "glass" and conf > 0.9
    # a dish-sized flat object with few points is not made a glass, neither by that rule nor by the point split
    # (its points fall below the split): it is a dish, with at most half the confidence, since the split disagreed
    big = feat(metric_area=0.03, depth_fraction=0.1, height=0.02, xy_ratio=0.9)
    assert not thresholds.in_area("glass", big.metric_area) and thresholds.point_area.is_low(big.point_area)
    label, conf = classify(big, thresholds)
    assert label == "dish" and 0.25 <= conf <= 0.5
    # a tall object a little larger than the glasses, with few points, is still a glass (not a flat dish)
    tall = feat(metric_area=0.016, depth_fraction=0.1, height=0.12, xy_ratio=0.95)
    assert not thresholds.in_area("glass", tall.metric_area) and thresholds.point_area.is_low(tall.point_area)
    assert classify(tall, thresholds)[0] == "glass"
    # and a flat object of glass size with few points stays a glass: the rule is for dish-sized objects only
    small = feat(metric_area=0.01, depth_fraction=0.3, height=0.02, xy_ratio=0.9)
    assert thresholds.point_area.is_low(small.point_area) and classify(small, thresholds)[0] == "glass"


def test_area_outside_the_class_range_halves_the_confidence(thresholds):
    ok = classify(feat(**TYPICAL["dish"]), thresholds)
    odd = classify(feat(**dict(TYPICAL["dish"], metric_area=0.2)), thresholds)
    assert ok[0] == odd[0] == "dish"
    assert odd[1] == pytest.approx(ok[1] / 2)


def test_missing_class_is_reported():
    rows = [r for r in training_rows(np.random.default_rng(0)) if r[1] != "bowl"]
    with pytest.raises(ThresholdError, match="bowl"):
        learn_thresholds(rows)
    with pytest.raises(ThresholdError, match="unknown class 'cup'"):
        learn_thresholds([(feat(), "cup")])


def test_opaque_glasses_disable_the_transparency_rule():
    rows = [
        (dataclasses.replace(f, depth_fraction=1.0, point_area=f.metric_area) if c == "glass" else f, c)
        for f, c in training_rows(np.random.default_rng(0))
    ]
    th = learn_thresholds(rows)
    assert th.glass_depth_fraction is None
    # an opaque glass then goes through the point split (small) and its height (tall)
    assert classify(feat(**dict(TYPICAL["glass"], depth_fraction=1.0)), th)[0] == "glass"


def test_grasp_angles_per_class():
    assert grasp_angles("glass", feat()) == (0.0, 0.0, math.pi / 2)
    assert grasp_angles("dish", feat()) == (0.0, 0.0, 0.0)
    assert grasp_angles("bowl", feat()) == (0.0, 0.0, 0.0)
    a = math.radians(30)
    for axis in ((math.cos(a), math.sin(a), 0.0), (-math.cos(a), -math.sin(a), 0.0)):
        roll, pitch, yaw = grasp_angles("cutlery", feat(principal_axis=np.array(axis)))
        # the paper's roll = +atan2(e_y, e_x) (the Pumas code negated it), folded: both signs of the axis agree
        assert roll == pytest.approx(a) and pitch == 0.0 and yaw == 0.0
    roll = grasp_angles("cutlery", feat(principal_axis=np.array([0.1, -1.0, 0.0])))[0]
    assert -math.pi / 2 < roll <= math.pi / 2 and roll == pytest.approx(math.atan2(-1.0, 0.1))


def test_cutlery_with_all_its_depth_points_is_still_cutlery(thresholds):
    # seen nearer than in training a spoon keeps its depth: the point split says dish or bowl, but it is
    # cutlery-sized, flat and elongated
    whole = feat(metric_area=0.004, point_area=0.02, height=0.007, xy_ratio=0.15)
    assert not thresholds.point_area.is_low(whole.point_area)
    label, conf = classify(whole, thresholds)
    assert label == "cutlery" and 0.0 < conf <= 0.5
    # a dish-sized flat object stays a dish, and a cutlery-sized round one is not made cutlery
    assert classify(feat(metric_area=0.03, point_area=0.03, height=0.007, xy_ratio=0.15), thresholds)[0] == "dish"
    assert classify(feat(metric_area=0.004, point_area=0.02, height=0.007, xy_ratio=0.9), thresholds)[0] == "dish"


def test_cutlery_just_above_its_area_range_is_still_cutlery(thresholds):
    # a lower view than in training: cutlery with all its depth, its area a little above the learnt range, yet far
    # below the dish and bowl ranges
    hi = thresholds.area["cutlery"][1]
    assert hi * 1.3 < min(thresholds.area["bowl"][0], thresholds.area["dish"][0])
    spoon = feat(metric_area=hi * 1.2, point_area=0.02, height=0.007, xy_ratio=0.15)
    assert not thresholds.point_area.is_low(spoon.point_area) and not thresholds.in_area("cutlery", spoon.metric_area)
    assert classify(spoon, thresholds)[0] == "cutlery"
    assert thresholds.area_gap("cutlery", hi * 1.2) == pytest.approx(math.log(1.2))
    assert thresholds.area_gap("cutlery", hi) == 0.0


def test_glass_radius_is_learnt_from_the_glasses_measured_by_their_outline(thresholds):
    assert thresholds.glass_radius is None  # no training glass was measured from its outline
    rows = [
        (dataclasses.replace(f, from_silhouette=True, size=np.array([0.07, 0.07, 0.12])) if c == "glass" else f, c)
        for f, c in training_rows(np.random.default_rng(0))
    ]
    assert learn_thresholds(rows).glass_radius == pytest.approx(0.035)


# --- the splits, the ranges and the folds at their edges --------------------------------------------------------


def test_a_split_at_its_threshold_goes_high_and_a_split_without_spread_is_sure():
    s = Split(threshold=1.0, low=1.0, high=2.0)  # the low group's median on the threshold: no spread
    assert not s.is_low(1.0) and s.is_low(0.999)
    assert s.confidence(0.5) == 1.0
    assert s.confidence(1.0) == 0.5  # at the threshold it is the high side, which has a spread


def test_learn_split_edge_cases():
    with pytest.raises(ThresholdError, match="^both groups need at least one sample$"):
        learn_split([], [1.0])
    with pytest.raises(ThresholdError, match="^both groups need at least one sample$"):
        learn_split([1.0], [])
    one = learn_split([1.0], [3.0])  # a sample each: the midpoint
    assert (one.threshold, one.errors, one.low, one.high) == (2.0, 0, 1.0, 3.0)
    touching = learn_split([1.0, 2.0], [2.0, 3.0])  # the groups meet: not a clean gap, one error
    assert touching.threshold == 2.0 and touching.errors == 1
    same = learn_split([2.0], [2.0])
    assert same.threshold == 2.0 and same.errors == 1
    reversed_ = learn_split([2.0], [1.0])
    assert reversed_.threshold == 1.5 and reversed_.errors == 2
    # overlapping both ways: the middle of the best cuts, errors counted on both sides
    both = learn_split([1.0, 6.0], [5.0, 9.0])
    assert both.threshold == 5.25 and both.errors == 2
    assert learn_split([1, 2, 3, 4, 10], [5, 6, 7, 8, 9]).threshold == 4.5


def test_area_ranges_bounds_and_gaps():
    th = dataclasses.replace(
        learn_thresholds(training_rows(np.random.default_rng(0))),
        area={"glass": (0.006, 0.012), "dish": (0.015, 0.03), "bowl": (0.009, 0.018), "cutlery": (0.001, 0.003)},
    )
    assert th.area_bounds() == (0.001 / 2, 0.03 * 2) and th.area_bounds(4.0) == (0.001 / 4, 0.03 * 4)
    assert th.in_area("dish", 0.015) and th.in_area("dish", 0.03) and not th.in_area("dish", 0.0301)
    assert th.area_gap("dish", 0.02) == 0.0  # inside: no gap, not a negative one
    assert th.area_gap("dish", 0.0) == math.inf and th.area_gap("dish", -1.0) == math.inf
    assert th.area_gap("dish", 0.0075) == pytest.approx(math.log(2.0))


def test_learnt_area_ranges_and_splits_come_from_the_right_groups():
    rows = training_rows(np.random.default_rng(3), n=5)
    th = learn_thresholds(rows)
    for cls in ("glass", "dish", "bowl", "cutlery"):
        a = [f.metric_area for f, c in rows if c == cls]
        assert th.area[cls] == pytest.approx((min(a) * 0.75, max(a) * 1.25))  # few samples: min and max
    rows10 = training_rows(np.random.default_rng(4), n=10)
    th10 = learn_thresholds(rows10)
    a = np.array([f.metric_area for f, c in rows10 if c == "dish"])
    assert th10.area["dish"] == pytest.approx((np.percentile(a, 1) * 0.75, np.percentile(a, 99) * 1.25))

    def values(classes, attr):
        return [getattr(f, attr) for f, c in rows if c in classes]

    small, large = values(("cutlery", "glass"), "point_area"), values(("dish", "bowl"), "point_area")
    assert max(small) < min(large)
    assert th.point_area.threshold == pytest.approx(math.sqrt(max(small) * min(large)))  # the geometric midpoint
    assert th.cutlery_height.low == pytest.approx(np.median(values(("cutlery",), "height")))
    assert th.cutlery_height.high == pytest.approx(np.median(values(("glass",), "height")))
    assert th.cutlery_ratio.low == pytest.approx(np.median(values(("cutlery",), "xy_ratio")))
    assert th.cutlery_ratio.high == pytest.approx(np.median(values(("glass",), "xy_ratio")))


def test_threshold_errors_say_what_is_wrong():
    rows = training_rows(np.random.default_rng(0))
    with pytest.raises(ThresholdError, match="the classes are glass, dish, bowl, cutlery"):
        learn_thresholds([*rows, (feat(), "cup")])
    with pytest.raises(ThresholdError, match="no training objects of class bowl, cutlery: render scenes"):
        learn_thresholds([r for r in rows if r[1] not in ("bowl", "cutlery")])
    # dishes as deep as the bowls: the dish/bowl height cannot be learnt
    flat = [(dataclasses.replace(f, height=0.06) if c == "dish" else f, c) for f, c in rows]
    flat = [(dataclasses.replace(f, height=0.06) if c == "bowl" else f, c) for f, c in flat]
    with pytest.raises(ThresholdError, match="dish/bowl height: the training features do not separate"):
        learn_thresholds(flat)
    # small and large objects with the same point area: the point split cannot be learnt
    same = [(dataclasses.replace(f, point_area=0.03), c) for f, c in rows]
    reversed_medians = r"point split: the training features do not separate the classes \(medians reversed\)"
    with pytest.raises(ThresholdError, match=reversed_medians):
        learn_thresholds(same)


def test_the_glass_radius_is_half_the_first_extent():
    rows = [
        (dataclasses.replace(f, from_silhouette=True, size=np.array([0.07, 0.09, 0.12])) if c == "glass" else f, c)
        for f, c in training_rows(np.random.default_rng(0))
    ]
    assert learn_thresholds(rows).glass_radius == pytest.approx(0.035)


def test_confidences_of_a_glass_a_found_dish_and_a_halved_one(thresholds):
    # round and flat: a glass by its roundness alone, as sure as the ratio says, halved since it is smaller than
    # the glasses
    f = feat(**dict(TYPICAL["cutlery"], xy_ratio=0.9))
    label, conf = classify(f, thresholds)
    expected = min(thresholds.point_area.confidence(f.point_area), thresholds.cutlery_ratio.confidence(0.9))
    assert not thresholds.in_area("glass", f.metric_area)
    assert label == "glass" and conf == pytest.approx(expected / 2)
    # the dish that lost its depth: half the height's confidence
    h = thresholds.dish_height.threshold * 0.8
    assert thresholds.dish_height.confidence(h) < 0.9
    big = feat(metric_area=0.03, depth_fraction=0.1, height=h, xy_ratio=0.9)
    assert classify(big, thresholds) == ("dish", pytest.approx(0.5 * thresholds.dish_height.confidence(h)))
    # outside the class's area range the confidence is halved, whatever it was
    near = feat(**dict(TYPICAL["dish"], height=thresholds.dish_height.threshold * 0.8))
    ok = classify(near, thresholds)
    assert ok[0] == "dish" and ok[1] < 0.9
    odd = classify(dataclasses.replace(near, metric_area=0.2, point_area=0.2), thresholds)
    assert odd[0] == "dish" and odd[1] == pytest.approx(ok[1] / 2)


@pytest.mark.parametrize(
    ("axis_deg", "roll_deg"), [(90.0, 90.0), (-90.0, 90.0), (100.0, -80.0), (70.0, 70.0), (-100.0, 80.0)]
)
def test_the_cutlery_roll_is_folded_into_the_half_turn_up_to_90_degrees(axis_deg, roll_deg):
    a = math.radians(axis_deg)
    roll = grasp_angles("cutlery", feat(principal_axis=np.array([math.cos(a), math.sin(a), 0.0])))[0]
    assert roll == pytest.approx(math.radians(roll_deg))


def test_thresholds_for_a_table_without_a_class_come_from_another_model():
    rows = [(f, c) for f, c in training_rows(np.random.default_rng(0)) if c != "glass"]
    with pytest.raises(ThresholdError, match="no training objects of class glass"):
        learn_thresholds(rows)
    donor = learn_thresholds(training_rows(np.random.default_rng(1)))
    th = learn_thresholds(rows, fallback=donor)
    assert th.area["glass"] == donor.area["glass"] and th.cutlery_height == donor.cutlery_height
    assert th.area["dish"] != donor.area["dish"]  # what the table has is learnt from it
    assert th.glass_radius == donor.glass_radius
