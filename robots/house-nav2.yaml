# specs/beer.spec on a Nav2 robot over ROS 2 (rmw_zenoh), the house's map in the map frame.
# Against the test peer that plays Nav2 (tests/ros2_peer.py), on loopback:
#   python tests/ros2_peer.py maps/house.yaml --endpoint tcp/127.0.0.1:7448 --sim-time --speedup 4 &
#   semplan run specs/beer.spec --robot robots/house-nav2.yaml
# On a real robot: endpoints name its rmw_zenoh router (tcp/127.0.0.1:7447 when
# semplan runs beside it), and the names below the robot's own (docs/robots.md, "ROS 2 and Nav2").
format: 1
name: house over ROS 2 (Nav2)
map: ../maps/house.yaml
ros2:
  domain_id: 0
  namespace: /
  node: semplan
  endpoints: [tcp/127.0.0.1:7448]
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
