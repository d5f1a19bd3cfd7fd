# Safety knowledge about the apartment of maps/apartment.yaml, shared by the task specs.
# Include it from a task file:  include "apartment-rules.spec"
# The rules quantify over the map ("each door", "each container"): one clause per
# door or container of the map, "it" naming the one the clause is about.

map "../maps/apartment.yaml"

# What the robot can do to the apartment.
action open each door, open each container

# Door dynamics. Opening a door makes it open at the next step; nothing else is
# assumed: a person may close (or open) any door at any time, so a door the robot
# did not just open may be closed.
after the robot opens each door, it is open
after the robot opens each container, it is open

# A closed door blocks the passage it closes. The compiler derives this from the
# map for every door the robot can reach, as if this file said
#   if each door is closed then the robot never moves through it

# The robot opens only what is within reach: a door from either room it joins,
# a container from the area it stands in.
never open each door unless next to it
never open each container unless next to it
