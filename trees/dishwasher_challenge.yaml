name: dishwasher_challenge
description: >
  The RoboCup@Home 2018 Procter & Gamble Dishwasher Challenge: enter, clear every object from the table into
  the dishwasher (pick with visual verification and up to 3 attempts per object, place into the rack or the
  basket), and leave the arena before the 10 minutes are up. The same tree runs on every robot; what differs
  between robots lives in their profiles.
imports: [skills]
control_rate: 10
strategy: profile  # declared to the referee: direct (racks and basket), tray, or the robot profile's choice
root:
  sequence:
    name: Dishwasher challenge
    children:
      - move_arm: {name: Tuck the arm, pose: home}
      - navigate_to: {name: Enter and go to the table, place: table}
      - failure_is_success:
          name: Until the table is clear
          child:
            timeout:
              name: Keep time to leave
              seconds: 540
              child:
                repeat:
                  name: Next object
                  count: -1
                  child:
                    sequence:
                      name: Clear one object
                      children:
                        - navigate_to: {name: Back to the table, place: table}
                        - failure_is_success:
                            name: Step back to see the near edge
                            child:
                              move_base: {name: Step back to look, dx: -0.2}
                        - perceive_table:
                            name: Look along the table
                            objects: /perception/objects
                            scan: [0.35, 0.0, -0.35]
                        - select_target: {objects: /perception/objects, target: /task/target}
                        - selector:
                            name: Pick and place, or give up on it
                            children:
                              - sequence:
                                  name: Pick and place
                                  children:
                                    - include:
                                        file: subtrees/pick.yaml
                                        remap: {target: /task/target, grasp: /task/grasp}
                                    - include:
                                        file: subtrees/place.yaml
                                        remap: {target: /task/target, grasp: /task/grasp}
                              - sequence:
                                  name: Give up on this one  # both subtrees have backed out already
                                  children:
                                    - failure_is_success:
                                        child:
                                          open_gripper: {name: Let go}
                                    - failure_is_success:
                                        child:
                                          move_arm: {name: Arm tucked, pose: home, lift_first: 0.1, back_off: 0.25}
      - failure_is_success:
          name: Let go of anything still held (time may run out mid-place; the base cannot leave with it)
          child:
            open_gripper: {name: Let go to leave}
      - failure_is_success:
          name: Tuck the arm if it can (time may run out mid-reach)
          child:
            move_arm: {name: Arm tucked to leave, pose: home, lift_first: 0.1, back_off: 0.25}
      - leave_arena: {}
