# The beer task with nobody interfering: the world behaves exactly as the map
# describes it (bedroom_door and fridge_door start closed, the beer is in the fridge).
#   semplan simulate specs/beer.spec --scenario scenarios/beer-basic.yaml
name: beer, undisturbed
description: nobody else is home; every grab succeeds
