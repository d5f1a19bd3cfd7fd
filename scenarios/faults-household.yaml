# A busy household for fault campaigns on maps/house.yaml:
#   semplan campaign specs/beer.spec --faults scenarios/faults-household.yaml --runs 10000
# A person walks between the rooms and closes or opens the doors next to them;
# someone shuts the bedroom door at random moments; grabs and opens sometimes fail.
name: household
description: a person walks around and works the doors; grabs and opens fail now and then
person:
  start: {bedroom: 1, kitchen: 2, living_room: 3, bathroom: 1}
  moves: 0.25                  # per step: walks to a neighbouring region
doors:
  bedroom_door:
    close: {per_second: 0.01}  # about once in 100 s of simulated time, also mid-move
    open: 0.05                 # per step
  bathroom_door: {close: 0.1, open: 0.1, near_person: true}
  fridge_door: {close: 0.2, near_person: true}
actions:
  - {grab: beer, probability: 0.3}       # each attempt, until the first success
  - {open: fridge_door, probability: 0.1}
  - {open: bedroom_door, probability: 0.1}
