# Patrol the living room and the hallway, never setting a wheel in the kitchen
# (issue 8): on maps/flat.yaml the shortest way from the corridor to the living
# room runs through the kitchen, so every move must keep to the two regions
# the controller chose and take the corridor door instead.

map "../maps/flat.yaml"

always avoid any of kitchen, fridge_area
patrol living_room, hallway
