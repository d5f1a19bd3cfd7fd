# expect: 2:1: the floorplan must be a mapping, not a list
- robot
- regions
