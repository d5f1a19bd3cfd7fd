# A small flat, 12 m x 8 m. Coordinates in metres, x to the east, y to the north.
# Rooms are drawn to the centre lines of the walls between them.
#
#   y=8 +-----------+----------------+-----------+
#       | bedroom   |    kitchen  [fridge]       |
#       |  bed  wardrobe   counter   |  hallway  |
#       |          door              |           |
#   y=4 +-----------+---  passage ---+-- gap ----+
#       | bathroom  door      living_room        |
#       |  bathtub  |     sofa            tv     |
#   y=0 +-----------+----------------------------+
#      x=0         x=4              x=9         x=12
name: house
description: a flat with a bedroom, kitchen, living room, bathroom and hallway
units: m

robot:
  radius: 0.2
  speed: 0.5
  start: [2.5, 5.0]

regions:
  bedroom:     {box: [0, 4, 4, 8]}
  kitchen:     {box: [4, 4, 9, 8]}
  fridge:      {box: [7.7, 6.3, 8.95, 7.95]}   # where the robot stands to use the fridge
  living_room: {box: [4, 0, 12, 4]}
  bathroom:    {box: [0, 0, 4, 4]}
  hallway:     {box: [9, 4, 12, 8]}

walls:
  - name: outer
    points: [[0, 0], [12, 0], [12, 8], [0, 8]]
    thickness: 0.1
    closed: true
  # x = 4, bathroom and bedroom on the west side; gaps for both doors
  - {name: west_1, points: [[4, 0], [4, 1.5]], thickness: 0.1}
  - {name: west_2, points: [[4, 2.5], [4, 5.5]], thickness: 0.1}
  - {name: west_3, points: [[4, 6.5], [4, 8]], thickness: 0.1}
  # y = 4 between bathroom and bedroom
  - {name: bath_bed, points: [[0, 4], [4, 4]], thickness: 0.1}
  # y = 4 between the living room and kitchen/hallway; open passages at x 5.5-7.5 and 10-11.2
  - {name: middle_1, points: [[4, 4], [5.5, 4]], thickness: 0.1}
  - {name: middle_2, points: [[7.5, 4], [10, 4]], thickness: 0.1}
  - {name: middle_3, points: [[11.2, 4], [12, 4]], thickness: 0.1}
  # x = 9 between kitchen and hallway
  - {name: kitchen_hall, points: [[9, 4], [9, 8]], thickness: 0.1}

furniture:
  bed:            {box: [0.2, 5.6, 2.0, 7.8]}
  wardrobe:       {box: [2.8, 7.3, 3.9, 7.9]}
  kitchen_counter: {box: [4.6, 7.35, 7.4, 7.95]}
  refrigerator:   {box: [8.2, 7.3, 8.95, 7.95]}
  dining_table:   {box: [5.8, 5.2, 7.0, 6.2]}
  sofa:           {box: [8.6, 0.9, 9.5, 3.0]}
  tv:             {box: [11.5, 1.2, 11.9, 2.7]}
  bathtub:        {box: [0.1, 0.1, 1.8, 0.9]}
  shoe_cabinet:   {box: [11.4, 6.5, 11.95, 7.9]}

doors:
  bedroom_door:
    joins: [bedroom, kitchen]
    opening: [[4, 5.5], [4, 6.5]]
    initially: closed
  bathroom_door:
    joins: [bathroom, living_room]
    opening: [[4, 1.5], [4, 2.5]]
    initially: open

containers:
  fridge_door:
    region: fridge
    initially: closed
    holds: [beer]

objects:
  beer: {in: fridge_door}
  cup:  {in: kitchen, at: [6.0, 7.65]}
  book: {in: living_room, at: [9.0, 1.5]}
