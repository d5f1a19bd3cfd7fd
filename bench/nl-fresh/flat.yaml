# Second held-out set, see house.yaml here.
map: maps/flat.yaml
me: corridor
requests:
  - {say: "head to the hallway, please", ends_in: hallway}
  - {say: "take a look in the kitchen", visits: [kitchen]}
  - {say: "watch the hallway and the kitchen", visits: [hallway, kitchen]}
  - {say: "sweep the corridor", did: ["(clean|sweep) corridor"]}
  - {say: "shut the corridor door", shut: [corridor_door]}
  - {say: "go to the living room but avoid the kitchen", ends_in: living_room, avoids: [kitchen]}
  - {say: "keep out of the hallway", avoids: [hallway]}
  - {say: "go to the hallway without entering the living room", unrealizable: true}
  - {say: "go to the study", question: study}
  - {say: "go to the kitchen and then the living room", sequence: [kitchen, living_room], ends_in: living_room}
  - say: "at night, watch the living room"
    avoids: [living_room]
    trigger: {sensor: "night", visits: [living_room]}
