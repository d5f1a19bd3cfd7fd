# Requests for the small flat of maps/flat.yaml (corridor, kitchen with a fridge
# area, hallway, living room; one door, between the corridor and the living
# room; no containers and no objects). The shortest way from the corridor to the
# living room runs through the kitchen. The map has no rules file. The robot
# starts in the corridor, where the request is given, so "me" is the corridor.
# Keys: bench/nl.py.
map: maps/flat.yaml
me: corridor
requests:
  - {say: "go to the kitchen", ends_in: kitchen}
  - {say: "go to the living room", ends_in: living_room}
  - {say: "go to the lounge", ends_in: living_room}
  - {say: "go to the hallway", ends_in: hallway}
  - {say: "go to the hall", ends_in: hallway}
  - {say: "go to the fridge", ends_in: fridge_area}
  - {say: "go to the refrigerator", ends_in: fridge_area}
  - {say: "go to the counter", ends_in: kitchen}
  - {say: "go to the kitchen, please", ends_in: kitchen}
  - {say: "Could you please go to the living room?", ends_in: living_room}
  - {say: "head over to the kitchen", ends_in: kitchen, accept_question: any}
  - {say: "go to the living room without going through the kitchen", ends_in: living_room, avoids: [kitchen]}
  - {say: "go to the hallway, but stay out of the kitchen", ends_in: hallway, avoids: [kitchen]}
  - {say: "go to the kitchen, then to the hallway", sequence: [kitchen, hallway], ends_in: hallway}
  - {say: "go to the living room and then come back to the corridor", sequence: [living_room, corridor], ends_in: corridor}
  - {say: "go to the fridge, then the hallway, then back to the corridor", sequence: [fridge_area, hallway, corridor], ends_in: corridor}
  - {say: "go to the bedroom", question: bedroom}
  - {say: "go to the bathroom", question: bathroom}
  - {say: "go to the balcony", question: balcony}
  - {say: "go to the garage", question: garage}
  - {say: "go to the kitchen and then to the bedroom", question: bedroom}
  - {say: "patrol the kitchen and the living room", visits: [kitchen, living_room]}
  - {say: "keep an eye on the hallway", visits: [hallway]}
  - {say: "patrol the corridor, the kitchen and the hallway", visits: [corridor, kitchen, hallway]}
  - {say: "keep an eye on the living room and stay out of the kitchen", visits: [living_room], avoids: [kitchen]}
  - {say: "please patrol the lounge and the hallway", visits: [living_room, hallway]}
  - {say: "check the kitchen", visits: [kitchen]}
  - {say: "check the hallway and the living room", visits: [hallway, living_room]}
  - {say: "have a look in the living room", visits: [living_room]}
  - {say: "check the fridge", visits: [fridge_area]}
  - {say: "check the living room, then the kitchen", sequence: [living_room, kitchen]}
  - {say: "clean the kitchen", did: ["clean kitchen"]}
  - {say: "vacuum the living room", did: ["(clean|vacuum) living_room"]}
  - {say: "vacuum the living room and the hallway", did: ["(clean|vacuum) living_room", "(clean|vacuum) hallway"]}
  - {say: "clean the corridor", did: ["clean corridor"]}
  - {say: "clean the kitchen, then the hallway", did: ["clean kitchen", "clean hallway"], sequence: [kitchen, hallway]}
  - {say: "please vacuum the lounge", did: ["(clean|vacuum) living_room"]}
  - {say: "clean the bathroom", question: bathroom}
  - {say: "close the corridor door", shut: [corridor_door]}
  - {say: "close the door", shut: [corridor_door]}
  - {say: "shut the door, please", shut: [corridor_door]}
  - {say: "close the corridor door and go to the kitchen", shut: [corridor_door], ends_in: kitchen}
  - {say: "close the door to the living room", shut: [corridor_door]}
  - {say: "open the window", question: window}
  - {say: "stay out of the kitchen", avoids: [kitchen]}
  - {say: "never go into the living room", avoids: [living_room]}
  - {say: "bring me a beer", visits: [fridge_area], done: null, accept_question: beer}
  - {say: "bring me the milk from the fridge", visits: [fridge_area], done: null, accept_question: milk}
  - {say: "bring me the remote", visits: [living_room], done: null, accept_question: remote}
  - {say: "bring me the widget", question: widget}
  - {say: "go to the hallway and never enter the living room", unrealizable: true}
  - {say: "patrol the kitchen and the hallway but never go into the living room", unrealizable: true}
  - {say: "stay out of the living room and go to the hallway", unrealizable: true}
  - {say: "go to the kitchen and stay out of the kitchen", unrealizable: true}
  - {say: "go to the fridge but never go into the kitchen", unrealizable: true}
  - say: "when the doorbell rings, go to the hallway"
    avoids: [hallway]
    trigger: {sensor: "bell", at: 1, visits: [hallway]}
  - say: "at night, keep an eye on the kitchen"
    avoids: [kitchen]
    trigger: {sensor: "night", visits: [kitchen]}
  - say: "patrol the kitchen and the living room, but stay out of the kitchen when someone is in it"
    visits: [kitchen, living_room]
    trigger: {sensor: "person_in_kitchen|someone|occupied|busy", done: null, avoids: [kitchen]}
  - say: "at night, close the corridor door"
    open: [corridor_door]
    trigger: {sensor: "night", shut: [corridor_door]}
  - say: "clean the living room, but not while someone is in it"
    did: ["clean living_room"]
    trigger: {sensor: "person_in_living_room|someone|occupied|busy", done: null, never_did: ["clean living_room"]}
