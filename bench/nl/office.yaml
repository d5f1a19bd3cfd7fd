# Requests on the office floor of maps/office.yaml (eleven offices, four
# corridor segments, reception, a kitchen with a fridge area, a mail room, a
# meeting room and a server room), as the people working there would say them.
# The map has no rules file: the task must declare what it needs. The laptop
# lies in the middle of the meeting table, out of the robot's reach, so no
# request moves it. The robot
# starts at reception, where the request is given, so "me" is reception.
# Keys: bench/nl.py.
map: maps/office.yaml
me: reception
requests:
  # fetch / bring / get
  - {say: "bring me the milk from the fridge", brought: {milk: reception}, did: [grab milk]}
  - {say: "could you bring me some milk?", brought: {milk: reception}}
  - {say: "get me the milk from the refrigerator, please", brought: {milk: reception}}
  - {say: "bring me the parcel", brought: {parcel: reception}}
  - {say: "fetch the parcel from the supply cabinet", brought: {parcel: reception}}
  - {say: "take the parcel to office 3", brought: {parcel: office_3}}
  - {say: "take the parcel to the meeting room", brought: {parcel: meeting_room}}
  - {say: "bring the mug to office 1", brought: {mug: office_1}}
  - {say: "bring me the mug from the kitchen", brought: {mug: reception}}
  - {say: "take the mug to office 9", brought: {mug: office_9}}
  - {say: "bring me a mug", brought: {mug: reception}}
  - {say: "take the milk to the meeting room", brought: {milk: meeting_room}}
  - {say: "bring me the milk and the mug", brought: {milk: reception, mug: reception}}
  - {say: "bring the parcel and the mug to office 8", brought: {parcel: office_8, mug: office_8}}
  - {say: "take the parcel to office 5 and the mug to office 6", brought: {parcel: office_5, mug: office_6}}
  - {say: "please take the parcel to office two", brought: {parcel: office_2}}
  - {say: "bring the mug to the mail room", brought: {mug: mail_room}}
  - {say: "Take the parcel to the kitchen.", brought: {parcel: kitchen}}
  - {say: "bring the milk to office 10", brought: {milk: office_10}}
  - {say: "get the parcel and bring it to office 11", brought: {parcel: office_11}}
  - {say: "bring a coffee to office 2", visits: [kitchen], done: null, accept_question: coffee}
  - {say: "bring me the red folder", question: folder}
  - {say: "bring me Anna's umbrella", question: umbrella}
  - {say: "bring me the milk and the umbrella", question: umbrella}
  - {say: "take the parcel to office 14", question: office 14}
  # put X in Y
  - {say: "put the parcel in the out tray", placed: {parcel: out_tray}}
  - {say: "get the parcel from the supply cabinet and put it in the out tray", placed: {parcel: out_tray}}
  - {say: "put the mug in the fridge", placed: {mug: fridge}}
  - {say: "put the milk in the out tray", placed: {milk: out_tray}}
  - {say: "put the milk in the supply cabinet", placed: {milk: supply_cabinet}}
  - {say: "put the mug in the supply cabinet", placed: {mug: supply_cabinet}}
  - {say: "please put the parcel in the fridge", placed: {parcel: fridge}}
  - {say: "put the laptop in the safe", question: safe}
  # go to
  - {say: "go to office 4", ends_in: office_4}
  - {say: "go to office four", ends_in: office_4}
  - {say: "please go to the meeting room", ends_in: meeting_room}
  - {say: "go to the mail room", ends_in: mail_room}
  - {say: "go to the kitchen", ends_in: kitchen}
  - {say: "go to the server room", ends_in: server_room}
  - {say: "go to office 7", ends_in: office_7}
  - {say: "Go to office 11.", ends_in: office_11}
  - {say: "go to the office", question: office}
  - {say: "go to office 12", question: office 12}
  - {say: "go to the boardroom", ends_in: meeting_room, accept_question: boardroom}
  - {say: "go to the corridor", question: corridor}
  - {say: "go to corridor 3", ends_in: corridor_3}
  - {say: "go to office 2, then office 7, then back to reception", sequence: [office_2, office_7, reception], ends_in: reception}
  - {say: "go to the meeting room and then to the kitchen", sequence: [meeting_room, kitchen], ends_in: kitchen}
  - {say: "go to the fridge", ends_in: fridge_area}
  - {say: "go to the cafeteria", question: cafeteria}
  - {say: "go to the meeting table", ends_in: meeting_room}
  - {say: "go to the server racks", ends_in: server_room}
  - {say: "could you go to the mail room, please?", ends_in: mail_room}
  - {say: "go to the gym", question: gym}
  # check / look in
  - {say: "check the server room", visits: [server_room]}
  - {say: "check office 7", visits: [office_7]}
  - {say: "look in the supply cabinet", visits: [mail_room], did: [open supply_cabinet]}
  - {say: "look in the fridge", visits: [fridge_area], did: [open fridge]}
  - {say: "check the meeting room and office 9", visits: [meeting_room, office_9]}
  - {say: "have a look in office 5", visits: [office_5]}
  - {say: "check the kitchen, then the mail room", sequence: [kitchen, mail_room]}
  # patrol / keep an eye on
  - {say: "patrol the corridors", visits: [corridor_1, corridor_2, corridor_3, corridor_4], accept_question: corridor}
  - {say: "patrol office 1 and office 8", visits: [office_1, office_8]}
  - {say: "keep an eye on the server room", visits: [server_room]}
  - {say: "patrol the meeting room, the kitchen and the mail room", visits: [meeting_room, kitchen, mail_room]}
  - {say: "keep an eye on office 3 and office 5, but stay out of the server room", visits: [office_3, office_5], avoids: [server_room]}
  - {say: "patrol reception and the meeting room", visits: [reception, meeting_room]}
  - {say: "please keep an eye on the kitchen", visits: [kitchen]}
  # clean / vacuum
  - {say: "clean the kitchen", did: ["clean kitchen"]}
  - {say: "vacuum the meeting room", did: ["(clean|vacuum) meeting_room"]}
  - {say: "clean office 2 and office 3", did: ["clean office_2", "clean office_3"]}
  - {say: "clean the meeting room, then the kitchen", did: ["clean meeting_room", "clean kitchen"], sequence: [meeting_room, kitchen]}
  - {say: "vacuum reception", did: ["(clean|vacuum) reception"]}
  - {say: "clean the gym", question: gym}
  # open / close
  - {say: "open the mail room door", open: [mail_room_door]}
  - {say: "close the kitchen door", shut: [kitchen_door]}
  - {say: "open the door to office 7", open: [office_7_door]}
  - {say: "open the server room door", open: [server_room_door]}
  - {say: "close the door", question: door}
  - {say: "open the supply cabinet", open: [supply_cabinet]}
  - {say: "open the fridge", open: [fridge]}
  - {say: "close the meeting room door and the kitchen door", shut: [meeting_room_door, kitchen_door]}
  - {say: "open the office door", question: door}
  - {say: "open the door of office 4", open: [office_4_door]}
  # stay out of / never go into
  - {say: "never go into the server room", avoids: [server_room]}
  - {say: "go to office 8 but stay out of the server room", ends_in: office_8, avoids: [server_room]}
  - {say: "bring me the milk, and stay out of the meeting room", brought: {milk: reception}, avoids: [meeting_room]}
  - {say: "take the parcel to office 9 and never go into the kitchen", brought: {parcel: office_9}, avoids: [kitchen]}
  - {say: "go to the meeting room without going into corridor 3", ends_in: meeting_room, avoids: [corridor_3]}
  # impossible
  - {say: "go to the server room and never go into corridor 4", unrealizable: true}
  - {say: "bring me the parcel but stay out of the mail room", unrealizable: true}
  - {say: "take the milk to office 5 without entering the kitchen", unrealizable: true}
  - {say: "go to office 1 and stay out of corridor 1", unrealizable: true}
  - {say: "bring me the laptop and never go into the meeting room", unrealizable: true}
  - {say: "take the parcel to office 11 without going into corridor 1", unrealizable: true}
  # conditions
  - say: "at night, keep an eye on the server room"
    avoids: [server_room]
    trigger: {sensor: "night", visits: [server_room]}
  - say: "patrol the meeting room and office 3, but stay out of the meeting room when it is busy"
    visits: [meeting_room, office_3]
    trigger: {sensor: "busy|occupied|person_in_meeting_room", done: null, avoids: [meeting_room]}
  - say: "when the door bell rings, bring the parcel to reception"
    avoids: [mail_room]
    trigger: {sensor: "bell", at: 1, did: [grab parcel]}
  - say: "clean the kitchen, but not while someone is in it"
    did: ["clean kitchen"]
    trigger: {sensor: "person_in_kitchen|someone|occupied|busy", done: null, never_did: ["clean kitchen"]}
  - say: "at night, close the kitchen door"
    open: [kitchen_door]
    trigger: {sensor: "night", shut: [kitchen_door]}
