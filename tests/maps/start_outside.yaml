# expect: 4:10: the robot starts at (7, 1), outside every region
robot:
  radius: 0.2
  start: [7, 1]
regions:
  left: {box: [0, 0, 3, 3]}
