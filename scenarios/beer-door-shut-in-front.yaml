# The robot has opened the bedroom door and sets off for the kitchen (t=5.8 s);
# a moment later the person shuts the door in front of it. The robot stops at
# the closed door, the controller is re-entered where the robot really is (in
# the bedroom, the door closed), opens the door again and goes on.
#   semplan simulate specs/beer.spec --scenario scenarios/beer-door-shut-in-front.yaml
#   (with --no-reenter the run stops, blocked, at the door)
name: beer, door shut in front of the robot
description: the person in the bedroom closes bedroom_door while the robot is on its way through it
person: bedroom
events:
  - when: {at_time: 6.0}
    close: bedroom_door
