# The household of scenarios/faults-household.yaml on bench/maps/big-house.yaml.
name: big household
person:
  start: {bedroom: 1, study: 1, kitchen: 2, living_room: 3, laundry: 1}
  moves: 0.25
doors:
  bedroom_door: {close: {per_second: 0.01}, open: 0.05}
  study_door: {close: 0.1, open: 0.1, near_person: true}
  laundry_door: {close: 0.1, open: 0.1, near_person: true}
  fridge_door: {close: 0.2, near_person: true}
actions:
  - {grab: beer, probability: 0.3}
  - {open: fridge_door, probability: 0.1}
  - {open: bedroom_door, probability: 0.1}
