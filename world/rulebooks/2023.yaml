# RoboCup@Home 2023, Stage II: "Clean the Table" (RoboCupAtHome/RuleBook tag 2023.1, tasks/CleanTable.tex).
year: 2023
title: Clean the Table
source: RoboCup@Home rulebook 2023 (tag 2023.1), tasks/CleanTable.tex score sheet
time_limit: 600
strategies: [direct, tray]    # declared half an hour before: rack or tray
setup: >
  5 objects: 2 cutlery and 3 tableware (at least one dish); the dishwasher tab at an announced place. The team
  declares rack or tray, and whether the door should be closed and the rack pushed in. Correct placement: as a
  person would put it.
items:
  - {item: Picking, points: 60, cap: 5, needs: picked, classes: [dish, bowl, glass, cutlery]}
  - {item: Placing in the dishwasher, points: 180, cap: 5, needs: placed, strategy: direct,
     classes: [dish, bowl, glass, cutlery], regions: [lower_rack, upper_rack, basket]}
  - {item: Placing in the dishwasher (the tray), points: 180, cap: 5, needs: placed, strategy: tray,
     classes: [dish, bowl, glass, cutlery], regions: [tray]}
  - {item: "Bonus: door", points: 200, needs: door_opened}
  - {item: "Bonus: rack", points: 100, needs: rack_pulled}
  - {item: "Bonus: correct placement", points: 40, cap: 5, needs: correct_placement,
     classes: [dish, bowl, glass, cutlery], regions: [lower_rack, upper_rack, basket]}
  - {item: "Bonus: tab", points: 300, needs: pod_in_compartment}
  - {item: "Penalty: pointing", points: -25, cap: 5, needs: human_help}
  - {item: "Penalty: handover", points: -60, cap: 5, needs: human_help}
