# What `semplan task` knows about households, beside the map (docs/tasks.md).
#
# A user file given with --knowledge (or found at $XDG_CONFIG_HOME/semplan/knowledge.yaml)
# has the same three sections; its entries are added to these, and an object it lists
# replaces the places listed here.
#
# objects: where a household object usually is, most likely place first. A place is
# written as a person would say it ("fridge", "kitchen counter", "bathroom"); it is
# looked up in the map's own words (regions, containers, furniture), and places the
# map does not have are skipped. The map's own placement of an object always wins.
objects:
  beer: [fridge]
  milk: [fridge]
  juice: [fridge]
  orange juice: [fridge]
  butter: [fridge]
  cheese: [fridge]
  yogurt: [fridge]
  eggs: [fridge]
  ham: [fridge]
  ice cream: [freezer, fridge]
  ice: [freezer, fridge]
  soda: [fridge, kitchen]
  cola: [fridge, kitchen]
  water: [fridge, kitchen]
  wine: [fridge, kitchen]
  lemonade: [fridge]
  salad: [fridge]
  apple: [fruit bowl, kitchen]
  banana: [fruit bowl, kitchen]
  orange: [fruit bowl, kitchen]
  bread: [kitchen counter, kitchen]
  coffee: [kitchen counter, kitchen]
  tea: [kitchen cupboard, kitchen]
  sugar: [kitchen cupboard, kitchen]
  cereal: [kitchen cupboard, kitchen]
  cup: [kitchen cupboard, kitchen]
  mug: [kitchen cupboard, kitchen]
  glass: [kitchen cupboard, kitchen]
  plate: [kitchen cupboard, kitchen]
  bowl: [kitchen cupboard, kitchen]
  fork: [kitchen drawer, kitchen]
  knife: [kitchen drawer, kitchen]
  spoon: [kitchen drawer, kitchen]
  kettle: [kitchen counter, kitchen]
  pan: [kitchen cupboard, kitchen]
  snack: [kitchen cupboard, kitchen]
  book: [bookshelf, shelf, living room]
  newspaper: [living room, hallway]
  magazine: [living room]
  remote: [sofa, living room]
  blanket: [sofa, living room, bedroom]
  cushion: [sofa, living room]
  glasses: [bedside table, bedroom, living room]
  phone: [living room, bedroom]
  charger: [bedroom, living room]
  laptop: [desk, study, office, living room]
  pen: [desk, study, office]
  paper: [desk, study, office]
  towel: [towel rack, bathroom]
  toothbrush: [bathroom]
  toothpaste: [bathroom]
  soap: [bathroom]
  shampoo: [bathroom]
  toilet paper: [bathroom]
  hairbrush: [bathroom, bedroom]
  medicine: [medicine cabinet, bathroom, kitchen]
  pills: [medicine cabinet, bathroom, kitchen]
  pillow: [bed, bedroom]
  slippers: [bedroom, hallway]
  shirt: [wardrobe, bedroom]
  sweater: [wardrobe, bedroom]
  jacket: [wardrobe, hallway, bedroom]
  coat: [hallway, wardrobe]
  shoes: [shoe cabinet, hallway]
  umbrella: [hallway]
  keys: [hallway, shoe cabinet]
  laundry: [laundry basket, bathroom]
  mail: [hallway, mail room]
  letter: [hallway, mail room]
  parcel: [mail room, reception, hallway]
  package: [mail room, reception, hallway]
  stapler: [desk, office]
  toy: [toy box, living room, bedroom]
  plant: [living room]

# synonyms: words people use -> the word the map and this file use. Both the
# request and the map's names are read through them, so "refrigerator" finds a
# container called fridge and a region called fridge alike.
synonyms:
  refrigerator: fridge
  icebox: fridge
  lounge: living room
  sitting room: living room
  family room: living room
  living area: living room
  livingroom: living room
  front room: living room
  tv room: living room
  loo: bathroom
  restroom: bathroom
  toilet: bathroom
  washroom: bathroom
  wc: bathroom
  lavatory: bathroom
  bath room: bathroom
  bed room: bedroom
  sleeping room: bedroom
  kitchenette: kitchen
  cooking area: kitchen
  hall: hallway
  entrance: hallway
  entrance hall: hallway
  entryway: hallway
  foyer: hallway
  couch: sofa
  settee: sofa
  television: tv
  remote control: remote
  tv remote: remote
  cup: mug
  telly: tv
  mobile: phone
  cellphone: phone
  mobile phone: phone
  smartphone: phone
  tumbler: glass
  boots: shoes
  trainers: shoes
  sneakers: shoes
  conference room: meeting room
  post room: mail room
  mailroom: mail room
  front desk: reception
  lobby: reception
  mailbox: out tray
  outbox: out tray
  pop: soda
  lager: beer
  ale: beer
  brew: beer

# conditions: what a request may wait for, and the input that tells it. "{region}"
# and "{door}" stand for a region or a door (or container) of the map; "{sensor}"
# names are declared as sensors of the task (docs/tasks.md, "Conditions").
conditions:
  - when: ["the door bell rings", "the doorbell rings", "someone rings the door bell", "someone rings the doorbell",
           "someone rings the bell", "someone rings", "the bell rings", "someone is at the door",
           "there is someone at the door", "someone knocks", "somebody rings the doorbell", "a visitor arrives",
           "visitors arrive", "a guest arrives", "guests arrive"]
    sensor: doorbell
  - when: ["at night", "it is night", "it is night time", "it gets dark", "it is dark", "night falls", "during the night",
           "in the night", "it is late", "overnight"]
    sensor: night
  - when: ["in the morning", "it is morning", "morning comes"]
    sensor: morning
  - when: ["{region} is busy", "{region} is occupied", "{region} is in use", "someone is in {region}",
           "somebody is in {region}", "anyone is in {region}", "anybody is in {region}", "there is someone in {region}",
           "people are in {region}", "{region} is taken"]
    sensor: "{region}_occupied"
  - when: ["{region} is dirty", "{region} gets dirty", "{region} needs cleaning", "{region} is messy"]
    sensor: "{region}_dirty"
  - when: ["i am away", "i am out", "i am not home", "i am not at home", "nobody is home", "nobody is at home",
           "no one is home", "no one is at home", "i leave", "i go out", "i leave the house", "everyone is out",
           "the house is empty"]
    sensor: nobody_home
  - when: ["i come home", "i come back", "i am back", "i get home", "i get back", "i arrive", "i return"]
    sensor: person_arrives
  - when: ["the phone rings", "my phone rings"]
    sensor: phone_rings
  - when: ["the alarm goes off", "the alarm sounds", "the alarm rings", "there is an alarm", "the smoke alarm goes off"]
    sensor: alarm
  - when: ["the battery is low", "your battery is low", "the battery runs low", "you are low on battery",
           "your battery runs low"]
    sensor: battery_low
  - when: ["it rains", "it is raining", "it starts raining", "it starts to rain"]
    sensor: raining
  - when: ["{door} is open", "{door} is left open", "{door} is opened", "someone opens {door}", "someone leaves {door} open"]
    formula: "{door} is open"
  - when: ["{door} is closed", "{door} is shut", "someone closes {door}", "someone shuts {door}"]
    formula: "{door} is closed"
