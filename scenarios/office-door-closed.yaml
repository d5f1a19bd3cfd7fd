# Someone closes the mail room door behind the robot as it goes in for the parcel,
# and later the meeting room door in front of it; it opens each again.
#   semplan simulate specs/office-delivery.spec --scenario scenarios/office-door-closed.yaml
name: office, doors closed behind and ahead of the robot
description: a person closes mail_room_door after the robot passed it, then meeting_room_door
events:
  - when: {after_passing: mail_room_door}
    close: mail_room_door
  - when: {robot_enters: reception}
    close: meeting_room_door
