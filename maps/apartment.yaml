# An apartment, 16 m x 10 m: a bedroom, bathroom and study off a hall along the
# north, a kitchen with a fridge area and a living room to the south, and a
# balcony off the living room. Coordinates in metres, x to the east, y to the
# north. Used by the request corpus of bench/nl.py as its fourth map.
#
#   y=10 +-----------+-----------+-----------+
#        | bedroom   | bathroom  |  study    |
#        | [wardrobe]| [basket]  |  desk     |
#   y=6  +--door-----+---door----+---door----+
#        |               hall                |
#   y=4  +-passage---+----+-passage----------+------+
#        | kitchen [fridge_area]  living_room  door balcony |
#        | [cupboard]|      sofa     tv      |      |
#   y=0  +-----------+-----------------------+------+
#       x=0         x=5                     x=14   x=16
name: apartment
description: bedroom, bathroom, study, hall, kitchen with a fridge area, living room and balcony
units: m

robot:
  radius: 0.2
  speed: 0.5
  start: [7.0, 5.0]

regions:
  bedroom:     {box: [0, 6, 5, 10]}
  bathroom:    {box: [5, 6, 9, 10]}
  study:       {box: [9, 6, 14, 10]}
  hall:        {box: [0, 4, 14, 6]}
  kitchen:     {box: [0, 0, 5, 4]}
  fridge_area: {box: [3.5, 2.3, 4.95, 3.95]}   # where the robot stands to use the fridge
  living_room: {box: [5, 0, 14, 4]}
  balcony:     {box: [14, 0, 16, 4]}

walls:
  - name: outer
    points: [[0, 0], [16, 0], [16, 4], [14, 4], [14, 10], [0, 10]]
    thickness: 0.1
    closed: true
  # y = 6 between the rooms of the north side and the hall; gaps for three doors
  - {name: north_1, points: [[0, 6], [2, 6]], thickness: 0.1}
  - {name: north_2, points: [[3, 6], [6.5, 6]], thickness: 0.1}
  - {name: north_3, points: [[7.5, 6], [11, 6]], thickness: 0.1}
  - {name: north_4, points: [[12, 6], [14, 6]], thickness: 0.1}
  - {name: bed_bath, points: [[5, 6], [5, 10]], thickness: 0.1}
  - {name: bath_study, points: [[9, 6], [9, 10]], thickness: 0.1}
  # y = 4 between the hall and the kitchen / living room; open passages at x 1.5-3.5 and 8-10
  - {name: south_1, points: [[0, 4], [1.5, 4]], thickness: 0.1}
  - {name: south_2, points: [[3.5, 4], [8, 4]], thickness: 0.1}
  - {name: south_3, points: [[10, 4], [14, 4]], thickness: 0.1}
  - {name: kitchen_living, points: [[5, 0], [5, 4]], thickness: 0.1}
  # x = 14 between the living room and the balcony; a gap for the balcony door
  - {name: balcony_1, points: [[14, 0], [14, 1.5]], thickness: 0.1}
  - {name: balcony_2, points: [[14, 2.5], [14, 4]], thickness: 0.1}

furniture:
  bed:          {box: [0.2, 7.6, 2.2, 9.8]}
  dresser:      {box: [3.8, 9.3, 4.9, 9.9]}
  bathtub:      {box: [5.1, 9.0, 6.8, 9.9]}
  desk:         {box: [12.0, 9.2, 13.9, 9.9]}
  bookshelf:    {box: [9.1, 9.4, 10.5, 9.9]}
  shoe_rack:    {box: [0.1, 4.1, 0.8, 5.9]}
  counter:      {box: [0.1, 3.3, 1.4, 3.95]}
  refrigerator: {box: [4.25, 3.3, 4.95, 3.95]}
  dining_table: {box: [1.5, 1.0, 3.0, 2.0]}
  sofa:         {box: [7.0, 0.2, 9.5, 1.1]}
  tv:           {box: [12.0, 3.4, 13.5, 3.9]}
  plant:        {box: [15.2, 3.0, 15.9, 3.9]}

doors:
  bedroom_door:
    joins: [bedroom, hall]
    opening: [[2, 6], [3, 6]]
    initially: closed
  bathroom_door:
    joins: [bathroom, hall]
    opening: [[6.5, 6], [7.5, 6]]
  study_door:
    joins: [study, hall]
    opening: [[11, 6], [12, 6]]
    initially: closed
  balcony_door:
    joins: [living_room, balcony]
    opening: [[14, 1.5], [14, 2.5]]
    initially: closed

containers:
  fridge:
    region: fridge_area
    initially: closed
    holds: [milk, juice]
  cupboard:
    region: kitchen
    initially: closed
    holds: [mug]
  wardrobe:
    region: bedroom
    initially: closed
    holds: [shirt]
  laundry_basket:
    region: bathroom
    initially: open

objects:
  milk:   {in: fridge}
  juice:  {in: fridge}
  mug:    {in: cupboard}
  shirt:  {in: wardrobe}
  towel:  {in: bathroom, at: [8.0, 7.0]}
  keys:   {in: hall, at: [13.0, 5.0]}
  remote: {in: living_room, at: [10.5, 1.5]}
  book:   {in: study, at: [10.5, 8.0]}
  plate:  {in: kitchen, at: [2.2, 1.1]}    # at the edge of the dining table, within reach
