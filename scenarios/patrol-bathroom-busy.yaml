# Someone goes into the bathroom just as the robot sets off for it, and stays
# for a long while.
#   semplan simulate specs/patrol-busy.spec --scenario scenarios/patrol-bathroom-busy.yaml
name: patrol, bathroom busy
description: the bathroom is occupied from step 1 to step 30
sensors: {bathroom_occupied: false}
events:
  - when: {at_step: 1}
    set: {bathroom_occupied: true}
  - when: {at_step: 30}
    set: {bathroom_occupied: false}
