# Bring a beer from the fridge to the bedroom.
#
# The robot starts in the bedroom behind a closed door. It opens the door, goes
# through the kitchen to the fridge, opens the fridge, grabs the beer and comes
# back. A person may close doors behind it (it then opens them again), and a
# grab may fail, though not forever while the fridge is open.

map "../maps/house.yaml"
include "house-rules.spec"

sensor has_beer
action grab beer

the robot starts in bedroom
initially bedroom_door is closed and fridge_door is closed and not has_beer

# The world: once held, the beer stays held; grabbing at an open fridge
# eventually succeeds.
assume if has_beer then next has_beer
infinitely often, if the robot grabs beer while fridge_door is open, has_beer

# Grab only where it makes sense.
never grab beer unless in fridge and fridge_door is open
if has_beer then never grab beer

# Keep to the rooms the errand needs.
always avoid any of bathroom, living_room, hallway

# The errand: the beer in the bedroom is the goal, which the robot can only
# reach by keeping at the fridge (open, grab) until the grab succeeds.
when not has_beer, go to fridge
when in fridge and fridge_door is open and not has_beer, grab beer
infinitely often (has_beer and in bedroom)
