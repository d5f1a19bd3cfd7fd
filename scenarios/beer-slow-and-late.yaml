# A slow grab and a late sensor. The first grab takes 6 s longer, and while the robot is at it
# the person shuts the bedroom door (at t=25 s, which without the delay would come after the
# robot had left the fridge); the robot opens it again on its way back. When the robot leaves
# the fridge the person shuts the fridge behind it, and fridge_door_open tells the controller
# so two samplings late.
#   semplan simulate specs/beer.spec --scenario scenarios/beer-slow-and-late.yaml
name: beer, slow grab, late fridge sensor
description: the first grab is held up 6 s and the bedroom door is shut meanwhile; a fridge close is reported 2 steps late
events:
  - when: {at_time: 25}                # during the held-up grab (it starts at t=22.1 s)
    close: bedroom_door
  - when: {robot_leaves: fridge}
    close: fridge_door
delays:
  - {grab: beer, seconds: 6, attempts: [1]}                  # only the first attempt
late_reports:
  - {sensor: fridge_door_open, steps_late: 2, changes: [2]}   # the robot opens it (change 1), the person shuts it (2)
