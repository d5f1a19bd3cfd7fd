# The simulated house served in another process over Zenoh, for specs/beer.spec
# (and any spec on maps/house.yaml with these actions):
#   semplan robot serve maps/house.yaml &
#   semplan run specs/beer.spec --robot robots/house-zenoh.yaml
format: 1
name: house over zenoh
map: ../maps/house.yaml
zenoh:
  prefix: semplan/robot
  endpoints: [tcp/127.0.0.1:7447]
  scouting: false
pose: zenoh
stop: zenoh
sensors:
  has_beer: zenoh
  bedroom_door_open: zenoh
  bathroom_door_open: zenoh
  fridge_door_open: zenoh
actions:
  move: zenoh
  stay: zenoh
  open: zenoh
  grab beer: zenoh
timeouts:
  call: 5
  action: 120
