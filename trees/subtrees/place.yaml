name: place
description: >
  Carry the held object to the dishwasher and put it in: tableware into a rack, cutlery into the basket
  (the first region of the preference list the arm reaches from one of the dishwasher's places: in front of
  the door or beside it), released gently just above the region's floor. The fingers are watched all the
  way: when they close on nothing (the object slipped out), the subtree fails before the hand would open.
  When no region is reachable, the object is let go where the hand is and the robot backs out all the same
  (the subtree then fails), so that the next drive starts from the dishwasher place.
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
      - selector:
          name: Place it, or let go and back out
          children:
            - sequence:
                name: Place it and back out
                children:
                  - place: {target: target, grasp: grasp, region: region, placement: placement}
                  - include: {file: back_out.yaml, remap: {place: place}}
            - success_is_failure:
                name: Not placed
                child:
                  sequence:
                    name: Let go and back out
                    children:
                      - failure_is_success:
                          child:
                            lift: {name: Hand up out of the rack, grasp: grasp, retract: 0.0}
                      - failure_is_success:
                          child:
                            open_gripper: {name: Let go at the dishwasher}
                      - include: {file: back_out.yaml, remap: {place: place}}
