"""Placing gently enough for the referee (a fall of at most 5 cm): the pitched glass grasp, stacking a dish on a
bowl's rim, leaving room for what is still on the table, gentle releases before drops."""

from __future__ import annotations

import math

import numpy as np
import pytest

from executive.skill import SkillContext
from robots import load_robot
from robots.body import ArenaMap, Pose2D, Region
from skills.grasping import GraspGeometry, for_robot, plan_grasp
from skills.place import Place
from skills.placing import STACK_OFFSET, Coming, Held, held_object, room_left, spots
from skills.tabletop import to_record
from tests.skills.fakes import make_info

TABLE = 0.72
BASE = Pose2D(0.25, 0.0, 0.0)
# the lower rack's placing region of the 2018 setup (map frame): 27 cm across, 40 cm deep, 12 cm walls
LOWER = Region(center=(0.0205, -1.108, 0.22), size=(0.269, 0.404, 0.12))


def test_a_pitched_glass_grasp_comes_down_towards_the_glass_with_the_fingers_level():
    rec = to_record(
        make_info("glass", "red", (0.75, 0.2, TABLE + 0.055), size=(0.074, 0.074, 0.115)), Pose2D(0.0, 0.0, 0.0)
    )
    pitch = math.radians(45.0)
    plan = plan_grasp(rec, BASE, TABLE, GraspGeometry(glass_pitch=pitch), tip_depth=0.03)
    toward = np.array([0.75 - BASE.x, 0.2 - BASE.y])
    toward /= np.linalg.norm(toward)
    assert plan.approach[2] == pytest.approx(-math.sin(pitch))
    assert np.allclose(plan.approach[:2] / np.linalg.norm(plan.approach[:2]), toward)
    assert abs(plan.closing[2]) < 1e-9 and abs(float(plan.closing @ plan.approach)) < 1e-9  # level, across it
    assert plan.side_grasp  # still held from the side: upright, free to turn about the vertical
    assert plan.paper_angles() == pytest.approx((0.0, pitch, math.pi / 2))
    # the pre-grasp is up and back along the line, the grasp where the level one is
    level = plan_grasp(rec, BASE, TABLE, GraspGeometry(), tip_depth=0.03)
    assert np.allclose(plan.position, level.position)
    assert plan.pregrasp[2] > plan.position[2] + 0.05


def test_a_robot_profile_gives_its_hand_numbers_and_a_tree_keeps_its_own():
    for name in ("hsr", "justina", "tiago"):
        profile = load_robot(name).profile
        geo = for_robot(GraspGeometry(), profile)  # every number a profile gives is a GraspGeometry field
        for key, value in profile.grasp_geometry.items():
            assert getattr(geo, key) == value
    tiago = load_robot("tiago").profile
    assert for_robot(GraspGeometry(), tiago).glass_pitch > 0.0
    assert for_robot(GraspGeometry(glass_pitch=0.0), tiago).glass_pitch == 0.0  # the tree set it


def _dish(radius=0.12) -> Held:
    # grasped at the near rim: the centre 10.5 cm along the closing axis
    return Held((-0.017, 2 * radius - 0.017, -radius, radius), (radius - 0.017, 0.0), 0.04, False, radius=radius)


def test_a_dish_goes_centred_onto_a_bowl_no_wider_than_it_and_rests_on_its_rim():
    bowl = [0.02, -1.1, 0.075, False, 0.225]  # [x, y, radius, upright, top]
    ranked = spots(LOWER, _dish(), 0.0, [bowl], (0.15, -0.5), margin=0.01, step=0.015)
    on = [s for s in ranked if s.on_top]
    assert on and not [s for s in ranked if not s.on_top]  # no room beside the bowl: only on it
    for s in on:
        assert math.dist(s.centre, bowl[:2]) <= STACK_OFFSET + 1e-9
        assert s.rests_on == pytest.approx(0.225)
    # not onto a bowl whose rim height is unknown, nor onto a glass, nor in a shallow tray
    assert spots(LOWER, _dish(), 0.0, [bowl[:4]], (0.15, -0.5), margin=0.01) == []
    assert spots(LOWER, _dish(), 0.0, [[0.02, -1.1, 0.037, True, 0.3]], (0.15, -0.5), margin=0.01) == []
    tray = Region(center=(0.02, -1.1, 0.88), size=(0.392, 0.292, 0.05))
    assert not any(s.on_top for s in spots(tray, _dish(0.09), 0.0, [[0.02, -1.1, 0.075, False, 0.9]], (0, 0)))
    # a bowl does not go onto a dish wider than itself
    small = Held((-0.015, 0.135, -0.075, 0.075), (0.06, 0.0), 0.04, False, radius=0.075)
    assert not any(s.on_top for s in spots(LOWER, small, 0.0, [[0.02, -1.1, 0.12, False, 0.19]], (0.15, -0.5)))


def test_room_left_counts_the_tableware_still_to_come_that_fits():
    bowl, dish = Coming(0.075), Coming(0.12)
    assert room_left(LOWER, [], [bowl, dish])[0] == 2  # the dish onto the bowl
    # a glass in a front corner leaves room for both, one in the middle of the rack for the bowl only
    corner = [[0.09, -0.95, 0.037, True, None]]
    middle = [[0.02, -1.1, 0.037, True, None]]
    assert room_left(LOWER, corner, [bowl, dish])[0] == 2
    assert room_left(LOWER, middle, [bowl, dish])[0] == 1
    # a bowl off the middle leaves no room for a dish, on it or beside it
    assert room_left(LOWER, [[-0.03, -1.1, 0.075, False, 0.225]], [dish])[0] == 0
    assert room_left(LOWER, [[0.02, -1.1, 0.075, False, 0.225]], [dish])[0] == 1
    # a bowl near the front, off the middle: the dish would fit only at the far back, 2 cm clear of it
    front = [[-0.017, -0.99, 0.074, False, 0.225]]
    assert room_left(LOWER, front, [Coming(0.1185)]) == (0, 0.0)
    assert room_left(LOWER, front, [Coming(0.1185)], gap=0.0)[0] == 1
    # nearer to the robot is better: the dish on a centred bowl is nearer than beside it at the back
    centred = [[0.02, -1.05, 0.074, False, 0.225]]
    n, far = room_left(LOWER, centred, [Coming(0.1185)], near=(0.15, -0.5))
    assert n == 1 and far == pytest.approx(math.dist((0.02, -1.05), (0.15, -0.5)) - 0.1185)


def test_cutlery_seen_short_takes_its_least_length_about_the_grasp_point():
    grasp = {"closing": [0.0, 1.0, 0.0], "position": [0.0, 0.0, 0.9], "hold_depth": 0.03}
    fork = {"class": "cutlery", "centroid": [0.01, 0.0, 0.9], "length": 0.12, "width": 0.02, "axis": [1.0, 0.0]}
    seen = held_object(grasp, fork, 0.01)
    least = held_object(grasp, fork, 0.01, min_length=0.19)
    g0, g1 = least.box[2], least.box[3]  # g runs along the fork here (across the closing axis)
    assert seen.box[3] - seen.box[2] == pytest.approx(0.12)
    assert g0 <= -0.095 + 1e-9 and g1 >= 0.095 - 1e-9


def _planner() -> Place:
    regions = {"lower_rack": LOWER, "upper_rack": Region(center=(0.15, -1.408, 0.53), size=(0.528, 0.164, 0.1))}
    arena = ArenaMap(
        places={}, table_height=TABLE, table_center=(1.5, 0.0), table_size=(0.8, 1.2), placing_regions=regions
    )
    p = Place("place")
    p.context = SkillContext(body=None, clock=None, robot=None, arena=arena)
    return p


def test_every_gentle_release_is_tried_before_any_the_object_would_fall_from():
    p = _planner()
    glass = Held((-0.05, 0.05, -0.06, 0.06), (0.0, 0.0), 0.075, True, radius=0.037)
    pairs = p._heights(["upper_rack", "lower_rack"], glass)
    regions = p.context.arena.placing_regions
    falls = [z - glass.hold_depth - (regions[n].center[2] - regions[n].size[2] / 2) for n, z in pairs]
    gentle = [f <= p.params.max_drop + 1e-9 for f in falls]
    assert gentle[:2] == [True, True] and not any(gentle[2:])  # both regions' gentle ones, then the drops
    assert [n for n, _ in pairs[:2]] == ["upper_rack", "lower_rack"]
    assert p._heights(["upper_rack", "lower_rack"], glass, gentle_only=True) == pairs[:2]


def test_a_dish_stacked_on_a_bowl_is_let_go_above_the_bowls_rim():
    p = _planner()
    floor = LOWER.center[2] - LOWER.size[2] / 2
    z = floor + 0.04 + p.params.release_gap  # over the floor
    on = spots(LOWER, _dish(), 0.0, [[0.02, -1.1, 0.075, False, floor + 0.065]], (0.15, -0.5), margin=0.01)[0]
    assert p._release_z("lower_rack", on, z) == pytest.approx(z + 0.065)
    free = spots(LOWER, _dish(), 0.0, [], (0.15, -0.5), margin=0.01)[0]
    assert p._release_z("lower_rack", free, z) == z
