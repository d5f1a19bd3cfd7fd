# An office floor, 48 m x 16 m: eight offices along the north wall, a corridor of
# four segments (open to each other), and reception, a kitchen with a fridge area,
# a mail room, a meeting room, three offices and a server room along the south
# wall. Every room but reception has a door to the corridor; anyone on the floor
# may close any door. Coordinates in metres, x to the east, y to the north.
#
#   y=16 +-----+-----+-----+-----+-----+-----+-----+-----+
#        | o1  | o2  | o3  | o4  | o5  | o6  | o7  | o8  |
#   y=10 +--d--+--d--+--d--+--d--+--d--+--d--+--d--+--d--+
#        | corridor_1  | corridor_2 | corridor_3 | corridor_4 |
#   y=6  +-gap-+--d--+--d--+--d--+--d--+--d--+--d--+--d--+
#        | rec | kit | mail| meet| o9  | o10 | o11 | srv |
#   y=0  +-----+-----+-----+-----+-----+-----+-----+-----+
#       x=0    6     12    18    24    30    36    42    48
name: office
description: an office floor with 20 rooms, 15 doors, 3 containers
units: m

robot:
  radius: 0.2
  speed: 0.5
  start: [3.0, 2.0]

regions:
  office_1: {box: [0, 10, 6, 16]}
  office_2: {box: [6, 10, 12, 16]}
  office_3: {box: [12, 10, 18, 16]}
  office_4: {box: [18, 10, 24, 16]}
  office_5: {box: [24, 10, 30, 16]}
  office_6: {box: [30, 10, 36, 16]}
  office_7: {box: [36, 10, 42, 16]}
  office_8: {box: [42, 10, 48, 16]}
  corridor_1: {box: [0, 6, 12, 10]}
  corridor_2: {box: [12, 6, 24, 10]}
  corridor_3: {box: [24, 6, 36, 10]}
  corridor_4: {box: [36, 6, 48, 10]}
  reception: {box: [0, 0, 6, 6]}
  kitchen: {box: [6, 0, 12, 6]}
  mail_room: {box: [12, 0, 18, 6]}
  meeting_room: {box: [18, 0, 24, 6]}
  office_9: {box: [24, 0, 30, 6]}
  office_10: {box: [30, 0, 36, 6]}
  office_11: {box: [36, 0, 42, 6]}
  server_room: {box: [42, 0, 48, 6]}
  fridge_area: {box: [10.4, 0.1, 11.95, 1.8]}   # where the robot stands to use the fridge

walls:
  - name: outer
    points: [[0, 0], [48, 0], [48, 16], [0, 16]]
    thickness: 0.1
    closed: true
  - {name: north_0, points: [[0, 10], [2.5, 10]], thickness: 0.1}
  - {name: north_1, points: [[3.5, 10], [8.5, 10]], thickness: 0.1}
  - {name: north_2, points: [[9.5, 10], [14.5, 10]], thickness: 0.1}
  - {name: north_3, points: [[15.5, 10], [20.5, 10]], thickness: 0.1}
  - {name: north_4, points: [[21.5, 10], [26.5, 10]], thickness: 0.1}
  - {name: north_5, points: [[27.5, 10], [32.5, 10]], thickness: 0.1}
  - {name: north_6, points: [[33.5, 10], [38.5, 10]], thickness: 0.1}
  - {name: north_7, points: [[39.5, 10], [44.5, 10]], thickness: 0.1}
  - {name: north_8, points: [[45.5, 10], [48, 10]], thickness: 0.1}
  - {name: south_0, points: [[0, 6], [1.5, 6]], thickness: 0.1}
  - {name: south_1, points: [[4.5, 6], [8.5, 6]], thickness: 0.1}
  - {name: south_2, points: [[9.5, 6], [14.5, 6]], thickness: 0.1}
  - {name: south_3, points: [[15.5, 6], [20.5, 6]], thickness: 0.1}
  - {name: south_4, points: [[21.5, 6], [26.5, 6]], thickness: 0.1}
  - {name: south_5, points: [[27.5, 6], [32.5, 6]], thickness: 0.1}
  - {name: south_6, points: [[33.5, 6], [38.5, 6]], thickness: 0.1}
  - {name: south_7, points: [[39.5, 6], [44.5, 6]], thickness: 0.1}
  - {name: south_8, points: [[45.5, 6], [48, 6]], thickness: 0.1}
  - {name: north_side_1, points: [[6, 10], [6, 16]], thickness: 0.1}
  - {name: south_side_1, points: [[6, 0], [6, 6]], thickness: 0.1}
  - {name: north_side_2, points: [[12, 10], [12, 16]], thickness: 0.1}
  - {name: south_side_2, points: [[12, 0], [12, 6]], thickness: 0.1}
  - {name: north_side_3, points: [[18, 10], [18, 16]], thickness: 0.1}
  - {name: south_side_3, points: [[18, 0], [18, 6]], thickness: 0.1}
  - {name: north_side_4, points: [[24, 10], [24, 16]], thickness: 0.1}
  - {name: south_side_4, points: [[24, 0], [24, 6]], thickness: 0.1}
  - {name: north_side_5, points: [[30, 10], [30, 16]], thickness: 0.1}
  - {name: south_side_5, points: [[30, 0], [30, 6]], thickness: 0.1}
  - {name: north_side_6, points: [[36, 10], [36, 16]], thickness: 0.1}
  - {name: south_side_6, points: [[36, 0], [36, 6]], thickness: 0.1}
  - {name: north_side_7, points: [[42, 10], [42, 16]], thickness: 0.1}
  - {name: south_side_7, points: [[42, 0], [42, 6]], thickness: 0.1}

furniture:
  desk_office_1: {box: [0.5, 14.6, 2.5, 15.8]}
  desk_office_2: {box: [6.5, 14.6, 8.5, 15.8]}
  desk_office_3: {box: [12.5, 14.6, 14.5, 15.8]}
  desk_office_4: {box: [18.5, 14.6, 20.5, 15.8]}
  desk_office_5: {box: [24.5, 14.6, 26.5, 15.8]}
  desk_office_6: {box: [30.5, 14.6, 32.5, 15.8]}
  desk_office_7: {box: [36.5, 14.6, 38.5, 15.8]}
  desk_office_8: {box: [42.5, 14.6, 44.5, 15.8]}
  desk_office_9: {box: [24.5, 0.2, 26.5, 1.4]}
  desk_office_10: {box: [30.5, 0.2, 32.5, 1.4]}
  desk_office_11: {box: [36.5, 0.2, 38.5, 1.4]}
  reception_desk: {box: [0.4, 3.5, 2.6, 4.3]}
  kitchen_counter: {box: [6.2, 0.1, 9.0, 0.7]}
  refrigerator: {box: [11.2, 0.1, 11.95, 0.9]}
  mail_shelves: {box: [12.2, 0.1, 17.8, 0.7]}
  meeting_table: {box: [19.5, 2.0, 22.5, 3.5]}
  server_racks: {box: [43.0, 0.5, 47.5, 1.5]}

doors:
  office_1_door:
    joins: [office_1, corridor_1]
    opening: [[2.5, 10], [3.5, 10]]
  office_2_door:
    joins: [office_2, corridor_1]
    opening: [[8.5, 10], [9.5, 10]]
  office_3_door:
    joins: [office_3, corridor_2]
    opening: [[14.5, 10], [15.5, 10]]
  office_4_door:
    joins: [office_4, corridor_2]
    opening: [[20.5, 10], [21.5, 10]]
    initially: closed
  office_5_door:
    joins: [office_5, corridor_3]
    opening: [[26.5, 10], [27.5, 10]]
  office_6_door:
    joins: [office_6, corridor_3]
    opening: [[32.5, 10], [33.5, 10]]
  office_7_door:
    joins: [office_7, corridor_4]
    opening: [[38.5, 10], [39.5, 10]]
    initially: closed
  office_8_door:
    joins: [office_8, corridor_4]
    opening: [[44.5, 10], [45.5, 10]]
  kitchen_door:
    joins: [kitchen, corridor_1]
    opening: [[8.5, 6], [9.5, 6]]
  mail_room_door:
    joins: [mail_room, corridor_2]
    opening: [[14.5, 6], [15.5, 6]]
    initially: closed
  meeting_room_door:
    joins: [meeting_room, corridor_2]
    opening: [[20.5, 6], [21.5, 6]]
  office_9_door:
    joins: [office_9, corridor_3]
    opening: [[26.5, 6], [27.5, 6]]
  office_10_door:
    joins: [office_10, corridor_3]
    opening: [[32.5, 6], [33.5, 6]]
  office_11_door:
    joins: [office_11, corridor_4]
    opening: [[38.5, 6], [39.5, 6]]
  server_room_door:
    joins: [server_room, corridor_4]
    opening: [[44.5, 6], [45.5, 6]]
    initially: closed

containers:
  fridge:
    region: fridge_area
    initially: closed
    holds: [milk]
  supply_cabinet:
    region: mail_room
    initially: closed
    holds: [parcel]
  out_tray:
    region: reception
    initially: open

objects:
  parcel: {in: supply_cabinet}
  milk: {in: fridge}
  mug: {in: kitchen, at: [7.5, 3.0]}
  laptop: {in: meeting_room, at: [21.0, 3.25]}
