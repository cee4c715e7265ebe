# Everyday tables: what a team meets at a venue instead of the 2018 set. 5 to 8 objects, cups beside glasses,
# knives beside forks and spoons, colours from wide palettes (white, black, clear, and pairs that hardly differ:
# red and pink, green and lime, blue and cyan), some objects against each other, tables of three woods and
# heights, warm and cold light. The arena (dishwasher, sensor, referee, places) is the 2018 scenario's.
name: everyday
description: 5-8 everyday objects, wide palettes, touching pairs, varied tables and light
base: pgdc2018
objects:
  count: [5, 8]
  classes: {dish: 1.0, bowl: 1.0, glass: 1.2, cutlery: 1.6}
  at_least: {dish: 1, cutlery: 1}
  kinds:
    dish: {plate: 1}
    bowl: {bowl: 1}
    glass: {glass: 1, cup: 1}
    cutlery: {fork: 1, spoon: 1, knife: 1}
  colours:
    dish: [red, white, blue, yellow, black, green, pink]
    bowl: [green, white, orange, purple, lime, black, cyan]
    glass: [clear, blue, cyan, red, white, purple]
    cutlery: [blue, orange, black, white, steel, pink, green, red]
  touching: 0.15
table:
  colours: [light_wood, dark_wood, white, grey]
  height: [0.72, 0.78]
  depth: [0.75, 0.9]
  width: [1.1, 1.4]
lighting:
  intensity: [0.5, 1.0]
  ambient: [0.22, 0.45]
  colour_temperature: [2900, 6500]
