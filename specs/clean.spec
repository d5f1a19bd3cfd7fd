# Clean the kitchen and the bathroom whenever they are dirty, but never clean
# the living room while a person is in it. The person is not in the living
# room for ever; the robot does not wait for that to clean elsewhere.
#   semplan simulate specs/clean.spec --scenario scenarios/clean-person-stays.yaml

map "../maps/house.yaml"
include "house-rules.spec"

sensor kitchen_dirty, bathroom_dirty, living_room_dirty, person_in_living_room
action clean kitchen, clean bathroom, clean living_room

the robot starts in bedroom

assume infinitely often not person_in_living_room

# cleaning happens in the room it cleans
never clean kitchen unless in kitchen
never clean bathroom unless in bathroom
never clean living_room unless in living_room
if person_in_living_room then never clean living_room

when kitchen_dirty, clean kitchen
when bathroom_dirty, clean bathroom
when living_room_dirty, clean living_room
