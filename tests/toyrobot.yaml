# The toy robot of tests/toyrobot.py for specs/beer.spec; MAP is filled in by the test.
format: 1
name: toy
map: MAP
pose: toyrobot:pose
stop: toyrobot:stop
sensors:
  has_beer: toyrobot:read
  bedroom_door_open: toyrobot:read
  bathroom_door_open: toyrobot:read
  fridge_door_open: toyrobot:read
actions:
  move: toyrobot:open_door
  open: toyrobot:slow
  grab beer: toyrobot:open_door
timeouts:
  call: 2
  action: 600
