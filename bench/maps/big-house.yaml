# A larger house for bench/campaign.py, 16 m x 10 m, eight regions and four doors.
#
#   y=10 +---------+---------+-------------[fridge]+---------+
#        | bedroom door study |     kitchen         | laundry |
#   y=5  +---------+--door----+----passage----------+--door---+
#        | bathroom door      living_room    passage  hallway |
#   y=0  +---------+---------------------------------+---------+
#       x=0       x=4       x=8                     x=13      x=16
name: big-house
description: bedroom, study, kitchen with a fridge area, laundry, bathroom, living room and hallway
units: m

robot:
  radius: 0.2
  speed: 0.5
  start: [2.0, 7.5]

regions:
  bedroom:     {box: [0, 5, 4, 10]}
  study:       {box: [4, 5, 8, 10]}
  kitchen:     {box: [8, 5, 13, 10]}
  fridge:      {box: [11.7, 8.3, 12.95, 9.95]}
  laundry:     {box: [13, 5, 16, 10]}
  bathroom:    {box: [0, 0, 4, 5]}
  living_room: {box: [4, 0, 13, 5]}
  hallway:     {box: [13, 0, 16, 5]}

walls:
  - name: outer
    points: [[0, 0], [16, 0], [16, 10], [0, 10]]
    thickness: 0.1
    closed: true
  # x = 4: the bathroom door (y 1.5 to 2.5) and the bedroom door (y 6 to 7)
  - {name: west_1, points: [[4, 0], [4, 1.5]], thickness: 0.1}
  - {name: west_2, points: [[4, 2.5], [4, 6]], thickness: 0.1}
  - {name: west_3, points: [[4, 7], [4, 10]], thickness: 0.1}
  # y = 5: the study door (x 5 to 6.5), the kitchen passage (x 9 to 11), the laundry door (x 14 to 15)
  - {name: middle_1, points: [[0, 5], [5, 5]], thickness: 0.1}
  - {name: middle_2, points: [[6.5, 5], [9, 5]], thickness: 0.1}
  - {name: middle_3, points: [[11, 5], [14, 5]], thickness: 0.1}
  - {name: middle_4, points: [[15, 5], [16, 5]], thickness: 0.1}
  # x = 8 between the study and the kitchen; x = 13 with a passage (y 2 to 3.5) to the hallway
  - {name: study_kitchen, points: [[8, 5], [8, 10]], thickness: 0.1}
  - {name: east_1, points: [[13, 0], [13, 2]], thickness: 0.1}
  - {name: east_2, points: [[13, 3.5], [13, 10]], thickness: 0.1}

furniture:
  bed:          {box: [0.2, 8.0, 2.0, 9.8]}
  desk:         {box: [6.0, 9.2, 7.8, 9.9]}
  counter:      {box: [8.6, 9.35, 11.4, 9.95]}
  refrigerator: {box: [12.2, 9.3, 12.95, 9.95]}
  sofa:         {box: [8.0, 0.8, 9.0, 3.0]}
  washer:       {box: [15.2, 9.0, 15.9, 9.9]}
  bathtub:      {box: [0.1, 0.1, 1.8, 0.9]}

doors:
  bedroom_door:
    joins: [bedroom, study]
    opening: [[4, 6], [4, 7]]
    initially: closed
  study_door:
    joins: [study, living_room]
    opening: [[5, 5], [6.5, 5]]
    initially: open
  bathroom_door:
    joins: [bathroom, living_room]
    opening: [[4, 1.5], [4, 2.5]]
    initially: open
  laundry_door:
    joins: [laundry, hallway]
    opening: [[14, 5], [15, 5]]
    initially: open

containers:
  fridge_door:
    region: fridge
    initially: closed
    holds: [beer]

objects:
  beer: {in: fridge_door}
