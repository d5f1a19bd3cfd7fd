# A busy office floor for fault campaigns on maps/office.yaml:
#   semplan campaign specs/office-delivery.spec --faults scenarios/faults-office.yaml --runs 1000
# A person walks between the rooms and the corridor and closes or opens the doors
# next to them; someone shuts the mail room door at random moments; the grab of the
# parcel and some opens fail now and then.
name: office floor
description: a person walks the floor and works the doors; the parcel grab and some opens fail
horizon: 900                   # seconds: a run of the office errand lasts several minutes
person:
  start: {reception: 1, kitchen: 2, corridor_1: 1, corridor_2: 1, corridor_3: 1, meeting_room: 2, office_8: 1}
  moves: 0.3                   # per step: walks to a neighbouring region
doors:
  mail_room_door:
    close: {per_second: 0.004} # about once in 250 s of simulated time, also mid-move
    open: 0.05                 # per step
  meeting_room_door: {close: 0.1, open: 0.1, near_person: true}
  office_1_door: {close: 0.05, open: 0.1, near_person: true}
  office_8_door: {close: 0.05, open: 0.1, near_person: true}
  office_11_door: {close: 0.05, open: 0.1, near_person: true}
  kitchen_door: {close: 0.05, open: 0.1, near_person: true}
  supply_cabinet: {close: 0.2, near_person: true}
actions:
  - {grab: parcel, probability: 0.3}     # each attempt, until the first success
  - {open: supply_cabinet, probability: 0.1}
  - {open: mail_room_door, probability: 0.05}
