# RoboCup@Home 2018, Stage II: "Procter & Gamble Dishwasher Challenge" (DSPL & OPL).
# Points from the rulebook's score sheet (RoboCupAtHome/RuleBook, commit 643abf94, scoresheets/PnG.tex).
year: 2018
title: Procter & Gamble Dishwasher Challenge
source: RoboCup@Home rulebook 2018 (commit 643abf94), scoresheets/PnG.tex
time_limit: 600
total: 350
strategies: [direct, tray]    # the team carries to the racks and basket, or to the P&G tray
setup: >
  6 objects: 2 silverware, 3 tableware (at least one dish) and the Cascade Pod; the dishwasher open with all racks
  out; the tray on top of the dishwasher or on a rack; a dirty spot on the table. Safe placing: dumped or dropped
  objects are not scored. Major collisions stop the run.
items:
  - {item: Autonomously opening the dishwasher, points: 50, needs: door_opened}
  - {item: "Direct: tableware into a rack", points: 40, cap: 3, needs: placed, strategy: direct,
     classes: [dish, bowl, glass], regions: [lower_rack, upper_rack]}
  - {item: "Direct: cutlery into the basket", points: 40, cap: 2, needs: placed, strategy: direct,
     classes: [cutlery], regions: [basket]}
  - {item: "Tray: tableware into the tray", points: 30, cap: 3, needs: placed, strategy: tray,
     classes: [dish, bowl, glass], regions: [tray]}
  - {item: "Tray: cutlery into the tray", points: 35, cap: 2, needs: placed, strategy: tray,
     classes: [cutlery], regions: [tray]}
  - {item: Tray into the dishwasher, points: 40, needs: tray_in_dishwasher, strategy: tray}
  - {item: Cascade Pod in the soap compartment, points: 40, needs: pod_in_compartment, group: pod}
  - {item: Cascade Pod elsewhere in the dishwasher, points: 20, needs: pod_in_dishwasher, group: pod}
  - {item: Cleaning the spot, points: 50, needs: spot_cleaned}
  - {item: "Penalty: operator help to find the spot", points: -20, needs: human_help}
  - {item: "Penalty: smudging the spot", points: -20, needs: spot_smudged}
  - {item: Autonomously leaving the arena before time runs out, points: 10, needs: left_arena}
