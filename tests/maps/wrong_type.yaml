# expect: 3:11: the robot radius must be a number, not a string
robot:
  radius: big
  start: [1, 1]
regions:
  left: {box: [0, 0, 3, 3]}
