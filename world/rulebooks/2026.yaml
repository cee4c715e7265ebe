# RoboCup@Home 2026: the dishwasher part of the "Pick and Place Challenge" (RoboCupAtHome/RuleBook tag 2026.2,
# tasks/PickAndPlaceChallenge.tex, scoresheets/PickAndPlaceChallenge.tex). The sheet counts 12 picks and places
# over the whole challenge (dishwasher, trash, cabinet, breakfast); here only what goes into the dishwasher.
year: 2026
title: Pick and Place Challenge (tidy the dining table into the dishwasher)
source: RoboCup@Home rulebook 2026 (tag 2026.2), scoresheets/PickAndPlaceChallenge.tex
time_limit: 420
setup: >
  6 objects on the table, possibly stacked; the dishwasher closed by default (help opening or closing it is not
  penalised). 7 minutes.
items:
  - {item: Pick, points: 50, cap: 12, needs: picked, classes: [dish, bowl, glass, cutlery, drink, tab]}
  - {item: "Pick: first pick", points: 100, cap: 1, needs: first_pick, classes: [dish, bowl, glass, cutlery, drink, tab]}
  - {item: "Pick: cutlery", points: 50, cap: 12, needs: picked, classes: [cutlery]}
  - {item: "Pick: plate", points: 100, cap: 12, needs: picked, classes: [dish]}
  - {item: "Pick: tab", points: 100, cap: 12, needs: picked, classes: [tab]}
  - {item: "Pick: from the floor", points: 30, cap: 12, needs: picked_from_floor,
     classes: [dish, bowl, glass, cutlery, drink, tab]}
  - {item: Place, points: 40, cap: 12, needs: placed, classes: [dish, bowl, glass, cutlery],
     regions: [lower_rack, upper_rack, basket]}
  - {item: "Place: correctly in the dishwasher", points: 70, cap: 12, needs: correct_placement,
     classes: [dish, bowl, glass, cutlery], regions: [lower_rack, upper_rack, basket]}
  - {item: "Place: tab slot", points: 160, needs: pod_in_compartment}
  - {item: Rack pull without help, points: 100, needs: rack_pulled}
  - {item: Rack push without help, points: 100, needs: rack_pushed}
  - {item: Door open without help, points: 200, needs: door_opened}
  - {item: Door close without help, points: 200, needs: door_closed}
  - {item: "Penalty: object thrown or dropped", points: -40, cap: 12, needs: dropped,
     classes: [dish, bowl, glass, cutlery, drink, tab]}
  - {item: "Penalty: handover", points: -100, cap: 12, needs: human_help}
