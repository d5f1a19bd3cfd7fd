# Second held-out set, see house.yaml here.
map: maps/office.yaml
me: reception
requests:
  - {say: "please fetch the parcel from the mail room", brought: {parcel: reception}}
  - {say: "deliver the parcel to office 7", brought: {parcel: office_7}}
  - {say: "carry the mug to the meeting room", brought: {mug: meeting_room}}
  - {say: "drop the milk off at office 2", brought: {milk: office_2}, accept_question: any}
  - {say: "go over to office 9", ends_in: office_9}
  - {say: "visit the server room", visits: [server_room]}
  - {say: "inspect the mail room", visits: [mail_room]}
  - {say: "do a round of office 5 and office 6", visits: [office_5, office_6], accept_question: any}
  - {say: "clean office 10", did: ["clean office_10"]}
  - {say: "open the door of the mail room", open: [mail_room_door]}
  - {say: "close the door of the meeting room", shut: [meeting_room_door]}
  - {say: "avoid the server room and go to office 11", ends_in: office_11, avoids: [server_room]}
  - {say: "bring me the milk without entering the meeting room", brought: {milk: reception}, avoids: [meeting_room]}
  - {say: "take the mug to the server room without entering corridor 4", unrealizable: true}
  - {say: "go to office 20", question: office 20}
  - {say: "go to the library", question: library}
  - {say: "put the mug in the out tray", placed: {mug: out_tray}}
  - say: "when the door bell rings, go to the meeting room"
    avoids: [meeting_room]
    trigger: {sensor: "bell", at: 1, visits: [meeting_room]}
