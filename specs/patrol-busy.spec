# Patrol the bathroom, the kitchen and the bedroom; keep out of the bathroom
# while it is occupied. Nobody stays in the bathroom for ever. While it is
# occupied the robot goes on with the other rooms instead of waiting.
#   semplan simulate specs/patrol-busy.spec --scenario scenarios/patrol-bathroom-busy.yaml

map "../maps/house.yaml"
include "house-rules.spec"

sensor bathroom_occupied

the robot starts in living_room
patrol bathroom, kitchen, bedroom

assume infinitely often not bathroom_occupied
if bathroom_occupied then the robot never moves to bathroom
if bathroom_occupied and in bathroom then next not in bathroom
