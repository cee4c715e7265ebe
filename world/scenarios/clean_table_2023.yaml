# The RoboCup@Home 2023 "Clean the Table" setup (Stage II): 5 objects, 2 cutlery and 3 tableware (at least one
# dish); the team declared the racks and asked for the door open and the racks out. The tab is not simulated yet.
#
# Frames: map frame z up; the table frame has its origin at the centre of the table top, x from the table's
# front (where the robot stands) to its back, y to the left. Lengths in metres, angles in degrees.
name: clean_table_2023
description: RoboCup@Home 2023 Clean the Table - 5 objects, dishwasher open, racks out (no tab yet)
time_limit: 600                  # s
rulebook: 2023                   # the score sheet that judges it (world/rulebooks/2023.yaml)

table:
  pose: {x: 1.5, y: 0.0, yaw_deg: 0}   # centre of the top (map frame); yaw 0: the front side faces -x
  size: [0.8, 1.2]               # depth (front to back), width
  height: 0.75                   # top surface above the floor
  thickness: 0.03
  colour: light_wood             # a name from world/tableware.py COLOURS, or [r, g, b] in 0..1
  access_sides: [front]          # sides a robot may stand at: front, back, left, right
  reach_depth:                   # a random object's centre lies at most this far from a usable side (one value,
                                 # or per class). Where the robots reach past the table edge: HSR top-down
                                 # 0.15 m, side 0.35 m; Justina 0.25 / 0.35; TIAGo 0.45. So for HSR: a plate's
                                 # near rim (centre - 0.12) and a bowl's (centre - 0.075) within 0.15 m, cutlery
                                 # within 0.15 m, a glass (grasped from the side) within 0.30 m.
    dish: 0.27
    bowl: 0.22
    cutlery: 0.15
    glass: 0.30
  edge_margin: 0.03              # footprints keep this far from the table's edges

dishwasher:
  pose: {x: 0.15, y: -1.8, yaw_deg: 90}  # centre of the body's footprint; yaw: where the door faces (x 90 deg)
  door: open                     # open | closed
  racks: out                     # out | in (both racks; lower_rack / upper_rack override one)
  basket: lower_rack             # the cutlery basket stands in the lower_rack or the upper_rack
  tray: true                     # the P&G tray on top of the dishwasher

objects:                         # without a pose, an object is placed at random (seeded)
  - {kind: plate, colour: red}           # class dish
  - {kind: bowl, colour: green}          # class bowl
  - {kind: glass, colour: clear}         # class glass, transparent
  - {kind: fork, colour: blue}           # class cutlery
  - {kind: spoon, colour: orange}        # class cutlery
  # an explicit pose: - {id: my_cup, kind: cup, colour: purple, pose: {x: -0.25, y: 0.1, yaw_deg: 0}}
  # against another:  - {kind: knife, colour: yellow, touching: plate_red}

layout:
  min_gap: 0.03                  # between footprints of random objects
  touching_gap: 0.002            # objects declared 'touching' end up within this of their partner

lighting:                        # a ceiling lamp (point light) beyond the table, and ambient light
  position: [2.3, 0.3, 2.5]
  intensity: 0.75
  ambient: 0.35
  colour_temperature: 4500       # K
  specular: 2.0                  # highlights on glossy plastic, relative to the diffuse light
  variation:                     # per trial, uniform +-
    intensity: 0.15              # relative
    ambient: 0.15                # relative
    position: 0.4                # m, in x and y
    colour_temperature: 600      # K

sensor:
  preset: auto                   # auto (from the robot's camera: HSR/TIAGo xtion, Justina realsense_d435),
                                 # kinect_v1, xtion or realsense_d435; any parameter may be overridden here
  noise: model                   # model | none (no random effects: for debugging)

referee:
  rest_speed: 0.02               # m/s
  rest_angular_speed: 0.3        # rad/s
  rest_time: 0.3                 # s still before an object counts where it lies
  max_drop_height: 0.05          # m: let go higher than this above where it comes to rest = dropped, not scored
  placing_skills: [place]        # skills whose release counts as placing (a fallback's open_gripper does not)
  major_collision_force: 40.0    # N: arm-table contacts above this are major (the rules stop the run)
  check_every: 8                 # physics steps (240 Hz) between referee checks

places:                          # base poses in the map frame: [x, y, yaw_deg]
  start: [0.75, 1.3, -90]
  exit: [0.75, 1.9, 90]

# faults: see world/faults.py, e.g.
#   faults: {grasp_slip: {dish: 0.2}, frame_dropout: 0.05, nudge: {after: first_perception, distance: 0.06}}
