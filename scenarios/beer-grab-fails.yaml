# The first grasp slips: has_beer stays false, the robot sees it and grabs again.
#   semplan simulate specs/beer.spec --scenario scenarios/beer-grab-fails.yaml
name: beer, first grab fails
description: the first attempt to grab the beer fails, the second succeeds
faults:
  - grab: beer
    fails: 1
