# The busy household of faults-household.yaml, with a slow robot and sensors that report late:
#   semplan campaign specs/beer.spec --faults scenarios/faults-household-slow.yaml --runs 200
# Moves, grabs and opens are now and then held up (the clock runs on meanwhile, so the person's
# timed closes can fall inside them); has_beer and the door sensors sometimes reach the controller
# a sampling or two after the world changed.
name: household, slow and late
description: faults-household.yaml, plus held-up actions and late reports of has_beer and the doors
person:
  start: {bedroom: 1, kitchen: 2, living_room: 3, bathroom: 1}
  moves: 0.25                  # per step: walks to a neighbouring region
doors:
  bedroom_door:
    close: {per_second: 0.01}  # about once in 100 s of simulated time, also mid-move or mid-delay
    open: 0.05                 # per step
  bathroom_door: {close: 0.1, open: 0.1, near_person: true}
  fridge_door: {close: 0.2, near_person: true}
actions:
  - {grab: beer, probability: 0.3}       # each attempt, until the first success
  - {open: fridge_door, probability: 0.1}
  - {open: bedroom_door, probability: 0.1}
delays:                                   # per attempt: held up with this probability, for these seconds
  - {grab: beer, probability: 0.2, seconds: {uniform: [1, 8]}}
  - {open: fridge_door, probability: 0.1, seconds: {exponential: 3}}   # mean 3 s
  - {move: any, probability: 0.1, seconds: {exponential: 4}}           # every move, whatever its target
late_reports:                             # per change: reaches the controller late with this probability
  has_beer: {probability: 0.1, steps_late: {uniform: [1, 2]}}
  bedroom_door_open: {probability: 0.05, steps_late: 1}
  fridge_door_open: {probability: 0.05, steps_late: 1}
