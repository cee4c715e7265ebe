# A harder table than 2018's: eight objects, some touching, two see-through, dimmer and warmer light, more
# variation between trials, a noisier sensor. Fields as in pgdc2018.yaml.
name: hard
description: 8 objects (2 transparent), touching pairs, dim warm light, strong per-trial variation
time_limit: 600

table:
  pose: {x: 1.5, y: 0.0, yaw_deg: 0}
  size: [0.8, 1.2]
  height: 0.75
  colour: white                  # low contrast with the white and yellow objects
  access_sides: [front]
  reach_depth: {dish: 0.27, bowl: 0.22, cutlery: 0.15, glass: 0.30}   # as in pgdc2018.yaml (HSR's reach)
  edge_margin: 0.03

dishwasher:
  pose: {x: 0.15, y: -1.8, yaw_deg: 90}
  door: open
  racks: out
  basket: lower_rack
  tray: true

objects:
  - {id: plate_1, kind: plate, colour: red}
  - {id: plate_2, kind: plate, colour: yellow}
  - {id: bowl_1, kind: bowl, colour: white}
  - {id: glass_1, kind: glass, colour: clear, touching: plate_1}
  - {id: cup_1, kind: cup, colour: cyan}
  - {id: fork_1, kind: fork, colour: purple, touching: plate_2}
  - {id: knife_1, kind: knife, colour: black}
  - {id: spoon_1, kind: spoon, colour: orange, touching: bowl_1}

layout:
  min_gap: 0.01
  touching_gap: 0.002

lighting:
  position: [2.1, -0.4, 2.3]
  intensity: 0.45
  ambient: 0.22
  colour_temperature: 3200
  specular: 2.5
  variation:
    intensity: 0.25
    ambient: 0.25
    position: 0.6
    colour_temperature: 500

sensor:
  preset: auto
  noise: model
  rgb_read_noise: 4.0
  exposure_jitter: 0.2
  white_balance_jitter: 0.08

referee:
  max_drop_height: 0.05
  major_collision_force: 40.0

places:
  start: [0.75, 1.3, -90]
  exit: [0.75, 1.9, 90]
