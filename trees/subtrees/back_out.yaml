name: back_out
description: >
  Back away from the dishwasher, whether the object went in or not: a step back, the arm tucked, and the base
  back at the dishwasher place it came from (`place`), from where the way to the table is clear.
inputs: [place]  # the dishwasher place approach_region drove to
root:
  sequence:
    name: Back out from the dishwasher
    children:
      - failure_is_success:
          name: Step back from the dishwasher
          child:
            move_base: {name: Step back, dx: -0.25}
      - move_arm: {name: Arm tucked after placing, pose: home, lift_first: 0.15}  # out of a rack's walls first
      - navigate_to: {name: Back where it placed from, place: dishwasher, to: place}
