"""`place` keeps the held object out of the dishwasher while its base steps to reach a region."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robots import load_robot
from robots.body import ArenaMap, Pose2D, Region
from skills.clearance import arm_clear_of_boxes, dishwasher_boxes_by_name
from skills.kinematics import grasp_frame_pose, pose_matrix
from skills.place import Place
from tests.skills.fakes import make_context


def _arena(region: Region) -> ArenaMap:
    return ArenaMap(
        places={"dishwasher": Pose2D(0.0, 0.0, 0.0)},
        table_height=0.72,
        table_center=(3.0, 0.0),
        table_size=(0.8, 1.2),
        placing_regions={"upper_rack": region},
    )


@pytest.fixture(scope="module")
def hsr():
    return load_robot("hsr")


def _hand_ahead(robot, height: float) -> dict:
    """HSR joints with the hand pointing down 0.45 m ahead of the base at `height`."""
    rot = robot.grasp_rotation([0, 0, -1], [0, 1, 0])
    res = robot.solve_ik(
        pose_matrix([0.45, 0.08, height], rot), seed=robot.named_pose("home"), free_axis=rot.T @ [0.0, 0.0, 1.0]
    )
    assert res.success
    return {**robot.named_pose("home"), **res.joints}


def _planner(robot, region: Region) -> tuple[Place, object]:
    ctx = make_context(robot, pose=Pose2D(0.0, 0.0, 0.0), arena=_arena(region))
    place = Place("place")
    place.setup(context=ctx)
    return place, ctx


def test_a_clear_base_move_needs_no_arm_motion(hsr):
    q = _hand_ahead(hsr, 0.6)
    place, _ = _planner(hsr, Region(center=(-1.0, 0.0, 0.3), size=(0.3, 0.3, 0.2)))  # behind the robot
    assert place.clear_for_base_move(q, Pose2D(0.0, 0.0, 0.0), Pose2D(0.0, 0.2, 0.0)) == []


def test_a_base_move_sweeping_the_hand_into_a_rack_first_lifts_it_above(hsr):
    q = _hand_ahead(hsr, 0.5)
    hand = grasp_frame_pose(hsr, q)[:3, 3]
    # a rack beside the hand: stepping left drives the hand into it
    region = Region(center=(hand[0], hand[1] + 0.35, 0.42), size=(0.3, 0.3, 0.1))
    place, _ = _planner(hsr, region)
    start, goal = Pose2D(0.0, 0.0, 0.0), Pose2D(0.0, 0.3, 0.0)
    boxes = list(dishwasher_boxes_by_name(place.arena).values())
    assert not arm_clear_of_boxes(hsr, q, Pose2D(0.0, 0.3, 0.0), boxes)
    lift = place.clear_for_base_move(q, start, goal)
    assert lift
    top = grasp_frame_pose(hsr, {**q, **lift[-1]})[2, 3]
    assert top == pytest.approx(region.center[2] + region.size[2] / 2 + 0.05 + place.params.side_clearance, abs=2e-3)
    for t in np.linspace(0.0, 1.0, 7):
        pose = Pose2D(0.0, 0.3 * t, 0.0)
        assert arm_clear_of_boxes(hsr, {**q, **lift[-1]}, pose, boxes)


def test_no_safe_base_move_when_the_hand_cannot_rise_above_the_dishwasher(hsr):
    q = _hand_ahead(hsr, 0.6)
    hand = grasp_frame_pose(hsr, q)[:3, 3]
    tall = Region(center=(hand[0], hand[1] + 0.35, 1.0), size=(0.3, 0.3, 1.2))  # reaches 1.6 m: out of reach
    place, _ = _planner(hsr, tall)
    assert place.clear_for_base_move(q, Pose2D(0.0, 0.0, 0.0), Pose2D(0.0, 0.3, math.radians(5))) is None
