# Justina (Bio-Robotics Lab, UNAM; team Pumas). Numbers: the team's justina_description and hardware launch
# files (see the comment in robots/justina/justina.urdf). Units: metres, radians, seconds.
name: justina
description: Justina, omnidirectional base, prismatic spine, 7-DOF left arm, RealSense head camera
urdf: justina.urdf
strategy: tray             # the tray on top: the only placing region her arm reaches down to from beside the dishwasher

base:
  type: holonomic            # omni base: left/right and front/rear wheel pairs
  frame: base_footprint
  max_linear_velocity: 0.4
  max_lateral_velocity: 0.4
  max_angular_velocity: 1.0
  max_linear_acceleration: 0.5
  max_angular_acceleration: 1.5
  footprint_radius: 0.25     # body cylinder 0.21 m, wheels out to ~0.25 m

planning_groups:
  torso: [spine_connect]
  arm: [la_1_joint, la_2_joint, la_3_joint, la_4_joint, la_5_joint, la_6_joint, la_7_joint]

coupled_joints: []

tool_frame: left_arm_link7
grasp_frame: left_arm_grip_center   # the team's TCP, 0.12 m below link7, between the finger pads
grasp_approach_axis: [0.0, 0.0, -1.0]
grasp_closing_axis: [0.0, 1.0, 0.0]

camera:
  frame: camera_rgb_optical_frame   # optical frame on the front face of camera_link
  sensor: Intel RealSense (realsense2_camera rs_rgbd)
  width: 640
  height: 480
  horizontal_fov: 1.047198          # 60 deg (the team's simulated sensor)
  near: 0.1
  far: 6.0
  depth_range: [0.3, 3.5]
  rate: 30.0
  perception_model: pgdc2018         # colours of the 2018 tableware, clear glass included (see docs/perception-eval.md)

head:
  pan_joint: head_pan
  tilt_joint: head_tilt              # negative = look down

gripper:
  joints: [la_grip_left, la_grip_right]
  open: [0.09, 0.09]
  closed: [-0.003, -0.003]          # past the pads' zero (faces 4 mm either side of the centre at 0)
  min_opening: 0.002                # closed pads 2 mm apart: they pinch the 4 mm rim of a plate or bowl
  max_opening: 0.188
  finger_pad_links: [left_arm_grip_left, left_arm_grip_right]
  max_effort: 20.0
  velocity: 0.05

named_poses:
  home:            # arm hanging, spine low, head ahead
    spine_connect: 0.1
    la_1_joint: 0.0
    la_2_joint: 0.0
    la_3_joint: 0.0
    la_4_joint: 0.0
    la_5_joint: 0.0
    la_6_joint: 0.0
    la_7_joint: 0.0
    head_pan: 0.0
    head_tilt: 0.0
  carry:           # the team's PREPARE_GRIP arm pose, object held in front of the chest
    spine_connect: 0.12
    la_1_joint: -0.69
    la_2_joint: 0.2
    la_3_joint: 0.0
    la_4_joint: 1.55
    la_5_joint: 0.0
    la_6_joint: 1.16
    la_7_joint: 0.0
    head_pan: 0.0
    head_tilt: -0.3
  look_at_table:   # spine at the team's TABLE_TORSO_HEIGHT, head down at a 0.75 m table 0.6-0.9 m ahead
    spine_connect: 0.12
    la_1_joint: 0.0
    la_2_joint: 0.0
    la_3_joint: 0.0
    la_4_joint: 0.0
    la_5_joint: 0.0
    la_6_joint: 0.0
    la_7_joint: 0.0
    head_pan: 0.0
    head_tilt: -0.9
  pregrasp_high:   # hand pointing down 0.4 m ahead of the base centre at 0.95 m: above a 0.75 m table
    spine_connect: 0.2
    la_1_joint: 0.821
    la_2_joint: 0.603
    la_3_joint: -1.129
    la_4_joint: 1.328
    la_5_joint: 0.995
    la_6_joint: -1.4
    la_7_joint: 0.0
    head_pan: 0.0
    head_tilt: -0.9

velocity_limits:   # the arm servos run at about 0.7 rad/s on the real robot (URDF: 3.0)
  spine_connect: 0.1
  la_1_joint: 0.7
  la_2_joint: 0.7
  la_3_joint: 0.7
  la_4_joint: 0.7
  la_5_joint: 0.7
  la_6_joint: 0.7
  la_7_joint: 0.7
  head_pan: 1.5
  head_tilt: 1.5
  la_grip_left: 0.05
  la_grip_right: 0.05
