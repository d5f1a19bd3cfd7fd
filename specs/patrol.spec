# Patrol the kitchen, the living room and the hallway for ever, but keep out of
# a person's way: never walk into a room where a person is sensed, and leave a
# room as soon as a person is sensed in it.

map "../maps/house.yaml"
include "house-rules.spec"

sensor person_in_kitchen, person_in_living_room, person_in_hallway

the robot starts in living_room
patrol kitchen, living_room, hallway
always avoid any of bedroom, bathroom

# One person, who is in at most one room at a time and does not stay anywhere
# for ever.
assume never (person_in_kitchen and person_in_living_room)
assume never (person_in_kitchen and person_in_hallway)
assume never (person_in_living_room and person_in_hallway)
assume infinitely often not person_in_kitchen
assume infinitely often not person_in_living_room
assume infinitely often not person_in_hallway

# Do not enter where the person is ...
if person_in_kitchen then the robot never moves to kitchen
if person_in_living_room then the robot never moves to living_room
if person_in_hallway then the robot never moves to hallway

# ... and leave when the person comes in ("in kitchen" includes the fridge area in it).
if person_in_kitchen and in kitchen then next not in kitchen
if person_in_living_room and in living_room then next not in living_room
if person_in_hallway and in hallway then next not in hallway
