# Dirt appears in the kitchen and the bathroom while the person sits in the
# living room for the whole run: the robot cleans both rooms at once.
#   semplan simulate specs/clean.spec --scenario scenarios/clean-person-stays.yaml
name: clean, person stays in the living room
description: the kitchen and the bathroom get dirty at steps 2 and 3; the person never leaves the living room
person: living_room
sensors: {kitchen_dirty: false, bathroom_dirty: false, living_room_dirty: false}
events:
  - when: {at_step: 2}
    set: {kitchen_dirty: true}
  - when: {at_step: 3}
    set: {bathroom_dirty: true}
