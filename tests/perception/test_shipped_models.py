"""The shipped perception models (skills/perception/models/*.yaml), not only the tests' synthetic one: each loads
with thresholds for every class, and `pgdc2018`, the model every robot runs, classifies the objects of rendered
2018 scenes as the robots see them."""

from __future__ import annotations

import argparse

import numpy as np
import pytest

from skills.perception import ConfusionMatrix, Perception, PerceptionModel, classify, match_detections
from skills.perception.model import MODELS_DIR
from skills.perception.objects import CLASSES

SHIPPED = sorted(p.stem for p in MODELS_DIR.glob("*.yaml"))


def test_the_shipped_models_are_the_ones_the_robots_name():
    from robots import load_robot

    named = {load_robot(r).profile.camera.perception_model for r in ("hsr", "justina", "tiago")}
    assert named == {"pgdc2018"} and named <= set(SHIPPED)


@pytest.mark.parametrize("name", SHIPPED)
def test_a_shipped_model_loads_with_ordered_thresholds_for_every_class(name):
    model = PerceptionModel.load(name)
    th = model.thresholds
    assert th is not None and set(th.area) == set(CLASSES)
    for lo, hi in th.area.values():
        assert 0 < lo < hi < 0.2  # m^2: tableware, not specks or walls
    for split in (th.point_area, th.cutlery_height, th.cutlery_ratio, th.dish_height):
        assert split.low < split.threshold < split.high
    # the physical order of the classes: cutlery is the smallest, a dish the largest; a bowl deeper than a dish
    assert th.area["cutlery"][1] < th.area["dish"][0]
    assert th.dish_height.threshold < th.cutlery_height.high  # a glass stands taller than a dish is deep
    assert {c.name for c in model.colours.colours} >= {"red", "blue", "green"}


def test_pgdc2018_thresholds_put_each_class_median_in_its_class():
    # objects at the medians the thresholds were learnt from (the splits' `low`/`high`) fall in their own class
    th = PerceptionModel.load("pgdc2018").thresholds
    from tests.perception.test_perception_classify import feat

    def typical(cls):
        area = float(np.sqrt(np.prod(th.area[cls])))  # geometric middle of the class's area range
        if cls == "cutlery":
            return feat(
                metric_area=area,
                point_area=th.point_area.low,
                height=th.cutlery_height.low,
                xy_ratio=th.cutlery_ratio.low,
            )
        if cls == "glass":
            return feat(
                metric_area=area,
                point_area=th.point_area.low,
                height=th.cutlery_height.high,
                xy_ratio=th.cutlery_ratio.high,
                depth_fraction=th.glass_depth_fraction.low if th.glass_depth_fraction else 1.0,
            )
        height = th.dish_height.low if cls == "dish" else th.dish_height.high
        return feat(metric_area=area, point_area=th.point_area.high, height=height, xy_ratio=0.95)

    for cls in CLASSES:
        label, conf = classify(typical(cls), th)
        assert label == cls and conf > 0.9, (cls, label, conf)


@pytest.fixture(scope="module")
def hsr_views():
    """Twelve rendered 2018 scenes from where the challenge tree looks (HSR at the table, 0.2 m back, arm at home,
    head 0.3 m into the table), as `dishwasher perception-eval --robot hsr --back-off 0.2` renders them."""
    from executive.cli.perception import open_sampler

    args = argparse.Namespace(scenario=None, robot="hsr", back_off=0.2, arm_pose="home", look_depth=0.3)
    sampler = open_sampler(args)
    try:
        yield sampler, [sampler.scene(seed) for seed in range(500, 512)]
    finally:
        sampler.close()


def test_pgdc2018_classifies_rendered_2018_scenes(hsr_views):
    from executive.cli.perception import Scoring, score_scene

    sampler, views = hsr_views
    perception = Perception(PerceptionModel.load("pgdc2018"), table_height=float(sampler.arena.table_height))
    cm = ConfusionMatrix()
    excluded = {"partly_out_of_view": 0, "occluded": 0, "out_of_view": 0, "ignored_detections": 0}
    for view in views:
        score_scene(cm, view, perception.detect(view.frame), Scoring(), excluded)
    for cls in CLASSES:
        row = cm.counts[cls]
        n = sum(row.values())
        assert n >= 3, f"too few {cls} objects counted in the scenes: {row}"
        assert row[cls] / n >= 0.9, f"{cls}: {row}"
    assert sum(cm.counts["spurious"].values()) <= 1, cm.counts["spurious"]


def test_glasses_are_perceived_as_tall_as_they_are(hsr_views):
    """A clear glass's top often shows only against the wall above the table's far edge (no depth, no colour):
    its height comes from its rim there, so a side grasp plans where the glass is (11.5 cm tall)."""
    from executive.cli.perception import truth_objects

    sampler, views = hsr_views
    perception = Perception(PerceptionModel.load("pgdc2018"), table_height=float(sampler.arena.table_height))
    heights = []
    for view in views:
        found = perception.detect(view.frame)
        truth = truth_objects(view)
        for i, j in match_detections(found, truth).pairs:
            o = view.objects[j]
            if o.kind == "glass" and o.in_view >= 0.97 and o.unoccluded >= 0.9:
                heights.append(found[i].height)
    assert len(heights) >= 4
    assert np.median(heights) > 0.105 and min(heights) > 0.07, heights
