# A person closes the bedroom door once the robot has gone through it, so the
# robot finds it closed on the way back and has to open it again.
#   semplan simulate specs/beer.spec --scenario scenarios/beer-door-closed.yaml
name: beer, door closed behind the robot
description: the person in the bedroom closes bedroom_door after the robot passed it
person: bedroom
events:
  - when: {after_passing: bedroom_door}
    close: bedroom_door
