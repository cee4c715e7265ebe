"""Approach, reach/grasp/lift, placing: what the skills command, where the base goes, halting cancels motions."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from py_trees.common import Status

from executive.loader import build_tree, load_tree_text
from robots import load_robot
from robots.body import ArenaMap, Pose2D, Region
from skills.approach import ApproachBase
from skills.kinematics import grasp_frame_pose, pose_matrix
from skills.manipulation import Grasp, Holding, Lift, Reach
from skills.navigation import MoveBase
from skills.place import ApproachRegion, Place
from skills.placing import Held, held_object, spots
from skills.tabletop import distance_outside_table, to_record
from tests.skills.fakes import bb_get, bb_set, make_arena, make_context, make_info, setup_all, tick_until_done

TABLE = 0.72


def _rec(cls, xyz, size, axis=(1.0, 0.0)):
    return to_record(make_info(cls, "red", xyz, size=size, axis=axis), Pose2D(0.0, 0.0, 0.0))


@pytest.mark.parametrize("robot_name", ["hsr", "justina", "tiago"])
def test_approach_stands_outside_the_table_and_drives_there(robot_name):
    robot = load_robot(robot_name)
    ctx = make_context(robot)
    bb_set("/task/target", _rec("bowl", (0.85, -0.2, TABLE + 0.03), (0.15, 0.15, 0.065)))
    s = ApproachBase("approach")
    s.setup(context=ctx)
    assert tick_until_done(s, ctx) == Status.SUCCESS
    goal = ctx.body.of_kind("base")[-1].command["goal"]
    gap = distance_outside_table(ctx.arena, [goal.x, goal.y]) - robot.profile.base.footprint_radius
    assert gap >= s.params.clearance - 1e-3  # the footprint keeps its clearance from the table
    assert goal.x < 0.6  # on the robot's side of the table (its near edge is at x = 0.6)
    assert bb_get("/task/approach_pose") == [goal.x, goal.y, goal.yaw]
    assert ctx.body.pose == goal


def test_approach_fails_for_an_object_out_of_reach_from_the_robots_side():
    ctx = make_context(load_robot("hsr"))
    bb_set("/task/target", _rec("bowl", (1.35, 0.0, TABLE + 0.03), (0.15, 0.15, 0.065)))  # far side
    s = ApproachBase("approach", params=ApproachBase.Params(lateral_offsets=[0.0], standoffs=[0.0]))
    s.setup(context=ctx)
    assert tick_until_done(s, ctx) == Status.FAILURE
    assert "no base pose" in s.feedback_message
    assert not ctx.body.of_kind("base")


def _at_reach_pose(robot_name, cls="cutlery"):
    """A context with the robot where approach_base puts it for an object, the arm ready above the table as the
    pick subtree leaves it, and the object's record."""
    robot = load_robot(robot_name)
    ctx = make_context(robot)
    ctx.body.joints.update(robot.named_pose("pregrasp_high"))
    sizes = {"cutlery": (0.18, 0.02, 0.008), "glass": (0.074, 0.074, 0.115)}
    rec = _rec(cls, (0.8, 0.05, TABLE + sizes[cls][2] / 2), sizes[cls], axis=(0.0, 1.0))
    bb_set("/task/target", rec)
    a = ApproachBase("a")
    a.setup(context=ctx)
    ctx.body.pose = a.find_pose(rec)
    return robot, ctx, rec


@pytest.mark.parametrize("robot_name", ["hsr", "tiago"])
def test_reach_grasp_lift_command_the_planned_motions(robot_name):
    robot, ctx, rec = _at_reach_pose(robot_name)
    reach = Reach("reach")
    reach.setup(context=ctx)
    assert tick_until_done(reach, ctx) == Status.SUCCESS
    kinds = [m.kind for m in ctx.body.motions]
    assert kinds == ["gripper", "arm", "arm"]  # open, above the pre-grasp, slow approach
    slow = ctx.body.motions[2]
    assert slow.command["speed_scale"] == pytest.approx(reach.params.speed_scale)
    # the hand ends at the grasp: over the cutlery's centroid, finger tips just above the table
    hand = grasp_frame_pose(robot, ctx.body.joints)
    odom = ctx.body.pose
    hand_map = odom.transform_point(hand[:3, 3])
    assert np.allclose(hand_map[:2], [0.8, 0.05], atol=0.004)
    assert hand_map[2] > TABLE
    grasp = bb_get("/task/grasp")
    assert grasp["class"] == "cutlery" and not grasp["side_grasp"]
    g = Grasp("grasp")
    g.setup(context=ctx)
    assert tick_until_done(g, ctx) == Status.SUCCESS
    assert bb_get("/task/grasp_opening") == pytest.approx(ctx.body.close_to)
    lift = Lift("lift")
    lift.setup(context=ctx)
    assert tick_until_done(lift, ctx) == Status.SUCCESS
    top = odom.transform_point(grasp_frame_pose(robot, ctx.body.joints)[:3, 3])
    # straight up by the full height, or as far as the arm goes (HSR near its lift limit), never below 5 cm
    assert 0.05 - 0.005 <= top[2] - hand_map[2] <= lift.params.height + 0.005
    # then it draws the object back towards the robot (or stays over the grasp point when it cannot)
    to_robot = np.array([odom.x, odom.y]) - hand_map[:2]
    back = top[:2] - hand_map[:2]
    assert np.linalg.norm(back - (back @ to_robot) * to_robot / (to_robot @ to_robot)) < 0.005
    assert back @ to_robot >= -1e-3


def test_reach_brushes_a_standing_object_when_no_grasp_keeps_off_it():
    robot, ctx, rec = _at_reach_pose("tiago")
    glass = {**_rec("glass", (0.8, 0.05, TABLE + 0.06), (0.074, 0.074, 0.115)), "colour": "blue"}
    bb_set("/perception/objects", [rec, glass])  # a glass standing on the fork: every grasp's hand enters it
    reach = Reach("reach")
    reach.setup(context=ctx)
    assert tick_until_done(reach, ctx) == Status.SUCCESS
    hand = ctx.body.pose.transform_point(grasp_frame_pose(robot, ctx.body.joints)[:3, 3])
    assert np.allclose(hand[:2], [0.8, 0.05], atol=0.004), "the last resort: the grasp that brushes it"


def test_an_empty_close_fails_the_grasp_when_asked():
    robot, ctx, _ = _at_reach_pose("hsr")
    ctx.body.close_to = robot.profile.gripper.min_opening
    g = Grasp("grasp", params=Grasp.Params(fail_when_empty=True))
    g.setup(context=ctx)
    assert tick_until_done(g, ctx) == Status.FAILURE


def test_holding_fails_once_the_fingers_have_closed_on_nothing():
    robot = load_robot("hsr")
    ctx = make_context(robot)
    guard = Holding("holding")
    guard.setup(context=ctx)
    ctx.body.width = 0.012  # a fork between the fingers
    guard.tick_once()
    assert guard.status == Status.SUCCESS
    ctx.body.width = robot.profile.gripper.min_opening + 0.001  # it slipped out: the fingers closed
    guard.tick_once()
    assert guard.status == Status.FAILURE and "empty" in guard.feedback_message


GUARDED_DRIVE = """
name: guarded_drive
imports: [skills]
root:
  parallel:
    policy: success_on_selected
    selected: [Drive]
    synchronise: false
    children:
      - holding: {}
      - move_base: {name: Drive, dx: 1.0}
"""


@pytest.mark.parametrize("slips", [False, True])
def test_a_guarded_drive_stops_when_the_object_slips_out(slips):
    robot = load_robot("hsr")
    ctx = make_context(robot, auto_ticks=None)  # the drive runs until the test ends it
    ctx.body.width = 0.03
    tree = build_tree(load_tree_text(GUARDED_DRIVE))
    setup_all(tree.root, ctx)
    for _ in range(3):
        tree.root.tick_once()
    assert tree.root.status == Status.RUNNING
    drive = ctx.body.of_kind("base")[0]
    if slips:
        ctx.body.width = robot.profile.gripper.min_opening
    else:
        drive.succeed()
    tree.root.tick_once()
    assert tree.root.status == (Status.FAILURE if slips else Status.SUCCESS)
    assert drive.cancelled == slips  # a slip halts the drive; the robot stays still
    assert len(ctx.body.of_kind("base")) == 1


def test_halting_reach_cancels_the_arm_motion():
    robot, ctx, _ = _at_reach_pose("hsr")
    ctx.body.auto_ticks = None  # motions run until the test ends them
    reach = Reach("reach")
    reach.setup(context=ctx)
    reach.tick_once()
    ctx.body.motions[0].succeed()  # the gripper is open
    reach.tick_once()
    arm = ctx.body.of_kind("arm")[0]
    assert arm.status.value == "running"
    reach.stop(Status.INVALID)
    assert arm.cancelled


def _dishwasher_arena() -> ArenaMap:
    return ArenaMap(
        places={"dishwasher": Pose2D(0.0, 0.0, 0.0), "dishwasher_side": Pose2D(0.0, 2.0, 0.0)},
        table_height=TABLE,
        table_center=(5.0, 5.0),
        table_size=(0.8, 1.2),
        placing_regions={
            "lower_rack": Region(center=(0.5, 2.0, 0.45), size=(0.3, 0.4, 0.12)),  # beside the other place only
            "upper_rack": Region(center=(0.5, 0.0, 0.5), size=(0.25, 0.4, 0.1)),
            "basket": Region(center=(0.45, 0.1, 0.45), size=(0.14, 0.2, 0.12)),
        },
    )


def _holding(robot_name="hsr"):
    robot = load_robot(robot_name)
    ctx = make_context(robot, pose=Pose2D(0.0, 0.0, 0.0), arena=_dishwasher_arena())
    rot = robot.grasp_rotation([0, 0, -1], [0, 1, 0])
    free = rot.T @ np.array([0.0, 0.0, 1.0])
    res = robot.solve_ik(pose_matrix([0.45, 0.078, 0.62], rot), seed=robot.named_pose("home"), free_axis=free)
    assert res.success
    ctx.body.joints.update(res.joints)
    hand = grasp_frame_pose(robot, ctx.body.joints)
    closing = hand[:3, :3] @ np.asarray(robot.profile.grasp_closing_axis)
    # a 10 cm bowl held by its rim: its centre 4 cm from the hand along the closing axis
    centre = hand[:3, 3] + 0.04 * closing
    bb_set(
        "/task/grasp",
        {
            "class": "bowl",
            "hold_depth": 0.04,
            "position": hand[:3, 3].tolist(),
            "closing": closing.tolist(),
            "side_grasp": False,
        },
    )
    bb_set("/task/target", _rec("bowl", (centre[0], centre[1], TABLE + 0.03), (0.1, 0.1, 0.065)))
    ctx.body.width = 0.008
    return robot, ctx


@pytest.mark.parametrize("robot_name", ["tiago", "hsr"])
def test_place_uses_the_first_reachable_preferred_region_and_releases_low(robot_name):
    robot, ctx = _holding(robot_name)
    p = Place("place", params=Place.Params(preferences={"tableware": ["lower_rack", "upper_rack"]}))
    p.setup(context=ctx)
    assert tick_until_done(p, ctx) == Status.SUCCESS
    placement = bb_get("/task/placement")
    assert placement["region"] == "upper_rack"  # the lower rack is out of reach from here
    region = ctx.arena.placing_regions["upper_rack"]
    floor = region.center[2] - region.size[2] / 2
    # low: the bowl's bottom `release_gap` above the floor, or higher by what keeps the palm over the walls,
    # within `max_drop`
    bottom = placement["spot"][2] - 0.04 - floor
    assert p.params.release_gap - 1e-9 <= bottom <= p.params.max_drop + 1e-9
    if bottom > p.params.release_gap + 1e-9:
        walls = floor + region.size[2]
        assert placement["spot"][2] + p._palm == pytest.approx(walls + p.params.wall_clearance)
    kinds = [m.kind for m in ctx.body.motions]
    # HSR's arm cannot move the hand sideways when it points down: it steps the base first (whole-body IK)
    expected = (["base"] if robot_name == "hsr" else []) + ["arm", "arm", "gripper", "arm"]
    assert kinds == expected  # above, slow descent, open, back up
    assert "open" in ctx.body.motions[-2].command
    assert math.hypot(ctx.body.pose.x, ctx.body.pose.y) <= 0.4 * math.sqrt(2) + 1e-6


def test_place_tries_no_ik_for_spots_out_of_the_arms_reach(monkeypatch):
    robot, ctx = _holding("tiago")
    p = Place("place", params=Place.Params(preferences={"tableware": ["lower_rack"]}))  # 2 m to the left
    p.context, p._why = ctx, []
    calls = []
    real = type(robot).solve_ik
    monkeypatch.setattr(type(robot), "solve_ik", lambda self, *a, **k: calls.append(1) or real(self, *a, **k))
    held = held_object(bb_get("/task/grasp"), bb_get("/task/target"), 0.008)
    q = dict(ctx.body.joints)
    assert p.find(["lower_rack"], held, ctx.body.pose, q) is None
    assert p.find_with_base(["lower_rack"], held, ctx.body.pose, q) is None
    assert calls == []
    assert p._why == ["lower_rack: every free spot is out of the arm's reach from here"] * 2


def test_approach_region_drives_where_the_preferred_region_is_reachable():
    robot, ctx = _holding("tiago")
    a = ApproachRegion(
        "to the dishwasher", params=ApproachRegion.Params(preferences={"tableware": ["lower_rack", "upper_rack"]})
    )
    a.setup(context=ctx)
    assert tick_until_done(a, ctx) == Status.SUCCESS
    assert bb_get("/task/place_region") == "lower_rack"
    assert ctx.body.pose == ctx.arena.places["dishwasher_side"]


def test_placements_keep_object_and_fingers_inside_the_region_and_spread_out():
    region = Region(center=(0.5, 0.0, 0.3), size=(0.3, 0.4, 0.1))
    bowl = Held(box=(-0.03, 0.15, -0.075, 0.075), centre=(0.075, 0.0), hold_depth=0.04, side_grasp=False)
    first = spots(region, bowl, 0.0, [], (0.0, 0.0), margin=0.01)
    assert first
    for sp in first[:50]:
        c, s_ = math.cos(sp.turn), math.sin(sp.turn)
        rot = np.array([[c, -s_], [s_, c]])
        for corner in bowl.corners():
            x, y = sp.hand + rot @ corner
            assert 0.35 + 0.01 - 1e-9 <= x <= 0.65 - 0.01 + 1e-9 and -0.19 - 1e-9 <= y <= 0.19 + 1e-9
    used = [first[0].centre.tolist()]
    second = spots(region, bowl, 0.0, used, (0.0, 0.0), margin=0.01)[0]
    assert math.dist(second.centre, first[0].centre) >= 0.1 - 1e-9
    # a spoon 17 cm long fits a 23 x 15 cm basket only along its length: the hand turns to align it
    basket = Region(center=(0.5, 0.0, 0.3), size=(0.15, 0.232, 0.12))
    spoon = Held(box=(-0.025, 0.025, -0.085, 0.085), centre=(0.0, 0.0), hold_depth=0.04, side_grasp=False)
    fits = spots(basket, spoon, math.pi / 2, [], (0.0, 0.0), margin=0.01)
    # the fingers end up closing along x, across the basket, so the spoon lies along its 23 cm side
    assert fits and all(abs(math.cos(math.pi / 2 + sp.turn)) > 0.99 for sp in fits)
    assert not spots(basket, Held((-0.13, 0.13, -0.13, 0.13), (0.0, 0.0), 0.04, False), 0.0, [], (0, 0))


def test_in_a_rack_a_dish_may_go_onto_a_bowl_but_nothing_goes_onto_or_under_a_glass():
    rack = Region(center=(0.5, 0.0, 0.3), size=(0.26, 0.26, 0.12))  # deep enough to stack, too small to spread
    dish = Held(box=(-0.02, 0.2, -0.09, 0.09), centre=(0.09, 0.0), hold_depth=0.02, side_grasp=False, radius=0.09)
    glass = Held(box=(-0.04, 0.04, -0.05, 0.05), centre=(0.0, 0.0), hold_depth=0.03, side_grasp=True, radius=0.035)
    bowl_in = [[0.5, 0.0, 0.07, False, 0.31]]  # [x, y, radius, upright, top of its rim]
    glass_in = [[0.5, 0.0, 0.035, True]]
    assert any(sp.on_top and sp.rests_on == 0.31 for sp in spots(rack, dish, 0.0, bowl_in, (0.0, 0.0), margin=0.0))
    # a dish cannot go onto the glass, and this rack has no room beside it
    assert spots(rack, dish, 0.0, glass_in, (0.0, 0.0), margin=0.0) == []
    # in a rack 42 cm wide there is room beside the glass, and only there
    wide = Region(center=(0.5, 0.0, 0.3), size=(0.42, 0.42, 0.12))
    beside = spots(wide, dish, 0.0, glass_in, (0.0, 0.0), margin=0.0)
    assert beside and not any(sp.on_top for sp in beside)
    for sp in beside:
        assert math.dist(sp.centre, (0.5, 0.0)) >= 0.09 + 0.035 - 1e-9
    # a glass is never stood on a bowl: it goes beside it
    glass_spots = spots(rack, glass, 0.0, bowl_in, (0.0, 0.0), margin=0.0)
    assert glass_spots and not any(sp.on_top for sp in glass_spots)
    for sp in glass_spots:
        assert math.dist(sp.centre, (0.5, 0.0)) >= 0.07 + 0.035 - 1e-9


def test_move_base_stops_short_of_a_keep_out_area_and_may_always_move_away():
    robot = load_robot("hsr")  # footprint radius 0.215 m, so 0.265 m with the default clearance
    behind = ((-0.5, -0.5), (-0.1, -0.5), (-0.1, 0.5), (-0.5, 0.5))  # a dishwasher 0.35 m behind the base
    arena = replace(make_arena(), keep_out={"dishwasher": behind})

    def drive(x: float, dx: float):
        ctx = make_context(robot, pose=Pose2D(x, 0.0, 0.0), arena=arena)
        s = MoveBase("move", params=MoveBase.Params(dx=dx))
        s.setup(context=ctx)
        status = tick_until_done(s, ctx)
        moves = ctx.body.of_kind("base")
        return status, moves[-1].command["relative"][0] if moves else None

    status, dx = drive(0.25, -0.3)
    assert status == Status.SUCCESS and dx == pytest.approx(-0.075)  # 0.35 - 0.265 m of room, in 1.5 cm steps
    assert drive(0.25, 0.3) == (Status.SUCCESS, pytest.approx(0.3))
    assert drive(0.0, -0.2) == (Status.FAILURE, None)  # already too near: no room behind...
    assert drive(0.0, 0.2) == (Status.SUCCESS, pytest.approx(0.2))  # ...but it may drive away
