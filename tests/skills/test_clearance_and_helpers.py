"""Keeping the arm off the table and out of the dishwasher; carrying; the small helper skills."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from py_trees.common import Status

from robots import load_robot
from robots.body import Pose2D, Region
from skills.clearance import (
    arm_clear_of_boxes,
    arm_points,
    dishwasher_boxes_by_name,
    hits_table,
    leg_samples,
    object_boxes,
    path_clear,
    safe_transit,
)
from skills.helpers import MoveArm
from skills.kinematics import arm_waypoint, grasp_frame_pose, hand_corner_points, pose_matrix, transit
from skills.manipulation import Carry, transit_over_objects
from skills.navigation import NavigateTo
from skills.placing import carried_points
from skills.select import UpdateTarget
from skills.tabletop import to_record
from tests.skills.fakes import bb_get, bb_set, make_arena, make_context, make_info, tick_until_done


def test_hits_table_sees_points_in_the_top_slab_only():
    arena = make_arena()  # table 0.8 x 1.2 centred at (1, 0), top at 0.72
    assert hits_table(arena, np.array([[1.0, 0.0, 0.70]]), 0.03)
    assert not hits_table(arena, np.array([[1.0, 0.0, 0.80]]), 0.03)  # above it
    assert not hits_table(arena, np.array([[0.3, 0.0, 0.70]]), 0.03)  # beside it
    assert not hits_table(arena, np.array([[1.0, 0.0, 0.10]]), 0.03)  # under it, near the floor


def test_safe_transit_finds_a_way_clear_of_the_table_or_says_there_is_none():
    robot = load_robot("tiago")
    arena = make_arena()  # the table's near edge at x = 0.6
    home, ready = robot.named_pose("home"), robot.named_pose("pregrasp_high")
    near = Pose2D(0.6 - 0.35, 0.0, 0.0)  # the table place: TIAGo's elbow swings out over the edge
    assert not path_clear(robot, home, transit(robot, home, ready), near, arena)
    assert safe_transit(robot, home, ready, near, arena) is None  # no way found: it says so
    # 20 cm further back the straight transit still brushes the table, but a detour keeps off it
    back = Pose2D(0.6 - 0.55, 0.0, 0.0)
    assert not path_clear(robot, home, transit(robot, home, ready), back, arena)
    path = safe_transit(robot, home, ready, back, arena)
    assert path is not None and len(path) > len(transit(robot, home, ready))
    assert path_clear(robot, home, path, back, arena)
    assert all(abs(path[-1][j] - v) < 1e-4 for j, v in arm_waypoint(robot, ready).items())
    far = Pose2D(0.6 - 0.65, 0.0, 0.0)  # 30 cm further back the straight transit is clear, and taken
    assert path_clear(robot, home, transit(robot, home, ready), far, arena)
    path = safe_transit(robot, home, ready, far, arena)
    assert path is not None and path_clear(robot, home, path, far, arena)
    assert all(abs(path[-1][j] - v) < 1e-4 for j, v in arm_waypoint(robot, ready).items())


def test_finger_tips_in_the_table_count_though_every_link_origin_is_above_it():
    robot = load_robot("tiago")  # its finger tips reach 3.5 cm below the grasp frame
    arena = make_arena()
    rot = robot.grasp_rotation([0, 0, -1], [0, 1, 0])
    odom = Pose2D(0.0, 0.0, 0.0)
    for height, clear in ((0.02, False), (0.05, True)):
        res = robot.solve_ik(
            pose_matrix([0.8, -0.2, arena.table_height + height], rot), seed=robot.named_pose("pregrasp_high")
        )
        assert res.success
        q = {**robot.named_pose("home"), **res.joints}
        assert not hits_table(arena, arm_points(robot, q, odom), 0.0)
        assert path_clear(robot, q, [arm_waypoint(robot, q)], odom, arena, margin=0.0) is clear


def test_object_boxes_span_a_record_along_the_tables_sides_from_its_top_up():
    arena = make_arena()  # top at 0.72
    fork = {"centroid": [1.0, 0.1, 0.73], "size": [0.16, 0.04, 0.01], "height": 0.012}
    ((lo, hi),) = object_boxes([fork], arena, margin=0.02)
    assert np.allclose(lo, [0.90, 0.06, 0.72]) and np.allclose(hi, [1.10, 0.14, 0.752])
    ((lo, hi),) = object_boxes([fork], replace(arena, table_yaw=math.pi / 2), margin=0.0)  # the sides turned
    assert np.allclose(lo[:2], [0.98, 0.02]) and np.allclose(hi[:2], [1.02, 0.18])


def test_a_transit_through_an_object_is_refused_and_one_goes_over_it():
    robot = load_robot("tiago")
    arena, odom = make_arena(), Pose2D(0.0, 0.0, 0.0)
    ready = {**robot.named_pose("home"), **robot.named_pose("pregrasp_high")}
    res = robot.solve_ik(pose_matrix([0.54, 0.0, 0.87], robot.grasp_rotation([1, 0, 0], [0, 1, 0])), seed=ready)
    assert res.success
    side = {**ready, **res.joints}  # the hand turned for a side grasp, above a pre-grasp
    plain = transit(robot, ready, side)
    samples = list(leg_samples(ready, plain, 0.05))
    corners = hand_corner_points(robot, samples[len(samples) // 2])
    low = corners[corners[:, 2].argmin()]  # where the hand sweeps half way: a tall object stands there
    box = object_boxes([{"centroid": low, "size": [0.03, 0.03, 0.0], "height": low[2] - 0.71}], arena, 0.0)
    assert path_clear(robot, ready, plain, odom, arena)
    assert not path_clear(robot, ready, plain, odom, arena, objects=box)
    over = transit_over_objects(robot, ready, side, odom, arena, box, rise=0.12)
    assert over != plain and path_clear(robot, ready, over, odom, arena, objects=box)
    assert all(abs(over[-1][j] - v) < 1e-4 for j, v in arm_waypoint(robot, side).items())


def test_arm_points_follow_the_base():
    robot = load_robot("hsr")
    q = robot.named_pose("pregrasp_high")
    a = arm_points(robot, q, Pose2D(0.0, 0.0, 0.0))
    b = arm_points(robot, q, Pose2D(1.0, 2.0, np.pi / 2))
    assert np.allclose(b[:, 0], 1.0 - a[:, 1]) and np.allclose(b[:, 1], 2.0 + a[:, 0])
    assert np.allclose(a[:, 2], b[:, 2])


def test_the_hand_may_enter_the_target_region_but_not_the_others():
    robot = load_robot("hsr")
    arena = make_arena()
    arena.placing_regions = {"rack": Region((0.5, 0.08, 0.2), (0.4, 0.4, 0.12))}
    boxes = dishwasher_boxes_by_name(arena)
    rot = robot.grasp_rotation([0, 0, -1], [0, 1, 0])
    res = robot.solve_ik(
        pose_matrix([0.45, 0.078, 0.3], rot),
        seed=robot.named_pose("pregrasp_high"),
        free_axis=rot.T @ np.array([0.0, 0.0, 1.0]),
    )
    assert res.success
    q = {**robot.named_pose("home"), **res.joints}
    odom = Pose2D(0.0, 0.0, 0.0)
    assert arm_clear_of_boxes(robot, q, odom, list(boxes.values()), (boxes["rack"],))
    assert not arm_clear_of_boxes(robot, q, odom, list(boxes.values()), ())


def test_a_plate_hanging_from_the_hand_counts_against_the_other_racks():
    robot = load_robot("hsr")
    arena = make_arena()
    arena.placing_regions = {
        "rack": Region((0.5, 0.08, 0.2), (0.4, 0.4, 0.12)),
        "upper": Region((0.5, -0.35, 0.5), (0.4, 0.3, 0.1)),  # its box: floor to 0.55 m, y -0.5 to -0.2
    }
    boxes = dishwasher_boxes_by_name(arena)
    rot = robot.grasp_rotation([0, 0, -1], [0, 1, 0])
    res = robot.solve_ik(pose_matrix([0.45, 0.078, 0.3], rot), seed=robot.named_pose("pregrasp_high"))
    assert res.success
    q = {**robot.named_pose("home"), **res.joints}
    g = grasp_frame_pose(robot, q)
    plate = {"class": "dish", "radius": 0.15, "height": 0.02}
    # held by its rim over the rack, the plate reaches 21 cm towards the upper rack: 2 cm into its box
    grasp = {"object_offset": g[:3, :3].T @ (np.array([0.45, -0.06, 0.29]) - g[:3, 3]), "rotation_base": g[:3, :3]}
    carried = carried_points(grasp, plate)
    level = carried @ g[:3, :3].T
    assert np.ptp(level[:12, 2]) < 1e-9 and np.isclose(level[0, 2] - level[12, 2], 0.02)
    odom, every, own = Pose2D(0.0, 0.0, 0.0), list(boxes.values()), (boxes["rack"],)
    assert arm_clear_of_boxes(robot, q, odom, every, own)
    assert not arm_clear_of_boxes(robot, q, odom, every, own, carried=carried)
    assert arm_clear_of_boxes(robot, q, odom, [boxes["rack"]], own, carried=carried)  # no upper rack
    assert len(carried_points(grasp, {"class": "cutlery", "radius": 0.1})) == 0


def test_carry_keeps_the_hand_turned_as_it_was_and_brings_it_close():
    robot = load_robot("tiago")
    ctx = make_context(robot)
    rot = robot.grasp_rotation([0, 0, -1], [0, 1, 0])
    res = robot.solve_ik(pose_matrix([0.75, -0.1, 0.9], rot), seed=robot.named_pose("pregrasp_high"))
    assert res.success
    ctx.body.joints.update(res.joints)
    before = grasp_frame_pose(robot, ctx.body.joints)
    c = Carry("carry")
    c.setup(context=ctx)
    assert tick_until_done(c, ctx) == Status.SUCCESS
    after = grasp_frame_pose(robot, ctx.body.joints)
    assert after[2, 2] == pytest.approx(before[2, 2], abs=0.02)  # still pointing down
    assert after[0, 3] < before[0, 3] - 0.1  # closer to the body
    reach = np.max(np.hypot(*arm_points(robot, ctx.body.joints, Pose2D(0, 0, 0))[:, :2].T))
    assert reach < 0.75


def test_move_arm_backs_off_when_the_arm_cannot_clear_the_table_from_here():
    robot = load_robot("tiago")
    arena = make_arena()
    ctx = make_context(robot, pose=Pose2D(0.6 - robot.profile.base.footprint_radius - 0.02, 0.0, 0.0), arena=arena)
    m = MoveArm("ready", params=MoveArm.Params(pose="pregrasp_high", back_off=0.3))
    m.setup(context=ctx)
    assert tick_until_done(m, ctx) == Status.SUCCESS
    kinds = [x.kind for x in ctx.body.motions]
    assert kinds == ["base", "arm"]  # it had to make room: the base moved back before the arm moved
    assert ctx.body.of_kind("base")[0].command["relative"][0] == pytest.approx(-0.3)
    # with room already, the arm moves at once
    ctx2 = make_context(robot, pose=Pose2D(-0.1, 0.0, 0.0), arena=arena)
    m2 = MoveArm("ready", params=MoveArm.Params(pose="pregrasp_high", back_off=0.3))
    m2.setup(context=ctx2)
    assert tick_until_done(m2, ctx2) == Status.SUCCESS
    assert [x.kind for x in ctx2.body.motions] == ["arm"]


def test_move_arm_fails_rather_than_sweep_through_the_table():
    robot = load_robot("tiago")
    ctx = make_context(robot, pose=Pose2D(0.6 - robot.profile.base.footprint_radius - 0.02, 0.0, 0.0))
    m = MoveArm("ready", params=MoveArm.Params(pose="pregrasp_high"))  # no backing off allowed
    m.setup(context=ctx)
    assert tick_until_done(m, ctx) == Status.FAILURE
    assert "keeps the arm off the table" in m.feedback_message and ctx.body.motions == []


def test_navigate_to_takes_the_place_from_the_blackboard_when_given():
    robot = load_robot("hsr")
    ctx = make_context(robot)
    bb_set("/navigation/to", "dishwasher")
    n = NavigateTo("go", params=NavigateTo.Params(place="exit"), keys={"to": "/navigation/to"})
    n.setup(context=ctx)
    assert tick_until_done(n, ctx) == Status.SUCCESS
    assert ctx.body.pose == ctx.arena.places["dishwasher"]
    bad = NavigateTo("go", params=NavigateTo.Params(place="kitchen"), keys={"to": "/nowhere"})
    bad.setup(context=ctx)
    assert tick_until_done(bad, ctx) == Status.FAILURE and "no place 'kitchen'" in bad.feedback_message


def test_update_target_accepts_a_new_class_of_the_same_colour_and_can_keep_the_old_one():
    ctx = make_context(load_robot("hsr"))
    old = to_record(make_info("glass", "blue", (0.9, 0.1, 0.78)), Pose2D(0, 0, 0))
    relabelled = to_record(make_info("cutlery", "blue", (0.92, 0.1, 0.75)), Pose2D(0, 0, 0))
    u = UpdateTarget("u")
    u.setup(context=ctx)
    bb_set("/task/target", old)
    bb_set("/perception/objects", [relabelled])
    assert tick_until_done(u, ctx) == Status.SUCCESS
    assert bb_get("/task/target")["class"] == "cutlery"
    keep = UpdateTarget("k", params=UpdateTarget.Params(keep_if_missing=True))
    keep.setup(context=ctx)
    bb_set("/task/target", old)
    bb_set("/perception/objects", [])
    assert tick_until_done(keep, ctx) == Status.SUCCESS
    assert bb_get("/task/target")["class"] == "glass"
