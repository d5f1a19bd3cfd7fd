# expect: 5:3: the region name 'location' is reserved for the robot's region in a spec
robot: {radius: 0.2, start: [1, 1]}
regions:
  kitchen: {box: [0, 0, 3, 3]}
  location: {box: [3, 0, 6, 3]}
