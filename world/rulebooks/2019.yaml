# RoboCup@Home 2019, Stage II: "Clean the Table" (Housekeeper).
# Points from the score sheet (RoboCupAtHome/RuleBook tag 2019.v1, scoresheets/CleanTable.tex); where the task
# text and the sheet disagree (handover -100 or -150), the sheet's figure.
year: 2019
title: Clean the Table
source: RoboCup@Home rulebook 2019 (tag 2019.v1), scoresheets/CleanTable.tex
time_limit: 600
strategies: [direct, tray]    # the team chooses the racks or the official tray
setup: >
  6 objects: 2 silverware, 3 tableware (at least one dish) and a dishwasher tab; the dishwasher open with the racks
  out by default (the team may ask for it closed). Safe placing applies.
items:
  - {item: "Main goal: all tableware and cutlery inside the dishwasher", points: 1000, needs: all_placed,
     strategy: direct, regions: [lower_rack, upper_rack, basket]}
  - {item: "Main goal: all tableware and cutlery inside the dishwasher (in the tray, the tray in a rack)",
     points: 1000, needs: all_placed, strategy: tray, regions: [tray], also: [tray_in_dishwasher]}
  - {item: "Penalty: pointing at an object", points: -50, cap: 5, needs: human_help}
  - {item: "Penalty: handover", points: -150, cap: 5, needs: human_help}
  - {item: "Penalty: bypassing tableware storage (a person places it)", points: -200, cap: 3, needs: human_help}
  - {item: "Penalty: bypassing cutlery storage (a person places it)", points: -250, cap: 2, needs: human_help}
  - {item: "Bonus: opening the door", points: 300, needs: door_opened}
  - {item: "Bonus: pulling out the racks", points: 300, needs: rack_pulled}
  - {item: "Bonus: Cascade Pod inside", points: 300, needs: pod_in_dishwasher}
  - {item: "Penalty: pointing at the pod", points: -100, needs: human_help}
  - {item: "Penalty: handing over the pod", points: -200, needs: human_help}
  - {item: "Bonus: autonomously leaving", points: 100, needs: left_arena}
