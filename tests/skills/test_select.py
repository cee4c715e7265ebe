"""Target choice (priority and distance), skipping objects that failed too often, and re-association."""

from __future__ import annotations

import math

from py_trees.common import Status

from robots import load_robot
from robots.body import Pose2D
from skills.helpers import MarkFailed
from skills.place import DEFAULT_PREFERENCES, Place
from skills.select import SelectTarget, UpdateTarget, target_score
from skills.tabletop import to_record
from tests.skills.fakes import bb_get, bb_set, make_context, make_info

ORIGIN = Pose2D(0.0, 0.0, 0.0)


def _rec(cls, colour, x, y):
    return to_record(make_info(cls, colour, (x, y, 0.75)), ORIGIN)


def _select(ctx, objects, **params):
    s = SelectTarget("select", params=SelectTarget.Params(**params))
    s.setup(context=ctx)
    bb_set("/perception/objects", objects)
    s.tick_once()
    target = bb_get("/task/target") if s.status == Status.SUCCESS else None
    return s.status, target


def test_priority_decides_between_objects_at_the_same_distance():
    ctx = make_context(load_robot("hsr"), pose=Pose2D(0.25, 0.0, 0.0))
    objs = [_rec("dish", "red", 0.85, 0.0), _rec("glass", "blue", 0.85, 0.0)]
    status, target = _select(ctx, objs)
    assert status == Status.SUCCESS
    assert target["class"] == "glass"  # glass 0.4 < dish 1.0: picked first
    _, target = _select(ctx, objs, priorities={"dish": 0.3})
    assert target["class"] == "dish" and target["priority"] == 0.3  # a tree's own constants replace perception's


def test_distance_decides_within_a_class_and_weights_trade_them_off():
    ctx = make_context(load_robot("hsr"), pose=Pose2D(0.25, 0.0, 0.0))
    objs = [_rec("dish", "red", 1.2, 0.3), _rec("dish", "green", 0.8, -0.1), _rec("glass", "blue", 1.2, 0.4)]
    _, target = _select(ctx, objs)
    assert target["colour"] == "blue"  # the glass wins on priority with the default weights
    _, target = _select(ctx, objs, priority_weight=0.0)
    assert target["colour"] == "green"  # distance alone: the nearest
    _, target = _select(ctx, objs, distance_weight=0.0)
    assert target["class"] == "glass"
    d = math.dist((0.25, 0.0), (0.8, -0.1))
    assert target_score(objs[1], (0.25, 0.0), 1.0, 2.0) == 1.0 + 2.0 * d
    assert math.isclose(target_score(objs[1], (0.25, 0.0), 1.0, 1.0, mode="product"), 1.0 * d)


def test_objects_that_failed_too_often_are_skipped_and_then_nothing_is_left():
    ctx = make_context(load_robot("hsr"))
    glass = _rec("glass", "blue", 0.85, 0.0)
    dish = _rec("dish", "red", 0.9, 0.2)
    mark = MarkFailed("mark")
    mark.setup(context=ctx)
    for _ in range(3):
        bb_set("/task/target", glass)
        mark.tick_once()
        assert mark.status == Status.SUCCESS
    # a re-detection a few centimetres away is the same object
    moved = _rec("glass", "blue", 0.88, 0.02)
    status, target = _select(ctx, [moved, dish], max_failures=3)
    assert target["class"] == "dish"
    status, _ = _select(ctx, [moved], max_failures=3)
    assert status == Status.FAILURE
    status, target = _select(ctx, [moved], max_failures=4)  # a higher bound still tries it
    assert status == Status.SUCCESS and target["failures"] == 3
    status, _ = _select(ctx, [])
    assert status == Status.FAILURE


def test_another_object_of_the_same_class_and_colour_elsewhere_is_not_skipped():
    ctx = make_context(load_robot("hsr"))
    failed = _rec("glass", "blue", 0.85, 0.0)
    for _ in range(3):
        from skills.tabletop import add_failure

        add_failure(ctx.shared, failed)
    other = _rec("glass", "blue", 0.85, 0.4)
    status, target = _select(ctx, [other])
    assert status == Status.SUCCESS and target["failures"] == 0


def test_update_target_replaces_the_target_with_the_close_up_detection():
    ctx = make_context(load_robot("hsr"))
    u = UpdateTarget("update")
    u.setup(context=ctx)
    old = dict(_rec("bowl", "green", 0.9, 0.1), score=0.7)
    close = [_rec("bowl", "red", 0.9, 0.1), _rec("bowl", "green", 0.93, 0.12), _rec("dish", "green", 1.0, -0.3)]
    bb_set("/task/target", old)
    bb_set("/perception/objects", close)
    u.tick_once()
    assert u.status == Status.SUCCESS
    new = bb_get("/task/target")
    assert new["centroid"] == close[1]["centroid"] and new["score"] == 0.7
    # gone: FAILURE, unless told to keep the old detection
    bb_set("/task/target", old)
    bb_set("/perception/objects", [close[0]])
    u.tick_once()
    assert u.status == Status.FAILURE


def test_update_target_keeps_a_whole_view_over_a_close_up_that_is_cut():
    ctx = make_context(load_robot("justina"))
    u = UpdateTarget("update")
    u.setup(context=ctx)
    old = _rec("bowl", "green", 0.9, 0.1)
    # from close up the arm hides half the bowl: what is left looks like a glass of the same colour
    cut = dict(_rec("glass", "green", 0.92, 0.13), truncated=True)
    bb_set("/task/target", old)
    bb_set("/perception/objects", [cut])
    u.tick_once()
    assert u.status == Status.SUCCESS
    assert bb_get("/task/target")["class"] == "bowl" and bb_get("/task/target")["centroid"] == old["centroid"]
    # a close-up that is whole replaces it, and a cut one replaces an earlier cut one
    bb_set("/task/target", dict(old, truncated=True))
    u.tick_once()
    assert bb_get("/task/target")["class"] == "glass"


def test_update_target_keeps_a_whole_fork_over_a_close_up_that_sees_only_its_head():
    ctx = make_context(load_robot("tiago"))
    u = UpdateTarget("update")
    u.setup(context=ctx)
    fork = dict(_rec("cutlery", "blue", 0.9, 0.1), length=0.18)
    # from close up a highlight takes the colour off the handle: 6 cm of tines, 5 cm from the fork's middle
    head = dict(_rec("cutlery", "blue", 0.95, 0.12), length=0.06)
    bb_set("/task/target", fork)
    bb_set("/perception/objects", [head])
    u.tick_once()
    assert u.status == Status.SUCCESS
    assert bb_get("/task/target")["centroid"] == fork["centroid"]
    assert "18 cm before" in u.feedback_message
    # the whole fork seen again from close up replaces the earlier record
    whole = dict(head, length=0.17)
    bb_set("/perception/objects", [whole])
    u.tick_once()
    assert bb_get("/task/target")["centroid"] == whole["centroid"]


def test_the_skill_listing_shows_defaults_made_by_a_factory():
    params = {p["name"]: p for p in SelectTarget.describe()["params"]}
    assert params["max_failures"]["default"] == 3
    prefs = {p["name"]: p for p in Place.describe()["params"]}["preferences"]
    assert prefs["default"] == DEFAULT_PREFERENCES and not prefs["required"]
