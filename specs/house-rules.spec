# Safety knowledge about the house of maps/house.yaml, shared by the task specs.
# Include it from a task file:  include "house-rules.spec"

map "../maps/house.yaml"

# What the robot can do to the house.
action open bedroom_door, open bathroom_door, open fridge_door

# Door dynamics. Opening a door makes it open at the next step; nothing else is
# assumed: a person may close (or open) any door at any time, so a door the robot
# did not just open may be closed.
after the robot opens bedroom_door, bedroom_door is open
after the robot opens bathroom_door, bathroom_door is open
after the robot opens fridge_door, fridge_door is open

# A closed door blocks the passage it closes (the compiler derives the same
# rules from the map; they are spelled out here as documentation).
if bedroom_door is closed then the robot never moves from bedroom to kitchen
if bedroom_door is closed then the robot never moves from kitchen to bedroom
if bathroom_door is closed then the robot never moves from bathroom to living_room
if bathroom_door is closed then the robot never moves from living_room to bathroom

# The robot opens only what is within reach.
never open bedroom_door unless in any of (bedroom, kitchen)
never open bathroom_door unless in any of (bathroom, living_room)
never open fridge_door unless in fridge
