# RoboCup@Home 2025, Stage II: "Clean the Table" (RoboCupAtHome/RuleBook tag 2025.1).
year: 2025
title: Clean the Table
source: RoboCup@Home rulebook 2025 (tag 2025.1), Clean the Table score sheet
time_limit: 600
setup: >
  7 objects: 2 cutlery, 3 tableware (at least one dish) and 2 drinks for the trash bin; items may be stacked.
  Optional: wipe where each drink stood, and the tab.
items:
  - {item: Navigate, points: 15, needs: reached_table}
  - {item: Pick cup / bowl / drinks, points: 50, cap: 4, needs: picked, classes: [glass, bowl, drink]}
  - {item: Pick cutlery, points: 80, cap: 2, needs: picked, classes: [cutlery]}
  - {item: Pick plate, points: 100, cap: 1, needs: picked, classes: [dish]}
  - {item: Place in dishwasher, points: 50, cap: 5, needs: placed, classes: [dish, bowl, glass, cutlery],
     regions: [lower_rack, upper_rack, basket]}
  - {item: Correct placement, points: 75, cap: 5, needs: correct_placement, classes: [dish, bowl, glass, cutlery],
     regions: [lower_rack, upper_rack, basket]}
  - {item: Drink into the trash, points: 50, cap: 2, needs: drink_in_trash, classes: [drink]}
  - {item: "Bonus: pull out the rack", points: 100, needs: rack_pulled}
  - {item: "Bonus: push in the rack", points: 100, needs: rack_pushed}
  - {item: "Bonus: open the door", points: 200, needs: door_opened}
  - {item: "Bonus: close the door", points: 200, needs: door_closed}
  - {item: "Bonus: pick tab", points: 100, needs: pod_picked}
  - {item: "Bonus: tab in hatch", points: 200, needs: pod_in_compartment}
  - {item: "Bonus: wiping", points: 50, cap: 2, needs: wiped}
  - {item: "Bonus: autonomous pick of any object", points: 50, needs: any_picked}
  - {item: "Bonus: autonomous place of any object", points: 50, needs: any_placed}
  - {item: "Penalty: handover of cup / bowl / drinks", points: -50, cap: 3, needs: human_help}
  - {item: "Penalty: handover of cutlery", points: -80, cap: 2, needs: human_help}
  - {item: "Penalty: handover of plate", points: -100, needs: human_help}
  - {item: "Penalty: a person places in the dishwasher", points: -50, cap: 5, needs: human_help}
  - {item: "Penalty: a person places in the trash", points: -50, cap: 2, needs: human_help}
  - {item: "Penalty: pointing at the trash bin", points: -25, cap: 2, needs: human_help}
