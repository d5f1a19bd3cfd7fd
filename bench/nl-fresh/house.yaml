# A second held-out set (bench/nl.py --corpus bench/nl-fresh), written at 06:20 UTC after
# the first corpus (bench/nl) had been measured and the grammar changed since: new
# phrasings of the same forms, to see whether the understanding generalizes.
map: maps/house.yaml
rules: specs/house-rules.spec
me: bedroom
requests:
  - {say: "fetch a beer from the refrigerator for me", brought: {beer: bedroom}}
  - {say: "can you grab the cup and bring it here", brought: {cup: bedroom}}
  - {say: "move the book into the kitchen", brought: {book: kitchen}}
  - {say: "drop the cup off in the living room", brought: {cup: living_room}, accept_question: any}
  - {say: "head over to the bathroom", ends_in: bathroom}
  - {say: "go and check the hallway", visits: [hallway]}
  - {say: "take a look in the kitchen", visits: [kitchen]}
  - {say: "watch the living room and the kitchen", visits: [living_room, kitchen]}
  - {say: "sweep the kitchen", did: ["(clean|sweep) kitchen"]}
  - {say: "please avoid the bathroom and go to the hallway", ends_in: hallway, avoids: [bathroom]}
  - {say: "bring me the beer without going into the living room", brought: {beer: bedroom}, avoids: [living_room]}
  - {say: "bring the book here but don't enter the living room", unrealizable: true}
  - {say: "go to the pantry", question: pantry}
  - {say: "bring me the spatula", visits: [kitchen], done: null, accept_question: spatula}
  - {say: "go to the kitchen then the living room then the bedroom", sequence: [kitchen, living_room, bedroom], ends_in: bedroom}
  - {say: "put the beer in the living room", brought: {beer: living_room}}
  - {say: "Would you mind taking the cup to the hallway?", brought: {cup: hallway}, accept_question: any}
  - {say: "bring me the gadget", question: gadget}
  - say: "when it is night, keep an eye on the hallway"
    avoids: [hallway]
    trigger: {sensor: "night", visits: [hallway]}
  - say: "whenever the doorbell rings, go to the hallway"
    avoids: [hallway]
    trigger: {sensor: "bell", at: 1, visits: [hallway]}
