"""Class-specific grasps: orientations (the paper's §III-A), positions, and reach plans on the real robots."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest

from robots import load_robot
from robots.body import Pose2D
from skills.approach import ApproachBase
from skills.grasping import GraspGeometry, plan_grasp
from skills.kinematics import finger_tip_depth, grasp_frame_pose
from skills.reaching import plan_reach
from skills.tabletop import to_record
from tests.skills.fakes import make_context, make_info
from world import tableware

TABLE = 0.72
BASE = Pose2D(0.25, 0.0, 0.0)
GEO = GraspGeometry()
SIZES = {
    "glass": (0.074, 0.074, 0.115),
    "dish": (0.24, 0.24, 0.028),
    "bowl": (0.15, 0.15, 0.065),
    "cutlery": (0.18, 0.02, 0.008),
}


def _record(cls, colour, xyz, **kw):
    return to_record(make_info(cls, colour, xyz, **kw), Pose2D(0.0, 0.0, 0.0))


def test_glass_is_taken_from_the_side_parallel_to_the_table_with_yaw_90():
    rec = _record("glass", "red", (0.75, 0.2, TABLE + 0.055), size=(0.074, 0.074, 0.115))
    plan = plan_grasp(rec, BASE, TABLE, GEO, tip_depth=0.03)
    assert abs(plan.approach[2]) < 1e-9 and abs(plan.closing[2]) < 1e-9  # both in the table plane
    toward = np.array([0.75 - BASE.x, 0.2 - BASE.y, 0.0])
    assert np.allclose(plan.approach, toward / np.linalg.norm(toward))  # straight at the glass from the robot
    assert abs(float(plan.closing @ plan.approach)) < 1e-9
    assert plan.paper_angles() == (0.0, 0.0, math.pi / 2)
    assert np.allclose(plan.position[:2], [0.75, 0.2])  # at its centroid
    assert TABLE + GEO.glass_min_height <= plan.position[2] <= TABLE + GEO.glass_max_height  # a safe height
    # the pre-grasp is back along the same horizontal line
    assert np.allclose(plan.pregrasp[2], plan.position[2])
    assert np.allclose(plan.position - plan.pregrasp, GEO.side_pregrasp_distance * plan.approach)


@pytest.mark.parametrize("cls", ["dish", "bowl"])
def test_dish_and_bowl_are_taken_from_above_at_the_rim_nearest_the_robot(cls):
    size = (0.24, 0.24, 0.028) if cls == "dish" else (0.15, 0.15, 0.065)
    centre = np.array([0.9, -0.3])
    rec = _record(cls, "blue", (centre[0], centre[1], TABLE + size[2] / 2), size=size)
    plan = plan_grasp(rec, BASE, TABLE, GEO, tip_depth=0.03)
    assert np.allclose(plan.approach, [0, 0, -1])  # top-down
    to_robot = np.array([BASE.x, BASE.y]) - centre
    to_robot /= np.linalg.norm(to_robot)
    roll, pitch, yaw = plan.paper_angles()
    assert (pitch, yaw) == (0.0, 0.0)
    # the pads' gap runs along the rim: the roll is the rim's tangent there, a quarter turn from the direction to
    # the robot (up to the gripper's half-turn symmetry)
    tangent = math.atan2(to_robot[1], to_robot[0]) + math.pi / 2
    assert math.isclose(math.cos(2 * (roll - tangent)), 1.0, abs_tol=1e-9)
    rim = centre + (size[0] / 2 - GEO.rim_inset) * to_robot
    assert np.allclose(plan.position[:2], rim)  # the rim point nearest the robot
    assert np.allclose(plan.closing[:2], -to_robot) or np.allclose(plan.closing[:2], to_robot)  # across the rim
    # the pre-grasp is straight above, and the finger tips stay above the table
    assert np.allclose(plan.pregrasp, plan.position + [0, 0, GEO.pregrasp_distance])
    assert plan.position[2] - 0.03 >= TABLE


@pytest.mark.parametrize("angle", [0.0, 0.5, -1.2, 2.0])
def test_cutlery_is_taken_from_above_with_roll_along_its_principal_axis(angle):
    e = (math.cos(angle), math.sin(angle))
    rec = _record("cutlery", "green", (0.8, 0.1, TABLE + 0.004), size=(0.18, 0.02, 0.008), axis=e)
    plan = plan_grasp(rec, BASE, TABLE, GEO, tip_depth=0.03)
    assert np.allclose(plan.approach, [0, 0, -1])
    assert abs(float(plan.closing[:2] @ np.array(e))) < 1e-9  # fingers close across the axis
    roll = plan.paper_angles()[0]
    expected = math.atan2(e[1], e[0])  # the paper's equation (1), up to the gripper's half-turn symmetry
    assert math.isclose(math.cos(2 * (roll - expected)), 1.0, abs_tol=1e-9)
    assert np.allclose(plan.position[:2], [0.8, 0.1])  # at its centroid (here also the middle of its length)
    assert plan.position[2] == pytest.approx(TABLE + 0.03 + GEO.tip_clearance)


def test_cutlery_propped_on_something_is_closed_on_around_its_middle_not_at_the_table():
    flat = _record("cutlery", "green", (0.8, 0.1, TABLE + 0.006), size=(0.17, 0.03, 0.012))
    propped = _record("cutlery", "green", (0.8, 0.1, TABLE + 0.018), size=(0.13, 0.1, 0.034))  # against a plate
    assert flat["height"] <= GEO.cutlery_propped_height < propped["height"]
    low = plan_grasp(flat, BASE, TABLE, GEO, tip_depth=0.03).position[2]
    high = plan_grasp(propped, BASE, TABLE, GEO, tip_depth=0.03).position[2]
    assert low == pytest.approx(TABLE + 0.03 + GEO.tip_clearance)
    assert high == pytest.approx(TABLE + 0.018 + 0.03 - GEO.cutlery_propped_tip_below)  # tips just under its centroid


@pytest.mark.parametrize("kind", ["spoon", "fork", "knife"])
def test_the_cutlery_grasp_reaches_below_the_top_of_cutlery_lying_either_way_up(kind):
    """The finger tips close at `tip_clearance` above the table, across the middle of the length: they must meet
    the piece there, upright or upturned (a slip can flip it)."""
    client = p.connect(p.DIRECT)
    try:
        p.setGravity(0, 0, -9.81, physicsClientId=client)
        table = p.createCollisionShape(p.GEOM_BOX, halfExtents=[1, 1, 0.05], physicsClientId=client)
        p.createMultiBody(0, table, basePosition=[0, 0, -0.05], physicsClientId=client)
        m = tableware.model(kind)
        xs = np.asarray(m.footprint)[:, 0]
        middle = np.array([(xs.min() + xs.max()) / 2, 0.0, 0.0]) - np.asarray(m.com)
        for roll in (0.0, math.pi):
            body = tableware.spawn(client, kind, (0.5, 0.5, 0.5), [0.0, 0.0, 0.03])
            p.resetBasePositionAndOrientation(
                body, [0.0, 0.0, 0.03], p.getQuaternionFromEuler([roll, 0.0, 0.0]), physicsClientId=client
            )
            for _ in range(480):
                p.stepSimulation(physicsClientId=client)
            pos, orn = p.getBasePositionAndOrientation(body, physicsClientId=client)
            x, y, _ = np.asarray(pos) + np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3) @ middle
            hit = p.rayTest([x, y, 0.1], [x, y, -0.01], physicsClientId=client)[0]
            assert hit[0] == body
            assert hit[3][2] > GEO.tip_clearance + 0.0015, f"{kind} (roll {roll:.1f}): the tips close above it"
            p.removeBody(body, physicsClientId=client)
    finally:
        p.disconnect(client)


def test_cutlery_is_taken_at_the_middle_of_its_length_not_at_the_centroid_the_head_pulls_aside():
    e = np.array([math.cos(0.5), math.sin(0.5)])
    rec = _record("cutlery", "orange", (0.8, 0.1, TABLE + 0.004), size=(0.17, 0.03, 0.008), axis=tuple(e))
    middle = np.array([0.8, 0.1]) + 0.02 * e + 0.005 * np.array([-e[1], e[0]])  # 2 cm towards the handle
    rec["center"] = [float(middle[0]), float(middle[1]), TABLE + 0.004]
    plan = plan_grasp(rec, BASE, TABLE, GEO, tip_depth=0.03)
    assert np.allclose(plan.position[:2], np.array([0.8, 0.1]) + 0.02 * e)  # along the axis only
    paper = plan_grasp(rec, BASE, TABLE, GraspGeometry(cutlery_toward_middle=0.0), tip_depth=0.03)
    assert np.allclose(paper.position[:2], [0.8, 0.1])  # the paper's centroid


@pytest.mark.parametrize("robot_name", ["hsr", "justina", "tiago"])
@pytest.mark.parametrize("cls", ["glass", "dish", "bowl", "cutlery"])
def test_reach_plans_put_the_grasp_frame_on_the_grasp_along_a_straight_line(robot_name, cls):
    robot = load_robot(robot_name)
    ctx = make_context(robot)
    rec = _record(cls, "red", (0.8, 0.1, TABLE + SIZES[cls][2] / 2), size=SIZES[cls], axis=(0.3, 1.0))
    skill = ApproachBase("approach")
    skill.setup(context=ctx)
    base = skill.find_pose(rec)  # whole-body IK: where the arm reaches it
    plan = plan_reach(robot, rec, base, robot.named_pose("home"), TABLE, GEO, finger_tip_depth(robot))
    approach_axis = np.asarray(robot.profile.grasp_approach_axis)
    closing_axis = np.asarray(robot.profile.grasp_closing_axis)
    for q in plan.line:
        t = grasp_frame_pose(robot, q)
        # every waypoint lies on the straight line from the pre-grasp to the grasp
        d = t[:3, 3] - plan.grasp.pregrasp
        along = plan.grasp.approach
        assert np.linalg.norm(d - (d @ along) * along) < 0.004
        # and the hand keeps pointing along it
        assert float((t[:3, :3] @ approach_axis) @ along) > math.cos(math.radians(10.5))
    final = grasp_frame_pose(robot, plan.final)
    assert np.linalg.norm(final[:3, 3] - plan.grasp.position) < 0.003
    approach = final[:3, :3] @ approach_axis
    closing = final[:3, :3] @ closing_axis
    rot_map = np.array(
        [[math.cos(base.yaw), -math.sin(base.yaw), 0], [math.sin(base.yaw), math.cos(base.yaw), 0], [0, 0, 1]]
    )
    if cls == "glass":
        assert abs(approach[2]) < 0.05  # parallel to the table
        assert abs(closing[2]) < 0.05  # the fingers close horizontally
    else:
        assert approach[2] < -0.99  # straight down
    if cls == "cutlery":
        axis = np.array([0.3, 1.0, 0.0]) / np.linalg.norm([0.3, 1.0])
        assert abs(float((rot_map @ closing) @ axis)) < math.sin(GEO.cutlery_yaw_tolerance) + 1e-6
    if cls in ("dish", "bowl"):
        # the grasp is on the rim point nearest the robot
        centre = np.array([0.8, 0.1])
        rim = np.asarray(plan.grasp.position[:2])
        rim_map = np.array([base.x, base.y]) + rot_map[:2, :2] @ rim
        to_robot = np.array([base.x, base.y]) - centre
        assert float((rim_map - centre) @ to_robot) > 0.9 * np.linalg.norm(rim_map - centre) * np.linalg.norm(to_robot)
