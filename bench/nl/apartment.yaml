# Requests for the apartment of maps/apartment.yaml (bedroom, bathroom and study
# off a hall, a kitchen with a fridge area, a living room and a balcony), as the
# people living there would say them. The robot starts in the hall, where the
# person gives the request, so "me" is the hall. Keys: bench/nl.py.
map: maps/apartment.yaml
rules: specs/apartment-rules.spec
me: hall
requests:
  # fetch / bring / get
  - {say: "bring me the milk from the fridge", brought: {milk: hall}, did: [grab milk]}
  - {say: "could you get me some milk, please", brought: {milk: hall}}
  - {say: "bring me the juice", brought: {juice: hall}}
  - {say: "get me the orange juice from the refrigerator", brought: {juice: hall}}
  - {say: "bring my keys to the bedroom", brought: {keys: bedroom}}
  - {say: "bring me the remote", brought: {remote: hall}}
  - {say: "Bring me the remote control, please.", brought: {remote: hall}}
  - {say: "bring me the book from the study", brought: {book: hall}}
  - {say: "take the book to the living room", brought: {book: living_room}}
  - {say: "take the plate to the living room", brought: {plate: living_room}}
  - {say: "bring the mug from the cupboard to the study", brought: {mug: study}}
  - {say: "bring me a mug", brought: {mug: hall}}
  - {say: "get the shirt from the wardrobe and bring it to the bathroom", brought: {shirt: bathroom}}
  - {say: "bring me a clean shirt", brought: {shirt: hall}}
  - {say: "take the towel to the bedroom", brought: {towel: bedroom}}
  - {say: "bring the towel and the shirt to the bedroom", brought: {towel: bedroom, shirt: bedroom}}
  - {say: "bring me the milk and the juice", brought: {milk: hall, juice: hall}}
  - {say: "bring me the remote and the book", brought: {remote: hall, book: hall}}
  - {say: "take the remote to the study, then go to the kitchen", brought: {remote: study}, ends_in: kitchen}
  - {say: "fetch the plate from the kitchen", brought: {plate: hall}}
  - {say: "take the keys to the lounge", brought: {keys: living_room}}
  - {say: "please take my book to the bedroom", brought: {book: bedroom}}
  - {say: "bring the milk to the balcony", brought: {milk: balcony}}
  - {say: "get me my towel from the bathroom", brought: {towel: hall}}
  - {say: "bring me a cup", visits: [kitchen], done: null, accept_question: cup}   # the mug, or a look in the cupboard
  # objects the map does not place
  - {say: "bring me a beer", visits: [fridge_area], done: null, accept_question: beer}
  - {say: "bring me the butter", visits: [fridge_area], done: null, accept_question: butter}
  - {say: "bring me the eggs from the fridge", visits: [fridge_area], done: null, accept_question: egg}
  - {say: "bring me the blue folder", question: folder}
  - {say: "bring me the gizmo", question: gizmo}
  - {say: "bring me the milk and the gizmo", question: gizmo}
  # put X in Y, put away, tidy up
  - {say: "put the towel in the laundry basket", placed: {towel: laundry_basket}}
  - {say: "put the towel in the basket", placed: {towel: laundry_basket}}
  - {say: "put the shirt in the laundry basket", placed: {shirt: laundry_basket}}
  - {say: "put the juice in the cupboard", placed: {juice: cupboard}}
  - {say: "put the mug in the fridge", placed: {mug: fridge}}
  - {say: "put the plate in the cupboard", placed: {plate: cupboard}}
  - {say: "please put the book in the wardrobe", placed: {book: wardrobe}}
  - {say: "put the keys in the cupboard", placed: {keys: cupboard}}
  - {say: "put the remote in the wardrobe", placed: {remote: wardrobe}}
  - {say: "put the plate in the refrigerator", placed: {plate: fridge}}
  - {say: "put away the plate", placed: {plate: cupboard}, accept_question: plate}
  - {say: "tidy up the kitchen", placed: {plate: cupboard}, accept_question: any}
  - {say: "put the shirt in the dishwasher", question: dishwasher}
  - {say: "put the towel in the washing machine", question: washing machine}
  - {say: "put the plate in the dishwasher", question: dishwasher}
  # go to
  - {say: "go to the kitchen", ends_in: kitchen}
  - {say: "go to the lounge", ends_in: living_room}
  - {say: "go to the balcony", ends_in: balcony}
  - {say: "please go out on the balcony", ends_in: balcony, accept_question: any}
  - {say: "go to the study", ends_in: study}
  - {say: "go to the bedroom", ends_in: bedroom}
  - {say: "go into the bathroom", ends_in: bathroom}
  - {say: "go to the toilet", ends_in: bathroom, accept_question: toilet}
  - {say: "go to the fridge", ends_in: fridge_area}
  - {say: "go to the desk", ends_in: study}
  - {say: "go to the bed", ends_in: bedroom}
  - {say: "go to the sofa", ends_in: living_room}
  - {say: "go to the couch", ends_in: living_room, accept_question: couch}
  - {say: "go to the bookshelf", ends_in: study}
  - {say: "Go to the living room.", ends_in: living_room}
  - {say: "go to the garage", question: garage}
  - {say: "go down to the cellar", question: cellar}
  - {say: "go to the bedroom, then the study, then the balcony", sequence: [bedroom, study, balcony], ends_in: balcony}
  - {say: "go to the kitchen and then back to the hall", sequence: [kitchen, hall], ends_in: hall}
  - {say: "go to the study and then to the kitchen", sequence: [study, kitchen], ends_in: kitchen}
  - {say: "go to the living room, but never go onto the balcony", ends_in: living_room, avoids: [balcony]}
  # check / look in
  - {say: "check the bathroom", visits: [bathroom]}
  - {say: "look in the wardrobe", visits: [bedroom], did: [open wardrobe]}
  - {say: "look in the fridge", visits: [fridge_area], did: [open fridge]}
  - {say: "check the balcony", visits: [balcony]}
  - {say: "check the study and the bedroom", visits: [study, bedroom]}
  - {say: "look in the cupboard", visits: [kitchen], did: [open cupboard]}
  - {say: "have a look in the bedroom, please", visits: [bedroom]}
  - {say: "check the kitchen, then the balcony", sequence: [kitchen, balcony]}
  # patrol / keep an eye on
  - {say: "patrol the hall and the living room", visits: [hall, living_room]}
  - {say: "keep an eye on the balcony", visits: [balcony]}
  - {say: "patrol the bedroom, the study and the living room", visits: [bedroom, study, living_room]}
  - {say: "keep an eye on the kitchen and the living room, but never go into the bathroom", visits: [kitchen, living_room], avoids: [bathroom]}
  - {say: "please patrol the study and the balcony", visits: [study, balcony]}
  - {say: "keep an eye on the lounge", visits: [living_room]}
  # clean / vacuum
  - {say: "clean the kitchen", did: ["clean kitchen"]}
  - {say: "vacuum the lounge", did: ["(clean|vacuum) living_room"]}
  - {say: "clean the bathroom", did: ["clean bathroom"]}
  - {say: "vacuum the bedroom and the study", did: ["(clean|vacuum) bedroom", "(clean|vacuum) study"]}
  - {say: "clean the hall, then the kitchen", did: ["clean hall", "clean kitchen"], sequence: [hall, kitchen]}
  - {say: "mop the kitchen floor", did: ["(clean|mop) kitchen"], accept_question: any}
  - {say: "clean the balcony", did: ["clean balcony"]}
  - {say: "please vacuum the living room", did: ["(clean|vacuum) living_room"]}
  - {say: "clean the garage", question: garage}
  # open / close
  - {say: "open the balcony door", open: [balcony_door]}
  - {say: "close the bathroom door", shut: [bathroom_door]}
  - {say: "open the study door", open: [study_door]}
  - {say: "open the door", question: door, choices: [bedroom_door, bathroom_door, study_door, balcony_door]}
  - {say: "close the door", question: door}
  - {say: "open the wardrobe", open: [wardrobe]}
  - {say: "open the fridge", open: [fridge]}
  - {say: "open the refrigerator", open: [fridge]}
  - {say: "open the cupboard and the wardrobe", open: [cupboard, wardrobe]}
  - {say: "open the window", question: window}
  - {say: "please open the bedroom door", open: [bedroom_door]}
  - {say: "close the bathroom door and open the study door", shut: [bathroom_door], open: [study_door]}
  # stay out of / never go into
  - {say: "stay out of the bedroom", avoids: [bedroom]}
  - {say: "never go onto the balcony", avoids: [balcony]}
  - {say: "bring me the milk but stay out of the living room", brought: {milk: hall}, avoids: [living_room]}
  - {say: "take the towel to the bedroom and never go into the study", brought: {towel: bedroom}, avoids: [study]}
  - {say: "get the remote without going into the kitchen", brought: {remote: hall}, avoids: [kitchen]}
  - {say: "go to the study but stay out of the bathroom", ends_in: study, avoids: [bathroom]}
  # impossible
  - {say: "bring me the book but stay out of the study", unrealizable: true}
  - {say: "bring me the milk and never go into the kitchen", unrealizable: true}
  - {say: "go to the balcony without entering the living room", unrealizable: true}
  - {say: "take the shirt to the living room, but stay out of the bedroom", unrealizable: true}
  - {say: "put the towel in the laundry basket and never go into the bathroom", unrealizable: true}
  - {say: "go to the study and stay out of the hall", unrealizable: true}
  - {say: "go to the balcony and stay out of the balcony", unrealizable: true}
  # conditions
  - say: "at night, close the bathroom door"
    open: [bathroom_door]
    trigger: {sensor: "night", shut: [bathroom_door]}
  - say: "patrol the bathroom and the study; if the bathroom is busy, stay out of it"
    visits: [bathroom, study]
    trigger: {sensor: "busy|occupied|person_in_bathroom", done: null, avoids: [bathroom]}
  - say: "at night, keep an eye on the balcony"
    avoids: [balcony]
    trigger: {sensor: "night", visits: [balcony]}
  - say: "when the door bell rings, go to the living room"
    avoids: [living_room]
    trigger: {sensor: "bell", at: 1, visits: [living_room]}
  - say: "vacuum the living room, but not while someone is in it"
    did: ["(clean|vacuum) living_room"]
    trigger: {sensor: "person_in_living_room|someone|occupied|busy", done: null, never_did: ["(clean|vacuum) living_room"]}
  - say: "when the doorbell rings, bring me my book"
    avoids: [study]
    trigger: {sensor: "bell", at: 1, did: [grab book]}
