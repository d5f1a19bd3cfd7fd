# A flat where the shortest way from the corridor to the living room runs
# through the kitchen (issue 8): a spec that forbids the kitchen must still get
# the robot there, through the corridor door.
#
#   y=8 +---------+-----------------+-----------+
#       | corridor     kitchen  [fridge_area]   |
#       |         passage         | hallway     |
#   y=4 +-door----+----passage----+---passage---+
#       |                living_room            |
#   y=0 +---------------------------------------+
#      x=0       x=3              x=8          x=12
name: flat
description: corridor, kitchen with a fridge area, hallway and living room
units: m

robot:
  radius: 0.2
  speed: 0.5
  start: [2.5, 7.5]

regions:
  corridor:    {box: [0, 4, 3, 8]}
  kitchen:     {box: [3, 4, 8, 8]}
  fridge_area: {box: [6.5, 6.5, 7.95, 7.95]}
  hallway:     {box: [8, 4, 12, 8]}
  living_room: {box: [0, 0, 12, 4]}

walls:
  - name: outer
    points: [[0, 0], [12, 0], [12, 8], [0, 8]]
    thickness: 0.1
    closed: true
  # x = 3 between the corridor and the kitchen: an open passage from y 6 to 7.8
  - {name: corridor_kitchen, points: [[3, 4], [3, 6]], thickness: 0.1}
  # y = 4: the corridor door (x 0.4 to 1.4), the kitchen passage (x 4 to 7), the hallway passage (x 9 to 11)
  - {name: south_1, points: [[0, 4], [0.4, 4]], thickness: 0.1}
  - {name: south_2, points: [[1.4, 4], [4, 4]], thickness: 0.1}
  - {name: south_3, points: [[7, 4], [9, 4]], thickness: 0.1}
  - {name: south_4, points: [[11, 4], [12, 4]], thickness: 0.1}
  # x = 8 between the kitchen and the hallway
  - {name: kitchen_hall, points: [[8, 4], [8, 8]], thickness: 0.1}

furniture:
  counter:      {box: [3.6, 7.4, 6.2, 7.95]}
  refrigerator: {box: [7.3, 7.4, 7.95, 7.95]}

doors:
  corridor_door:
    joins: [corridor, living_room]
    opening: [[0.4, 4], [1.4, 4]]
    initially: open
