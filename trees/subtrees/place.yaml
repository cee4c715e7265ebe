name: place
description: >
  Carry the held object to the dishwasher and put it in: tableware into a rack, cutlery into the basket
  (the first region of the preference list the arm reaches from one of the dishwasher's places: in front of
  the door or beside it), released gently just above the region's floor. The fingers are watched all the
  way: when they close on nothing (the object slipped out), the subtree fails before the hand would open.
inputs: [target, grasp]  # written by the including tree before the include runs
root:
  sequence:
    name: Put it in the dishwasher
    children:
      - parallel:
          name: Drive while holding it
          policy: success_on_selected
          selected: [Through the middle of the room]
          synchronise: false  # ask the guard again on every tick
          children:
            - holding: {name: Still holding it}
            - navigate_to: {name: Through the middle of the room, place: table}
      - parallel:
          name: Approach while holding it
          policy: success_on_selected
          selected: [Go to the dishwasher]
          synchronise: false
          children:
            - holding: {name: Still holding it at the dishwasher}
            - approach_region: {name: Go to the dishwasher, target: target, grasp: grasp, region: region,
                                place: place}
      - holding: {name: Still holding it before placing}
      - place: {target: target, grasp: grasp, region: region, placement: placement}
      - failure_is_success:
          name: Step back from the dishwasher
          child:
            move_base: {name: Step back, dx: -0.25}
      - move_arm: {name: Arm tucked after placing, pose: home, lift_first: 0.05}
      - navigate_to: {name: Back where it placed from, place: dishwasher, to: place}
