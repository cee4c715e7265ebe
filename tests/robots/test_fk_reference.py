"""Our URDFs reproduce reference forward kinematics of the robots' own descriptions within 1 mm.

The reference values below are facts computed with Pinocchio (base_link frame) on the makers' descriptions, not
on ours:

- HSR-B: Toyota's `hsr-project/hsrb_description`, `robots/hsrb4s.urdf` at commit 90d003ff (master, 2023-12-18);
  the torso is not mimicked there (torso_lift_joint stays 0 unless given). At q = 0 hand_palm_link has rpy
  (0, 0, pi) and head_rgbd_sensor_link rpy (-pi/2, 0, -pi/2).
- Justina: the team's `RobotJustina/Juskeshino` justina_description xacros (justina.xacro and
  justina_left_arm.xacro @8fa58ab1, justina_head.xacro @a7d247e3), with the torso and omni base of
  `mnegretev/Mobile-Robots-2024-2` @7b731b1, expanded. PREPARE_GRIP is the left-arm pose of the team's pick
  scripts; its grip-centre rpy is (2.792, -1.107, -2.955).
"""

import math

import numpy as np
import pinocchio as pin
import pytest

from robots import load_robot

MM = 1e-3


def rpy_of(t: np.ndarray) -> np.ndarray:
    return pin.rpy.matrixToRpy(t[:3, :3])


# HSR-B, base_link frame; torso not coupled in the reference (torso_lift_joint stays 0 unless given)
HSR_CASES = [
    ({}, "hand_palm_link", (0.158, 0.078, 0.8255)),
    ({"arm_lift_joint": 0.69, "torso_lift_joint": 0.0}, "hand_palm_link", (0.158, 0.078, 1.5155)),
    ({"wrist_flex_joint": -1.57}, "hand_palm_link", (0.2865, 0.078, 0.6731)),
    ({"arm_flex_joint": -1.57, "wrist_flex_joint": -1.57}, "hand_palm_link", (0.4742, 0.078, 0.1948)),
    ({}, "head_rgbd_sensor_link", (-0.0598, 0.022, 0.9672)),
]

JUSTINA_CASES = [
    ({}, "left_arm_grip_center", (0.045, 0.225, 0.4482)),
    ({}, "shoulders_left_link", (0.03, 0.225, 1.14)),
    ({}, "left_arm_link4", (0.045, 0.225, 0.8362)),
    ({}, "left_arm_link6", (0.045, 0.225, 0.6232)),
    ({}, "camera_link", (0.03, 0.0, 1.525)),
    ({"spine_connect": 0.15}, "left_arm_grip_center", (0.045, 0.225, 0.5982)),
    ({"spine_connect": 0.15}, "camera_link", (0.03, 0.0, 1.675)),
    ({"spine_connect": 0.15}, "shoulders_left_link", (0.03, 0.225, 1.29)),
]
PREPARE_GRIP = dict(zip([f"la_{i}_joint" for i in range(1, 8)], [-0.69, 0.2, 0, 1.55, 0, 1.16, 0], strict=True))


def _pose_uncoupled(robot, frame, q):
    """FK without the coupling, as the reference table was computed (HSR torso set explicitly)."""
    vec = robot.neutral.copy()
    for name, value in q.items():
        vec[robot.index(name)] = value
    pin.forwardKinematics(robot.model, robot.data, vec)
    return pin.updateFramePlacement(robot.model, robot.data, robot.frame_id(frame)).homogeneous


@pytest.mark.parametrize(("q", "frame", "xyz"), HSR_CASES)
def test_hsr_reference(q, frame, xyz):
    robot = load_robot("hsr")
    pose = _pose_uncoupled(robot, frame, q)
    assert np.linalg.norm(pose[:3, 3] - xyz) < MM


def test_hsr_reference_orientations():
    robot = load_robot("hsr")
    palm = robot.frame_pose("hand_palm_link", {})
    assert np.allclose(palm[:3, :3], pin.rpy.rpyToMatrix(0, 0, math.pi), atol=1e-9)
    cam = robot.frame_pose("head_rgbd_sensor_link", {})
    assert np.allclose(cam[:3, :3], pin.rpy.rpyToMatrix(-math.pi / 2, 0, -math.pi / 2), atol=1e-9)
    # an optical frame: z forward, x right (-y of the base), y down
    assert np.allclose(cam[:3, 2], [1, 0, 0], atol=1e-9)
    assert np.allclose(cam[:3, 0], [0, -1, 0], atol=1e-9)


def test_hsr_torso_follows_arm_lift():
    robot = load_robot("hsr")
    lifted = robot.frame_pose("torso_lift_link", {"arm_lift_joint": 0.6})
    assert lifted[2, 3] == pytest.approx(0.752 + 0.3, abs=1e-9)  # torso = 0.5 * arm_lift
    # a torso value passed explicitly is overridden by the coupling
    again = robot.frame_pose("torso_lift_link", {"arm_lift_joint": 0.6, "torso_lift_joint": 0.0})
    assert np.allclose(lifted, again)


@pytest.mark.parametrize(("q", "frame", "xyz"), JUSTINA_CASES)
def test_justina_reference(q, frame, xyz):
    pose = load_robot("justina").frame_pose(frame, q)
    assert np.linalg.norm(pose[:3, 3] - xyz) < MM


def test_justina_prepare_grip():
    pose = load_robot("justina").frame_pose("left_arm_grip_center", PREPARE_GRIP)
    assert np.linalg.norm(pose[:3, 3] - (0.1683, 0.242, 0.8345)) < MM
    reference = pin.rpy.rpyToMatrix(2.792, -1.107, -2.9547)
    angle = np.linalg.norm(pin.log3(pose[:3, :3].T @ reference))
    assert angle < math.radians(0.1)


def test_justina_optical_frame_convention():
    robot = load_robot("justina")
    cam = robot.frame_pose("camera_rgb_optical_frame", {})
    link = robot.frame_pose("camera_link", {})
    assert np.allclose(cam[:3, :3], link[:3, :3] @ pin.rpy.rpyToMatrix(-math.pi / 2, 0, -math.pi / 2))
    looking_down = robot.camera_pose({"head_tilt": -1.0})
    assert looking_down[2, 2] < -0.8  # negative tilt looks down (optical z has a large -z component)
