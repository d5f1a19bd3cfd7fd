# The beer errand on bench/maps/big-house.yaml: bedroom -> study -> living room
# -> kitchen -> fridge and back, through two doors a person may close.

map "maps/big-house.yaml"

sensor has_beer
action grab beer, open bedroom_door, open study_door, open fridge_door

the robot starts in bedroom
initially bedroom_door is closed and fridge_door is closed and not has_beer

after the robot opens bedroom_door, bedroom_door is open
after the robot opens study_door, study_door is open
after the robot opens fridge_door, fridge_door is open
never open bedroom_door unless in any of (bedroom, study)
never open study_door unless in any of (study, living_room)
never open fridge_door unless in fridge

assume if has_beer then next has_beer
infinitely often, if the robot grabs beer while fridge_door is open, has_beer

never grab beer unless in fridge and fridge_door is open
if has_beer then never grab beer
always avoid any of bathroom, laundry, hallway

when not has_beer, go to fridge
when in fridge and fridge_door is open and not has_beer, grab beer
infinitely often (has_beer and in bedroom)
