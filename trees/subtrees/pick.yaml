name: pick
description: >
  Pick the target as the paper's team did: drive the base to where the arm reaches it with its class's grasp, look
  again from close up and re-detect it, reach (pre-grasp, slow straight approach), close, lift, hold still for a
  moment above the table (an object that slips out then falls back onto it, not to the floor), back off, and check
  with the camera that it has left the table. A failed attempt is counted for that object and the pick is tried
  again, at most 3 times in all (the paper's bound). Before the next attempt the robot looks for the object again:
  where it was, else along the whole table (one that slipped in the lift may have fallen elsewhere).
inputs: [target]  # written by the including tree before the include runs
root:
  retry:
    name: Up to 3 attempts
    attempts: 3
    child:
      selector:
        name: Attempt, or count the failure
        children:
          - sequence:
              name: One attempt
              children:
                - move_arm: {name: Arm ready above the table, pose: pregrasp_high, lift_first: 0.05, back_off: 0.25}
                - approach_base: {target: target, pose: approach_pose}
                - look_at: {name: Look at the target, at: target, target: target}
                - perceive_table: {name: Perceive from close up, objects: close_objects, tag: perceive_close}
                - update_target: {name: Re-detect the target, target: target, objects: close_objects, updated: target,
                                 keep_if_missing: true}
                - reach: {target: target, grasp: grasp}
                - grasp: {opening: opening}
                - lift: {grasp: grasp}
                - wait: {name: Let the grasp settle above the table, seconds: 1.0}
                - holding: {name: Still holding it above the table}
                - failure_is_success:
                    name: Back off if there is room
                    child:
                      move_base: {name: Back off, dx: -0.3}
                - carry: {name: Hold it close}
                - verify_grasp: {target: target, opening: opening, grasp: grasp}
          - sequence:
              name: Count the failure
              children:
                - mark_failed: {target: target}
                - open_gripper: {name: Let go}
                - move_arm: {name: Hand up, pose: pregrasp_high, lift_first: 0.1, back_off: 0.25}
                - failure_is_success:
                    name: Step back if there is room
                    child:
                      move_base: {name: Step back, dx: -0.15}
                - failure_is_success:
                    name: Find it again (an object that slipped may lie elsewhere now)
                    child:
                      selector:
                        name: Where it was, or anywhere on the table
                        children:
                          - sequence:
                              name: Still where it was
                              children:
                                - look_at: {name: Look where it was, at: target, target: target}
                                - perceive_table: {name: Look again from here, objects: retry_objects,
                                                   tag: perceive_retry}
                                - update_target: {name: Seen where it was, target: target, objects: retry_objects,
                                                 updated: target}
                          - sequence:
                              name: Anywhere on the table
                              children:
                                - move_arm: {name: Arm tucked to look, pose: home, lift_first: 0.05, back_off: 0.25}
                                - navigate_to: {name: Back to the table to look, place: table}
                                - failure_is_success:
                                    child:
                                      move_base: {name: Step back to look again, dx: -0.2}
                                - perceive_table: {name: Look along the table again, objects: retry_objects,
                                                   scan: [0.35, 0.0, -0.35]}
                                - update_target: {name: Seen elsewhere, target: target, objects: retry_objects,
                                                 updated: target, max_distance: 0.6}
                - always_failure: {name: Attempt failed}
