# Toyota HSR-B ("Takeshi" of team Pumas). Numbers: Toyota hsrb_description / hsrb_interface / hsrb_rosnav
# (see docs of robots/hsr/hsr.urdf). Units: metres, radians, seconds.
name: hsr
description: Toyota HSR-B (hsrb4s), 5-DOF arm on a lift, Xtion head camera, one-DOF parallel gripper
urdf: hsr.urdf
ik_seeds: robots.hsr.analytic:seeds   # closed-form seeds for the 5-DOF arm (robots/hsr/analytic.py)

grasp_geometry:              # this hand's numbers in place of skills.grasping.GraspGeometry's defaults
  glass_pitch: 0.785         # rad: the side approach to a glass comes down 45 deg, so that its wrist rides above
                             # the grasp point and the glass goes down between a rack's walls (a level hand and
                             # arm stay above the walls and let the glass fall 14 cm)
  glass_min_height: 0.075    # m above the table: a pitched palm clears the rim of an 11.5 cm tumbler (a clear
                             # glass is often seen far shorter than it is: its depth is missing)

base:
  type: holonomic            # omnidirectional (active-caster drive)
  frame: base_footprint
  max_linear_velocity: 0.3   # hsrb_rosnav DWA limits
  max_lateral_velocity: 0.3
  max_angular_velocity: 1.5
  max_linear_acceleration: 0.5
  max_angular_acceleration: 1.5
  footprint_radius: 0.215    # body diameter 0.43 m (the navigation costmap uses 0.30 with margin)

planning_groups:
  torso: [arm_lift_joint]    # the lift; torso_lift_joint follows it (coupled_joints)
  arm: [arm_flex_joint, arm_roll_joint, wrist_flex_joint, wrist_roll_joint]

coupled_joints:
  - {joint: torso_lift_joint, leader: arm_lift_joint, multiplier: 0.5, offset: 0.0}

tool_frame: hand_palm_link          # Toyota's end-effector frame, +z = approach
grasp_frame: hand_grasp_center      # between the finger pads, 0.0675 m along the palm's +z
grasp_approach_axis: [0.0, 0.0, 1.0]
grasp_closing_axis: [0.0, 1.0, 0.0]

camera:
  frame: head_rgbd_sensor_link      # already an optical frame (z forward, x right, y down)
  sensor: ASUS Xtion PRO LIVE
  width: 640
  height: 480
  horizontal_fov: 1.047             # 60 deg (Toyota's simulated sensor)
  near: 0.1
  far: 10.0
  depth_range: [0.5, 9.2]           # point-cloud cutoff of the simulated sensor
  rate: 30.0
  perception_model: pgdc2018         # colours of the 2018 tableware, clear glass included (see docs/perception-eval.md)

head:
  pan_joint: head_pan_joint
  tilt_joint: head_tilt_joint       # negative = look down

gripper:
  joints: [hand_l_finger_joint, hand_r_finger_joint]
  open: [0.0655, 0.0655]
  closed: [-0.001, -0.001]          # past the pads' zero (faces 2 mm either side of the centre at 0)
  min_opening: 0.002                # closed pads 2 mm apart: they pinch the 4 mm rim of a plate or bowl
  max_opening: 0.135                # Toyota: 0.135 m at hand_motor_joint 1.2
  finger_pad_links: [hand_l_finger_pad_link, hand_r_finger_pad_link]
  max_effort: 20.0
  velocity: 0.05

named_poses:
  home:            # Toyota's "go" pose: arm folded down beside the body, hand inside the footprint
    arm_lift_joint: 0.0
    arm_flex_joint: 0.0
    arm_roll_joint: -1.57
    wrist_flex_joint: -1.57
    wrist_roll_joint: 0.0
    head_pan_joint: 0.0
    head_tilt_joint: 0.0
  carry:           # hand pointing down in front of the base (objects stay upright), above table height
    arm_lift_joint: 0.6
    arm_flex_joint: -1.22
    arm_roll_joint: 0.0
    wrist_flex_joint: -1.92
    wrist_roll_joint: 0.0
    head_pan_joint: 0.0
    head_tilt_joint: -0.3
  look_at_table:   # lift raised, hand turned to the left out of view, camera on a 0.75 m table 0.8 m ahead
    arm_lift_joint: 0.4
    arm_flex_joint: 0.0
    arm_roll_joint: 1.57
    wrist_flex_joint: -1.57
    wrist_roll_joint: 0.0
    head_pan_joint: 0.0
    head_tilt_joint: -0.55
  pregrasp_high:   # hand pointing down, 0.45 m ahead of the base centre at 0.9 m: above a 0.75 m table
    arm_lift_joint: 0.65
    arm_flex_joint: -1.22
    arm_roll_joint: 0.0
    wrist_flex_joint: -1.92
    wrist_roll_joint: 0.0
    head_pan_joint: 0.0
    head_tilt_joint: -0.55

velocity_limits:   # rad/s or m/s (URDF limits)
  arm_lift_joint: 0.2
  torso_lift_joint: 0.1
  arm_flex_joint: 1.2
  arm_roll_joint: 2.0
  wrist_flex_joint: 1.5
  wrist_roll_joint: 1.5
  head_pan_joint: 1.0
  head_tilt_joint: 1.0
  hand_l_finger_joint: 0.05
  hand_r_finger_joint: 0.05
