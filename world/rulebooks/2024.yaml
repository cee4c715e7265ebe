# RoboCup@Home 2024, Stage II: "Clean the Table" (RoboCupAtHome/RuleBook tag 2024.1, tasks/CleanTable.tex).
year: 2024
title: Clean the Table
source: RoboCup@Home rulebook 2024 (tag 2024.1), tasks/CleanTable.tex score sheet
time_limit: 600
strategies: [direct, tray]    # declared half an hour before: rack or tray
setup: >
  5 objects: 2 cutlery and 3 tableware (at least one dish); the dishwasher tab at an announced place. The team
  declares rack or tray, and whether the door should be closed and the rack pushed in.
items:
  - {item: Navigate to the table, points: 15, needs: reached_table}
  - {item: Pick cup / bowl, points: 40, cap: 2, needs: picked, classes: [glass, bowl]}
  - {item: Pick plate, points: 50, cap: 1, needs: picked, classes: [dish]}
  - {item: Pick cutlery, points: 80, cap: 2, needs: picked, classes: [cutlery]}
  - {item: Place inside, points: 50, cap: 5, needs: placed, strategy: direct,
     classes: [dish, bowl, glass, cutlery], regions: [lower_rack, upper_rack, basket]}
  - {item: Place inside (the tray), points: 50, cap: 5, needs: placed, strategy: tray,
     classes: [dish, bowl, glass, cutlery], regions: [tray]}
  - {item: Correct placement, points: 50, cap: 5, needs: correct_placement,
     classes: [dish, bowl, glass, cutlery], regions: [lower_rack, upper_rack, basket]}
  - {item: "Bonus: pull out rack", points: 100, needs: rack_pulled}
  - {item: "Bonus: push in rack", points: 100, needs: rack_pushed}
  - {item: "Bonus: open door", points: 200, needs: door_opened}
  - {item: "Bonus: close door", points: 200, needs: door_closed}
  - {item: "Bonus: pick tab", points: 100, needs: pod_picked}
  - {item: "Bonus: place tab in its hatch", points: 200, needs: pod_in_compartment}
  - {item: "Penalty: pointing", points: -20, cap: 5, needs: human_help}
  - {item: "Penalty: handover", points: -70, cap: 5, needs: human_help}
  - {item: "Penalty: a person places an object", points: -180, cap: 5, needs: human_help}
