"""perceive_table and the run's perception model: the override, objects of colours the model does not know."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from py_trees.common import Status

from robots import load_robot
from robots.body import Pose2D
from skills.perceive import (
    MODEL_KEY,
    UNKNOWN_KEY,
    PerceiveTable,
    merge_views,
    same_object,
    unknown_colour_warnings,
)
from skills.tabletop import to_record
from tests.skills.fakes import ScriptedPerception, bb_get, make_context, make_info, tick_until_done


def unknown(cls: str, hue: str, xyz):
    return replace(make_info(cls, "unknown", xyz), hue=hue)


def test_the_run_model_replaces_the_profile_one_but_not_a_node_parameter():
    robot = load_robot("hsr")
    ctx = make_context(robot)
    s = PerceiveTable("perceive")
    s.setup(context=ctx)
    assert s.model_name() == robot.profile.camera.perception_model
    ctx.shared[MODEL_KEY] = "/models/mine.yaml"
    assert s.model_name() == "/models/mine.yaml"
    pinned = PerceiveTable("perceive", params=PerceiveTable.Params(model="synthetic"))
    pinned.setup(context=ctx)
    assert pinned.model_name() == "synthetic"


def test_objects_of_unknown_colours_are_kept_with_their_hue_and_make_one_warning():
    robot = load_robot("hsr")
    frames = [
        [unknown("dish", "yellow", (0.6, -0.1, 0.74)), make_info("bowl", "red", (0.7, 0.2, 0.76))],
        [unknown("dish", "yellow", (0.61, -0.1, 0.74)), unknown("glass", "purple", (0.8, 0.1, 0.8))],
    ]
    ctx = make_context(robot, perception=ScriptedPerception(list(frames)))
    for _ in range(len(frames)):  # two looks: the yellow dish is seen twice, counted once
        s = PerceiveTable("perceive")
        s.setup(context=ctx)
        assert tick_until_done(s, ctx) == Status.SUCCESS
    objs = bb_get("/perception/objects")
    assert {(o["colour"], o["hue"]) for o in objs} == {("unknown", "yellow"), ("unknown", "purple")}
    assert ctx.shared[UNKNOWN_KEY] == {"yellow": 1, "purple": 1}  # the most one look saw, per hue
    (warning,) = unknown_colour_warnings(ctx.shared, "pgdc2018")
    assert "2 object(s)" in warning and "purple" in warning and "yellow" in warning and "pgdc2018" in warning
    assert "--perception-model auto" in warning
    assert unknown_colour_warnings({}) == []


def test_an_unknown_colour_view_and_a_coloured_view_of_one_object_merge_into_the_coloured_one():
    odom = Pose2D(0.0, 0.0, 0.0)
    a = to_record(unknown("bowl", "white", (0.7, 0.1, 0.76)), odom)
    b = to_record(make_info("bowl", "white", (0.72, 0.1, 0.76)), odom)
    far = to_record(make_info("bowl", "red", (0.95, 0.4, 0.76)), odom)
    assert same_object(a, b, 0.08, 0.02) and not same_object(b, far, 0.08, 0.02)

    class Frame:
        class intrinsics:
            width, height, cx, cy = 640, 480, 320.0, 240.0

    merged = merge_views([a], [b, far], Frame(), 0.08)
    assert len(merged) == 2
    assert [m["colour"] for m in merged if np.hypot(m["centroid"][0] - 0.71, m["centroid"][1] - 0.1) < 0.05] == [
        "white"
    ]
