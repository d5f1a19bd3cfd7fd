# A guard round: look into the kitchen and the hallway for ever, and close the
# bathroom door whenever someone leaves it open. A door left open is served
# first, not after the rest of the round.
#   semplan simulate specs/guard.spec --scenario scenarios/guard-door-opened.yaml

map "../maps/house.yaml"
include "house-rules.spec"

action close bathroom_door

the robot starts in living_room

after the robot closes bathroom_door, bathroom_door is closed
never close bathroom_door unless next to bathroom_door
never (open bathroom_door and close bathroom_door)

patrol kitchen, hallway
when bathroom_door is open, close bathroom_door
