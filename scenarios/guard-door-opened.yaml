# Someone opens the bathroom door while the robot stands next to it, and again
# later while it is on its round.
#   semplan simulate specs/guard.spec --scenario scenarios/guard-door-opened.yaml
name: guard, bathroom door opened
description: the bathroom door is opened at steps 1 and 12
events:
  - when: {at_step: 1}
    open: bathroom_door
  - when: {at_step: 12}
    open: bathroom_door
