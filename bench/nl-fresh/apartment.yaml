# Second held-out set, see house.yaml here.
map: maps/apartment.yaml
rules: specs/apartment-rules.spec
me: hall
requests:
  - {say: "get me the juice out of the fridge", brought: {juice: hall}}
  - {say: "could you take the keys to the study?", brought: {keys: study}}
  - {say: "carry the towel to the balcony", brought: {towel: balcony}}
  - {say: "place the remote in the cupboard", placed: {remote: cupboard}}
  - {say: "go out onto the balcony and then come back", sequence: [balcony, hall], ends_in: hall, accept_question: any}
  - {say: "look inside the wardrobe", visits: [bedroom], did: [open wardrobe]}
  - {say: "monitor the study", visits: [study]}
  - {say: "clean the bedroom, please", did: ["clean bedroom"]}
  - {say: "vacuum the study and the hall", did: ["(clean|vacuum) study", "(clean|vacuum) hall"]}
  - {say: "open the study door, please", open: [study_door]}
  - {say: "shut the bathroom door", shut: [bathroom_door]}
  - {say: "keep out of the study", avoids: [study]}
  - {say: "bring me the milk but do not enter the living room", brought: {milk: hall}, avoids: [living_room]}
  - {say: "get the book without entering the study", unrealizable: true}
  - {say: "go to the laundry room", question: laundry}
  - {say: "fetch the remote from the lounge", brought: {remote: hall}}
  - {say: "take the plate and the mug to the living room", brought: {plate: living_room, mug: living_room}}
  - {say: "put the shirt in the basket", placed: {shirt: laundry_basket}}
  - {say: "bring me the doohickey", question: doohickey}
  - say: "when the door bell rings, check the balcony"
    avoids: [balcony]
    trigger: {sensor: "bell", at: 1, visits: [balcony]}
