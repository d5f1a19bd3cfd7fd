# specs/beer.spec on a Nav2 robot over ROS 2 (rmw_zenoh), the house's map in the map frame.
# On a robot: its rmw_zenoh router runs on this machine (ros2 run rmw_zenoh_cpp rmw_zenohd),
# and the names below are the robot's own (docs/robots.md, "ROS 2 and Nav2").
# Against the test peer that plays Nav2 (tests/ros2_peer.py) in the router's place, on loopback:
#   python tests/ros2_peer.py maps/house.yaml --endpoint tcp/127.0.0.1:7447 --sim-time --speedup 4 &
#   semplan run specs/beer.spec --robot robots/house-nav2.yaml
format: 1
name: house over ROS 2 (Nav2)
map: ../maps/house.yaml
zenoh:                           # the session: peer, gossip scouting, no multicast, as rmw_zenoh's
  connect: [tcp/127.0.0.1:7447]  # the rmw_zenoh router
ros2:
  domain_id: 0
  namespace: /
  node: semplan
  use_sim_time: true
  frame: map
  goals:
    fridge: [8.3, 6.9, 1.5708]     # facing the fridge; other regions: the point the floorplan picks
pose: ros2 topic /amcl_pose
stop: ros2 cancel /navigate_to_pose
sensors:
  has_beer: ros2 topic /house/has_beer
  bedroom_door_open: ros2 topic /house/bedroom_door_open
  bathroom_door_open: ros2 topic /house/bathroom_door_open
  fridge_door_open: ros2 topic /house/fridge_door_open
actions:
  move: ros2 navigate /navigate_to_pose
  open: ros2 service /house/open_{target}
  grab beer: ros2 service /house/grab_beer
timeouts:
  call: 5
  action: 120
