# expect: 3:11: the robot radius must be positive, not -0.2
robot:
  radius: -0.2
  start: [1, 1]
regions:
  left: {box: [0, 0, 3, 3]}
