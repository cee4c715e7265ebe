# PAL Robotics TIAGo (single arm), built at load time from example-robot-data's tiago_no_hand.urdf with a simple
# parallel gripper instead of the Hey5 hand (robots/tiago/urdf.py). Units: metres, radians, seconds.
name: tiago
description: PAL TIAGo, differential base, lifting torso, 7-DOF arm, Xtion head camera, parallel gripper
urdf_builder: robots.tiago.urdf:build_urdf

grasp_geometry:              # this hand's numbers in place of skills.grasping.GraspGeometry's defaults
  glass_pitch: 0.785         # rad: the side approach to a glass comes down 45 deg, so that its wrist rides above
                             # the grasp point and the glass goes down between a rack's walls (a level hand and
                             # arm stay above the walls and let the glass fall 14 cm)
  glass_min_height: 0.075    # m above the table: a pitched palm clears the rim of an 11.5 cm tumbler (a clear
                             # glass is often seen far shorter than it is: its depth is missing)

base:
  type: differential         # PMB-2
  frame: base_footprint
  max_linear_velocity: 0.5
  max_lateral_velocity: 0.0
  max_angular_velocity: 1.0
  max_linear_acceleration: 0.5
  max_angular_acceleration: 1.5
  footprint_radius: 0.275    # PMB-2 base diameter 0.54 m

planning_groups:
  torso: [torso_lift_joint]
  arm: [arm_1_joint, arm_2_joint, arm_3_joint, arm_4_joint, arm_5_joint, arm_6_joint, arm_7_joint]

coupled_joints: []

tool_frame: wrist_ft_tool_link
grasp_frame: gripper_grasping_frame  # between the finger pads, 0.085 m along the tool's +x
grasp_approach_axis: [1.0, 0.0, 0.0]
grasp_closing_axis: [0.0, 1.0, 0.0]

camera:
  frame: xtion_rgb_optical_frame
  sensor: ASUS Xtion PRO LIVE
  width: 640
  height: 480
  horizontal_fov: 1.047
  near: 0.1
  far: 10.0
  depth_range: [0.45, 8.0]
  rate: 30.0
  perception_model: pgdc2018         # colours of the 2018 tableware, clear glass included (see docs/perception-eval.md)

head:
  pan_joint: head_1_joint
  tilt_joint: head_2_joint           # negative = look down

gripper:
  joints: [gripper_left_finger_joint, gripper_right_finger_joint]
  open: [0.05, 0.05]
  closed: [-0.003, -0.003]          # past the pads' zero (faces 4 mm either side of the centre at 0)
  min_opening: 0.002                # closed pads 2 mm apart: they pinch the 4 mm rim of a plate or bowl
  max_opening: 0.108
  finger_pad_links: [gripper_left_finger_link, gripper_right_finger_link]
  max_effort: 20.0
  velocity: 0.05

named_poses:
  home:            # PAL's tuck pose
    torso_lift_joint: 0.15
    arm_1_joint: 0.2
    arm_2_joint: -1.34
    arm_3_joint: -0.2
    arm_4_joint: 1.94
    arm_5_joint: -1.57
    arm_6_joint: 1.37
    arm_7_joint: 0.0
    head_1_joint: 0.0
    head_2_joint: 0.0
  carry:           # tucked arm, torso raised
    torso_lift_joint: 0.25
    arm_1_joint: 0.2
    arm_2_joint: -1.34
    arm_3_joint: -0.2
    arm_4_joint: 1.94
    arm_5_joint: -1.57
    arm_6_joint: 1.37
    arm_7_joint: 0.0
    head_1_joint: 0.0
    head_2_joint: -0.3
  look_at_table:   # tucked arm, camera centred on a 0.75 m table 0.7 m ahead
    torso_lift_joint: 0.15
    arm_1_joint: 0.2
    arm_2_joint: -1.34
    arm_3_joint: -0.2
    arm_4_joint: 1.94
    arm_5_joint: -1.57
    arm_6_joint: 1.37
    arm_7_joint: 0.0
    head_1_joint: 0.0
    head_2_joint: -0.7
  pregrasp_high:   # gripper pointing down 0.5 m ahead of the base centre at 0.95 m: above a 0.75 m table
    torso_lift_joint: 0.3
    arm_1_joint: 0.677
    arm_2_joint: 0.832
    arm_3_joint: -1.435
    arm_4_joint: 2.122
    arm_5_joint: 0.718
    arm_6_joint: -1.087
    arm_7_joint: 0.0
    head_1_joint: 0.0
    head_2_joint: -0.7

velocity_limits:   # URDF limits, torso 0.07 m/s
  torso_lift_joint: 0.07
  arm_1_joint: 2.7
  arm_2_joint: 3.66
  arm_3_joint: 4.58
  arm_4_joint: 4.58
  arm_5_joint: 1.95
  arm_6_joint: 1.76
  arm_7_joint: 1.76
  head_1_joint: 3.0
  head_2_joint: 3.0
  gripper_left_finger_joint: 0.05
  gripper_right_finger_joint: 0.05
