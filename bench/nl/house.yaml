# Requests for the house of maps/house.yaml (bedroom, kitchen with a fridge area,
# living room, bathroom, hallway), as a person living there would say them.
# Each entry is checked by simulating the task `semplan task` derives from it;
# the keys are described in bench/nl.py. The robot starts in the bedroom, where
# the person gives the request, so "me" is the bedroom.
map: maps/house.yaml
rules: specs/house-rules.spec
me: bedroom
requests:
  # fetch / bring / get
  - {say: "Bring me a beer from the fridge", brought: {beer: bedroom}, did: [grab beer]}
  - {say: "bring me a beer", brought: {beer: bedroom}}
  - {say: "Could you please get me a beer from the refrigerator?", brought: {beer: bedroom}}
  - {say: "fetch the beer", brought: {beer: bedroom}}
  - {say: "get me a cold beer from the fridge, please", brought: {beer: bedroom}}
  - {say: "Please bring me the beer.", brought: {beer: bedroom}}
  - {say: "would you bring me a beer from the kitchen", brought: {beer: bedroom}}
  - {say: "bring the beer to the living room", brought: {beer: living_room}}
  - {say: "take the beer to the living room", brought: {beer: living_room}}
  - {say: "take a beer to the lounge", brought: {beer: living_room}}
  - {say: "bring me the cup", brought: {cup: bedroom}}
  - {say: "bring me the cup from the kitchen", brought: {cup: bedroom}}
  - {say: "get me my cup, please", brought: {cup: bedroom}}
  - {say: "get the book from the living room", brought: {book: bedroom}}
  - {say: "please bring me my book", brought: {book: bedroom}}
  - {say: "fetch me the book from the lounge", brought: {book: bedroom}}
  - {say: "take the cup to the living room", brought: {cup: living_room}}
  - {say: "take the book to the kitchen", brought: {book: kitchen}}
  - {say: "bring the book to the bedroom", brought: {book: bedroom}}
  - {say: "bring the cup to the lounge", brought: {cup: living_room}}
  - {say: "take the cup to the bathroom", brought: {cup: bathroom}}
  - {say: "Take the book to the hallway, please.", brought: {book: hallway}}
  - {say: "bring the cup to me", brought: {cup: bedroom}}
  - {say: "bring the beer to the hall", brought: {beer: hallway}}
  - {say: "get the beer from the fridge and bring it to the living room", brought: {beer: living_room}}
  - {say: "bring me the beer and the cup", brought: {beer: bedroom, cup: bedroom}}
  - {say: "bring me the cup and the book", brought: {cup: bedroom, book: bedroom}}
  - {say: "take the cup and the beer to the living room", brought: {cup: living_room, beer: living_room}}
  - {say: "get me a beer, then go to the living room", did: [grab beer], ends_in: living_room, sequence: [fridge, living_room]}
  - {say: "carry the cup into the living room", brought: {cup: living_room}, accept_question: any}
  - {say: "I'm thirsty, could you get me a beer?", brought: {beer: bedroom}, accept_question: any}
  # objects the map does not place: where they usually are, or a question
  - {say: "bring me the milk", visits: [fridge], done: null, accept_question: milk}
  - {say: "get me some juice from the fridge", visits: [fridge], done: null, accept_question: juice}
  - {say: "bring me the butter", visits: [fridge], done: null, accept_question: butter}
  - {say: "bring me the remote", visits: [living_room], done: null, accept_question: remote}
  - {say: "bring me a towel", visits: [bathroom], done: null, accept_question: towel}
  - {say: "bring me the thingamajig", question: thingamajig}
  - {say: "bring me the red umbrella", visits: [hallway], done: null, accept_question: umbrella}
  - {say: "bring me the beer and the gizmo", question: gizmo}
  # put X in Y
  - {say: "put the cup in the fridge", placed: {cup: fridge_door}}
  - {say: "please put the book in the fridge", placed: {book: fridge_door}}
  - {say: "put the cup in the refrigerator", placed: {cup: fridge_door}}
  - {say: "put the book in the kitchen", brought: {book: kitchen}}
  - {say: "put the cup in the living room", brought: {cup: living_room}}
  - {say: "put the cup in the cupboard", question: cupboard}
  - {say: "put the book in the dishwasher", question: dishwasher}
  # go to
  - {say: "go to the kitchen", ends_in: kitchen}
  - {say: "please go to the living room", ends_in: living_room}
  - {say: "go to the lounge", ends_in: living_room}
  - {say: "go into the bathroom", ends_in: bathroom}
  - {say: "Go to the hallway.", ends_in: hallway}
  - {say: "go to the hall", ends_in: hallway}
  - {say: "go to the fridge", ends_in: fridge}
  - {say: "go to the refrigerator", ends_in: fridge}
  - {say: "go to the bedroom", ends_in: bedroom}
  - {say: "could you go to the kitchen, please?", ends_in: kitchen}
  - {say: "head to the hallway", ends_in: hallway, accept_question: any}
  - {say: "go to the sofa", ends_in: living_room}
  - {say: "go to the bed", ends_in: bedroom}
  - {say: "go to the bathtub", ends_in: bathroom}
  - {say: "go to the TV", ends_in: living_room}
  - {say: "go to the dining table", ends_in: kitchen}
  - {say: "go to the shoe cabinet", ends_in: hallway}
  - {say: "go to the garage", question: garage}
  - {say: "go to the garden", question: garden}
  - {say: "please go up to the attic", question: attic}
  - {say: "go to the kitchen, then the hallway", sequence: [kitchen, hallway], ends_in: hallway}
  - {say: "go to the living room and then to the bathroom", sequence: [living_room, bathroom], ends_in: bathroom}
  - {say: "first go to the kitchen, then go to the bathroom, then come back to the bedroom", sequence: [kitchen, bathroom, bedroom], ends_in: bedroom}
  - {say: "go to the hallway and then to the kitchen", sequence: [hallway, kitchen], ends_in: kitchen}
  - {say: "go to the kitchen and then to the garage", question: garage}
  # check / look in
  - {say: "check the bathroom", visits: [bathroom]}
  - {say: "look in the fridge", visits: [fridge], did: [open fridge_door]}
  - {say: "have a look in the living room", visits: [living_room]}
  - {say: "check the hallway, please", visits: [hallway]}
  - {say: "check the kitchen and the bathroom", visits: [kitchen, bathroom]}
  - {say: "check the bathroom and then go to the kitchen", sequence: [bathroom, kitchen], ends_in: kitchen}
  - {say: "look in the refrigerator", visits: [fridge], did: [open fridge_door]}
  # patrol / keep an eye on
  - {say: "patrol the kitchen and the hallway", visits: [kitchen, hallway]}
  - {say: "keep an eye on the living room", visits: [living_room]}
  - {say: "patrol the kitchen, the living room and the hallway", visits: [kitchen, living_room, hallway]}
  - {say: "keep an eye on the kitchen and the lounge", visits: [kitchen, living_room]}
  - {say: "patrol the kitchen and the living room but stay out of the bathroom", visits: [kitchen, living_room], avoids: [bathroom]}
  - {say: "patrol the kitchen and the hallway, and never go into the bathroom", visits: [kitchen, hallway], avoids: [bathroom]}
  - {say: "please keep an eye on the bathroom", visits: [bathroom]}
  # clean / vacuum
  - {say: "clean the kitchen", did: ["clean kitchen"], visits: [kitchen]}
  - {say: "vacuum the living room", did: ["(clean|vacuum) living_room"], visits: [living_room]}
  - {say: "please hoover the lounge", did: ["(clean|vacuum|hoover) living_room"], accept_question: any}
  - {say: "clean the bathroom and the kitchen", did: ["clean bathroom", "clean kitchen"]}
  - {say: "clean the bedroom", did: ["clean bedroom"]}
  - {say: "vacuum the hallway, then the living room", did: ["(clean|vacuum) hallway", "(clean|vacuum) living_room"], sequence: [hallway, living_room]}
  - {say: "clean the kitchen but stay out of the living room", did: ["clean kitchen"], avoids: [living_room]}
  - {say: "Could you vacuum the kitchen?", did: ["(clean|vacuum) kitchen"]}
  - {say: "clean the garage", question: garage}
  # open / close
  - {say: "open the bedroom door", open: [bedroom_door]}
  - {say: "open the door", question: door, choices: [bedroom_door, bathroom_door]}
  - {say: "close the bathroom door", shut: [bathroom_door]}
  - {say: "shut the bathroom door, please", shut: [bathroom_door]}
  - {say: "open the fridge", open: [fridge_door]}
  - {say: "open the refrigerator", open: [fridge_door]}
  - {say: "open the fridge door", open: [fridge_door]}
  - {say: "close the door", question: door}
  - {say: "open the window", question: window}
  - {say: "open the bedroom door and close the bathroom door", open: [bedroom_door], shut: [bathroom_door]}
  # stay out of / never go into
  - {say: "stay out of the bathroom", avoids: [bathroom]}
  - {say: "never go into the kitchen", avoids: [kitchen]}
  - {say: "bring me a beer but stay out of the living room", brought: {beer: bedroom}, avoids: [living_room]}
  - {say: "go to the kitchen but never go into the living room", ends_in: kitchen, avoids: [living_room]}
  - {say: "bring me the cup and don't go into the bathroom", brought: {cup: bedroom}, avoids: [bathroom]}
  - {say: "go to the hallway and stay out of the bathroom", ends_in: hallway, avoids: [bathroom]}
  - {say: "take the book to the kitchen, never go into the hallway", brought: {book: kitchen}, avoids: [hallway]}
  # impossible: the request must be reported back, not run
  - {say: "bring me the book but stay out of the living room", unrealizable: true}
  - {say: "go to the bathroom and never go into the living room", unrealizable: true}
  - {say: "go to the hallway but stay out of the kitchen", unrealizable: true}
  - {say: "take the cup to the bathroom without entering the living room", unrealizable: true}
  - {say: "bring me a beer and never enter the kitchen", unrealizable: true}
  - {say: "go to the kitchen and stay out of the kitchen", unrealizable: true}
  - {say: "take the book to the bedroom but never go into the kitchen", unrealizable: true}
  # conditions: checked once as given (the condition never arises) and once with it
  - say: "when the door bell rings, go to the hallway"
    avoids: [hallway]
    trigger: {sensor: "bell", at: 1, visits: [hallway]}
  - say: "When the doorbell rings, go to the hall."
    avoids: [hallway]
    trigger: {sensor: "bell", at: 1, visits: [hallway]}
  - say: "at night, close the bathroom door"
    open: [bathroom_door]
    trigger: {sensor: "night", shut: [bathroom_door]}
  - say: "patrol the kitchen and the bathroom, but stay out of the bathroom if it is busy"
    visits: [kitchen, bathroom]
    trigger: {sensor: "busy|occupied|person_in_bathroom", done: null, avoids: [bathroom]}
  - say: "when the door bell rings, bring me a beer"
    avoids: [fridge]
    trigger: {sensor: "bell", at: 1, did: [grab beer]}
  - say: "at night, keep an eye on the kitchen"
    avoids: [kitchen]
    trigger: {sensor: "night", visits: [kitchen]}
  - say: "vacuum the living room, but not while someone is in it"
    did: ["(clean|vacuum) living_room"]
    trigger: {sensor: "person_in_living_room|someone|occupied|busy", done: null, never_did: ["(clean|vacuum) living_room"]}
  - say: "if the bathroom is busy, stay out of it, and check the bathroom"
    visits: [bathroom]
    trigger: {sensor: "busy|occupied|person_in_bathroom", done: null, avoids: [bathroom]}
