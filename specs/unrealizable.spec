# Deliberately unrealizable: patrol the bedroom and the kitchen.
#
# Why it cannot work: this spec does not include house-rules.spec, so nothing
# assumes that opening bedroom_door makes it open. The environment may keep the
# door closed for ever; a closed door blocks the only passage out of the
# bedroom (the compiler derives that from the map), and the robot, starting
# there, never reaches the kitchen. Include "house-rules.spec" (the assumption
# "after the robot opens bedroom_door, bedroom_door is open") to make it
# realizable.

map "../maps/house.yaml"

action open bedroom_door
never open bedroom_door unless in any of (bedroom, kitchen)

the robot starts in bedroom
initially bedroom_door is closed

patrol bedroom, kitchen
