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


# --- the score, the filters and the messages, exactly ---------------------------------------------------------


def test_target_score_takes_the_class_priority_when_the_record_has_none():
    rec = {"class": "glass", "centroid": [3.0, 4.0, 0.75]}  # 5 m from the origin
    assert target_score(rec, (0.0, 0.0), 1.0, 0.0) == 0.4  # PRIORITY["glass"]
    assert target_score({"class": "cup", "centroid": [3.0, 4.0, 0.7]}, (0.0, 0.0), 1.0, 0.0) == 1.0  # unknown class
    assert target_score(dict(rec, priority=0.7), (0.0, 0.0), 2.0, 0.5) == 2.0 * 0.7 + 0.5 * 5.0
    # the product: priority ** priority_weight * distance ** distance_weight
    assert math.isclose(target_score(rec, (0.0, 0.0), 2.0, 3.0, mode="product"), 0.4**2 * 5.0**3)


def test_only_the_classes_asked_for_are_chosen_wherever_they_are_listed():
    ctx = make_context(load_robot("hsr"), pose=Pose2D(0.25, 0.0, 0.0))
    objs = [_rec("glass", "blue", 0.8, 0.0), _rec("dish", "red", 1.1, 0.2), _rec("dish", "green", 0.9, 0.0)]
    status, target = _select(ctx, objs, classes=["dish"])
    assert status == Status.SUCCESS and target["colour"] == "green"  # the nearer dish; the glass is not a dish
    status, _ = _select(ctx, objs[:1], classes=["cutlery"])
    assert status == Status.FAILURE


def test_the_chosen_record_carries_its_score_and_the_message_says_why():
    ctx = make_context(load_robot("hsr"), pose=Pose2D(0.25, 0.0, 0.0))
    dish = _rec("dish", "red", 1.25, 0.0)  # 1 m away: 1.0 + 1.0
    s = SelectTarget("select")
    s.setup(context=ctx)
    bb_set("/perception/objects", [dish])
    s.tick_once()
    target = bb_get("/task/target")
    assert target["score"] == 2.0 and target["failures"] == 0
    assert s.feedback_message == "red dish (score 2.00, 0 failure(s) so far)"


def test_the_mode_parameter_reaches_the_score():
    ctx = make_context(load_robot("hsr"), pose=Pose2D(0.0, 0.0, 0.0))
    # by the sum the farther glass wins (0.4 + 0.8 < 1.0 + 0.3); by the product the nearer dish (0.4 * 0.8 > 0.3)
    glass, dish = _rec("glass", "blue", 0.8, 0.0), _rec("dish", "red", 0.3, 0.0)
    _, target = _select(ctx, [glass, dish])
    assert target["class"] == "glass"
    _, target = _select(ctx, [glass, dish], mode="product")
    assert target["class"] == "dish" and math.isclose(target["score"], 1.0 * 0.3)


def test_nothing_to_pick_says_whether_the_table_is_empty_or_everything_was_given_up():
    ctx = make_context(load_robot("hsr"))
    s = SelectTarget("select")
    s.setup(context=ctx)
    s.tick_once()  # no detection on the blackboard at all
    assert s.status == Status.FAILURE and s.feedback_message == "no object on the table"
    from skills.tabletop import add_failure

    glass, bowl = _rec("glass", "blue", 0.85, 0.0), _rec("bowl", "green", 0.9, 0.3)
    for _ in range(3):
        add_failure(ctx.shared, glass)
        add_failure(ctx.shared, bowl)
    status, _ = _select(ctx, [glass, bowl])
    assert status == Status.FAILURE
    s = SelectTarget("select", params=SelectTarget.Params(max_failures=3))
    s.setup(context=ctx)
    bb_set("/perception/objects", [glass, bowl])
    s.tick_once()
    assert s.feedback_message == "nothing left to pick (2 object(s) given up after 3 failures)"


def test_the_failure_radius_says_what_counts_as_the_same_object():
    ctx = make_context(load_robot("hsr"))
    from skills.tabletop import add_failure

    failed = _rec("glass", "blue", 0.85, 0.0)
    for _ in range(3):
        add_failure(ctx.shared, failed)
    moved = _rec("glass", "blue", 0.85, 0.05)  # 5 cm away
    status, _ = _select(ctx, [moved])  # within the default 10 cm: the same glass, given up
    assert status == Status.FAILURE
    status, target = _select(ctx, [moved], failure_radius=0.03)  # a tighter radius: another glass
    assert status == Status.SUCCESS and target["failures"] == 0


def _update(ctx, old, objects, **params):
    u = UpdateTarget("update", params=UpdateTarget.Params(**params))
    u.setup(context=ctx)
    bb_set("/task/target", old)
    if objects is not None:
        bb_set("/perception/objects", objects)
    u.tick_once()
    return u


def test_update_target_prefers_the_same_class_to_a_nearer_one_of_the_same_colour():
    ctx = make_context(load_robot("hsr"))
    old = dict(_rec("bowl", "green", 0.9, 0.1), score=0.7, failures=2)
    glass = _rec("glass", "green", 0.91, 0.1)  # 1 cm away, another class
    bowl = _rec("bowl", "green", 0.96, 0.18)  # 10 cm away, the same class
    u = _update(ctx, old, [glass, bowl])
    new = bb_get("/task/target")
    assert u.status == Status.SUCCESS and new["class"] == "bowl" and new["centroid"] == bowl["centroid"]
    assert new["score"] == 0.7 and new["failures"] == 2  # carried over from the choice
    assert u.feedback_message == "green bowl re-detected 10.0 cm from before"
    # only another class of the same colour there: taken (the classifier changed its mind from close up)
    u = _update(ctx, old, [glass])
    assert u.status == Status.SUCCESS and bb_get("/task/target")["class"] == "glass"
    # with same_class false the nearest of the colour wins whatever its class
    u = _update(ctx, old, [glass, bowl], same_class=False)
    assert bb_get("/task/target")["class"] == "glass"


def test_update_target_without_a_match_fails_or_keeps_the_old_target():
    ctx = make_context(load_robot("hsr"))
    old = _rec("bowl", "green", 0.9, 0.1)
    u = _update(ctx, old, None)  # no newer detection on the blackboard at all
    assert u.status == Status.FAILURE and u.feedback_message == "the green bowl is not seen near where it was"
    u = _update(ctx, old, [_rec("bowl", "red", 0.9, 0.1)], keep_if_missing=True)
    assert u.status == Status.SUCCESS and bb_get("/task/target") == old
    assert u.feedback_message == "not seen again; keeping the earlier detection"
    # where the updated target goes is the skill's `updated` port
    u = UpdateTarget("update", params=UpdateTarget.Params(keep_if_missing=True), keys={"updated": "/task/kept"})
    u.setup(context=ctx)
    bb_set("/task/target", old)
    bb_set("/perception/objects", [])
    u.tick_once()
    assert bb_get("/task/kept") == old


def test_update_target_keeps_a_whole_record_over_a_cut_or_short_one_and_says_so():
    ctx = make_context(load_robot("hsr"))
    old = dict(_rec("cutlery", "blue", 0.9, 0.1), length=1.0)
    u = _update(ctx, old, [dict(_rec("cutlery", "blue", 0.92, 0.1), truncated=True)])
    assert bb_get("/task/target") == old
    assert u.feedback_message == "the blue object is only partly in view; keeping the earlier detection"
    short = dict(_rec("cutlery", "blue", 0.92, 0.1), length=0.55)
    u = _update(ctx, old, [short])
    assert bb_get("/task/target") == old
    assert (
        u.feedback_message
        == "the blue object looks 55 cm long now against 100 cm before; keeping the earlier detection"
    )
    # exactly at the ratio it is long enough
    at_ratio = dict(_rec("cutlery", "blue", 0.92, 0.1), length=0.15)
    u = _update(ctx, dict(old, length=0.25), [at_ratio])
    assert bb_get("/task/target")["length"] == 0.15
