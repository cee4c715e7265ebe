"""Perception as a skill (map-frame records that survive base motion) and pointing the head."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from py_trees.common import Status

from robots import load_robot
from robots.body import CameraFrame, Pose2D
from skills.head import LookAt, look_angles
from skills.perceive import PerceiveTable
from tests.skills.fakes import ScriptedPerception, bb_get, make_context, make_info, tick_until_done


class Store:
    def __init__(self):
        self.saved = []

    def save_image(self, tag, rgb, caption=""):
        self.saved.append((tag, rgb.shape, caption))


def test_detections_are_kept_in_the_map_frame_and_off_table_ones_dropped():
    robot = load_robot("hsr")
    odom = Pose2D(0.3, 0.2, math.radians(30))
    on = make_info("dish", "red", (0.6, -0.1, 0.74))
    off = make_info("bowl", "blue", (0.2, 0.0, 0.74))  # behind the table edge: on the floor or a chair
    ctx = make_context(robot, pose=odom, perception=ScriptedPerception([[on, off]]))
    ctx.artifacts = Store()
    s = PerceiveTable("perceive")
    s.setup(context=ctx)
    assert tick_until_done(s, ctx) == Status.SUCCESS
    objs = bb_get("/perception/objects")
    assert [o["class"] for o in objs] == ["dish"]
    expected = odom.transform_point([0.6, -0.1, 0.74])
    assert np.allclose(objs[0]["centroid"], expected)
    assert objs[0]["odom"] == [odom.x, odom.y, odom.yaw]
    # the principal axis turns with the robot
    assert np.allclose(objs[0]["axis"], [math.cos(odom.yaw), math.sin(odom.yaw)])
    # after the base moves, the record still names the same place
    ctx.body.pose = Pose2D(0.0, 0.0, 0.0)
    assert np.allclose(bb_get("/perception/objects")[0]["centroid"], expected)
    assert ctx.artifacts.saved and ctx.artifacts.saved[0][0] == "perceive_table"


def test_min_objects_turns_an_empty_table_into_failure():
    ctx = make_context(load_robot("hsr"), perception=ScriptedPerception([[]]))
    s = PerceiveTable("perceive", params=PerceiveTable.Params(min_objects=1))
    s.setup(context=ctx)
    assert tick_until_done(s, ctx) == Status.FAILURE
    assert bb_get("/perception/objects") == []


@pytest.mark.parametrize("robot_name", ["hsr", "justina", "tiago"])
def test_look_angles_put_the_point_on_the_optical_axis(robot_name):
    robot = load_robot(robot_name)
    q = robot.named_pose("home")
    for point in ([0.8, 0.0, 0.72], [0.6, 0.3, 0.75], [1.0, -0.4, 0.7]):
        pan, tilt = look_angles(robot, point, q)
        qq = dict(q)
        qq[robot.profile.head.pan_joint], qq[robot.profile.head.tilt_joint] = pan, tilt
        cam = robot.camera_pose(qq)
        d = cam[:3, :3].T @ (np.asarray(point) - cam[:3, 3])
        assert d[2] > 0 and math.hypot(d[0], d[1]) / d[2] < 0.01
        assert tilt < 0  # looking down at a table


def test_look_at_the_target_and_at_the_table():
    robot = load_robot("hsr")
    ctx = make_context(robot)
    from tests.skills.fakes import bb_set

    bb_set("/task/target", {"centroid": [0.9, 0.3, 0.75]})
    s = LookAt("look", params=LookAt.Params(at="target"))
    s.setup(context=ctx)
    assert tick_until_done(s, ctx) == Status.SUCCESS
    pan = ctx.body.of_kind("head")[-1].command[robot.profile.head.pan_joint]
    assert pan > 0.2  # the target is to the left
    s = LookAt("look", params=LookAt.Params(at="table"))
    s.setup(context=ctx)
    t0 = ctx.clock.now()
    assert tick_until_done(s, ctx) == Status.SUCCESS
    assert ctx.clock.now() - t0 >= 0.2 - 1e-9  # it waited for the head to settle
    # the table's near edge is at x = 0.6 in front of the robot at (0.25, 0): it looks 0.3 m in from it, on the
    # table top, and the head has turned there (the camera's optical axis goes through that point)
    q = ctx.body.joint_positions()
    cam = robot.camera_pose({n: v for n, v in q.items() if n in robot.joint_names})
    d = cam[:3, :3].T @ (np.array([0.9 - 0.25, 0.0, 0.72]) - cam[:3, 3])
    assert d[2] > 0 and math.hypot(d[0], d[1]) / d[2] < 0.01
    with pytest.raises(ValueError):
        LookAt.Params(pan=0.1)  # pan without tilt
    with pytest.raises(ValueError):
        LookAt.Params(pan=0.1, tilt=0.0, at="table")  # two goals


class MaskAwarePerception(ScriptedPerception):
    """Scripted perception that also records the ignore masks it is given."""

    def __init__(self, script):
        super().__init__(script)
        self.masks = []

    def detect(self, frame, ignore_mask=None):
        self.masks.append(ignore_mask)
        return super().detect(frame)


def _scan(script, **params):
    robot = load_robot("hsr")
    ctx = make_context(robot, perception=ScriptedPerception(script))
    ctx.artifacts = Store()
    s = PerceiveTable("perceive", params=PerceiveTable.Params(scan=[0.3, 0.0, -0.3], **params))
    s.setup(context=ctx)
    assert tick_until_done(s, ctx) == Status.SUCCESS
    return bb_get("/perception/objects"), ctx


def test_a_scan_keeps_the_whole_view_of_an_object_cut_by_the_border_in_another():
    # view 1: the plate cut by the border looks like cutlery, off the plate's centre; view 2: the whole plate
    cut = replace(make_info("cutlery", "red", (0.83, 0.02, 0.74), size=(0.06, 0.08, 0.02)), truncated=True)
    whole = make_info("dish", "red", (0.83, -0.08, 0.74), size=(0.17, 0.23, 0.02))
    bowl_cut = replace(make_info("glass", "green", (0.82, 0.32, 0.78), size=(0.04, 0.08, 0.06)), bbox=(0, 20, 6, 20))
    bowl = make_info("bowl", "green", (0.80, 0.38, 0.78), size=(0.15, 0.15, 0.06))
    other = make_info("dish", "blue", (0.83, -0.06, 0.74), size=(0.17, 0.23, 0.02))  # another colour: its own
    objs, ctx = _scan([[cut, bowl], [whole, bowl_cut, other], []])
    by = {(o["colour"], o["class"]): o for o in objs}
    assert sorted(by) == [("blue", "dish"), ("green", "bowl"), ("red", "dish")]
    assert by["red", "dish"]["views"] == 2 and by["green", "bowl"]["views"] == 2
    assert not by["red", "dish"]["truncated"] and by["red", "dish"]["confidence"] == pytest.approx(0.9)
    # every view is saved, side by side in one image
    ((tag, shape, caption),) = ctx.artifacts.saved
    assert tag == "perceive_table" and shape == (48, 3 * 64 + 2 * 4, 3) and "red dish" in caption


def test_an_object_cut_in_every_view_is_kept_with_a_lower_confidence():
    cut = replace(make_info("cutlery", "red", (0.83, 0.40, 0.74)), truncated=True)
    far = make_info("bowl", "red", (0.83, -0.30, 0.76))  # same colour, elsewhere: another object
    objs, _ = _scan([[cut], [cut, far], []], truncated_confidence=0.4)
    assert len(objs) == 2
    kept = next(o for o in objs if o["class"] == "cutlery")
    assert kept["truncated"] and kept["confidence"] == pytest.approx(0.9 * 0.4) and kept["views"] == 2
    assert next(o for o in objs if o["class"] == "bowl")["confidence"] == pytest.approx(0.9)


def test_the_robot_is_masked_when_the_frame_comes_from_its_own_kinematics():
    robot = load_robot("hsr")
    perception = MaskAwarePerception([[]])
    ctx = make_context(robot)
    ctx.shared["perception_models"] = dict.fromkeys(
        {"synthetic", ctx.robot.profile.camera.perception_model}, perception
    )
    body = ctx.body
    body.joints.update({"arm_lift_joint": 0.1, "arm_flex_joint": -0.8, "wrist_flex_joint": -0.7})
    hand = robot.frame_pose("hand_palm_link", body.joints)[:3, 3]
    pan, tilt = look_angles(robot, hand, body.joints)
    body.joints[robot.profile.head.pan_joint], body.joints[robot.profile.head.tilt_joint] = pan, tilt
    k = robot.camera_intrinsics()
    pose = robot.camera_pose(body.joints)
    body.camera.capture = lambda: CameraFrame(
        np.zeros((k.height, k.width, 3), np.uint8), np.full((k.height, k.width), np.nan, np.float32), k, pose, 0.0
    )
    s = PerceiveTable("perceive")
    s.setup(context=ctx)
    assert tick_until_done(s, ctx) == Status.SUCCESS
    (mask,) = perception.masks
    assert mask is not None and mask.shape == (k.height, k.width) and 0.01 < mask.mean() < 0.7
    # a frame whose camera pose the kinematics does not give (the fake's identity pose): no mask
    body.camera.capture = lambda: CameraFrame(
        np.zeros((k.height, k.width, 3), np.uint8), np.full((k.height, k.width), np.nan, np.float32), k, np.eye(4), 0.0
    )
    s = PerceiveTable("perceive")
    s.setup(context=ctx)
    assert tick_until_done(s, ctx) == Status.SUCCESS
    assert perception.masks[-1] is None
