# The simulated house served in another process over Zenoh, for specs/beer.spec
# (and any spec on maps/house.yaml with these actions):
#   semplan robot serve maps/house.yaml &
#   semplan run specs/beer.spec --robot robots/house-zenoh.yaml
format: 1
name: house over zenoh
map: ../maps/house.yaml
zenoh:                                  # a Zenoh session, as docs/robots.md ("Zenoh") says
  prefix: semplan/robot
  mode: peer
  connect: [tcp/127.0.0.1:7448]           # semplan's own port, not the ROS 2 router's 7447
  scouting: {multicast: false, gossip: true}   # rmw_zenoh's: nothing announced on the network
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
